// water::splat — first pass of the screen-space fluid: each particle
// as a camera-facing sphere impostor. `fs_depth` keeps the nearest sphere's
// view distance and a shading attribute (speed, density error or pressure)
// per pixel; `fs_thickness` adds up how much water each pixel looks through.
// Both drop what lies behind the opaque scene, so water behind a wall
// neither shows nor tints the water in front of it.

@group(1) @binding(0) var scene_depth: SceneDepth;

struct SplatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) center_view: vec3<f32>,
    @location(2) shade: f32,
}

@vertex
fn vs_main(
    @builtin(vertex_index) vi: u32,
    @location(0) position: vec4<f32>,  // xyz, w = density
    @location(1) velocity: vec4<f32>,  // xyz, w = pressure
) -> SplatOut {
    return splat(vi, position, velocity, fv.radius);
}

// thickness splats are twice as wide and soft, so their sum is smooth
@vertex
fn vs_thickness(
    @builtin(vertex_index) vi: u32,
    @location(0) position: vec4<f32>,
    @location(1) velocity: vec4<f32>,
) -> SplatOut {
    return splat(vi, position, velocity, 2.0 * fv.radius);
}

fn splat(vi: u32, position: vec4<f32>, velocity: vec4<f32>, radius: f32) -> SplatOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let uv = corners[vi];
    let center = (fv.view * vec4<f32>(position.xyz, 1.0)).xyz;
    var out: SplatOut;
    out.clip = fv.proj * vec4<f32>(center + vec3<f32>(uv * radius, 0.0), 1.0);
    out.uv = uv;
    out.center_view = center;
    // a select, not a branch, on the mode (see fluid_composite.wgsl)
    let compression = (position.w - fv.rest_density) / fv.rest_density;
    let pressure = velocity.w / 1e4; // 10 kPa = 1 m of water, full scale
    out.shade = select(select(length(velocity.xyz), pressure, fv.mode == 3u), compression, fv.mode == 1u);
    return out;
}

// whether view-space point v lies behind the opaque scene at fragment `frag`
fn hidden(v: vec3<f32>, frag: vec2<f32>) -> bool {
    let clip = fv.proj * vec4<f32>(v, 1.0);
    return clip.z / clip.w > scene_depth_at(scene_depth, target_pixel(frag));
}

struct DepthOut {
    // view distance (m) (see encode_surface in water/common.wgsl), attribute
    @location(0) value: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_depth(in: SplatOut) -> DepthOut {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    let surface = in.center_view + vec3<f32>(0.0, 0.0, sqrt(1.0 - d2) * fv.radius);
    if hidden(surface, in.clip.xy) {
        discard;
    }
    let clip = fv.proj * vec4<f32>(surface, 1.0);
    var out: DepthOut;
    out.value = encode_surface(-surface.z, in.shade);
    out.depth = clip.z / clip.w;
    return out;
}

// ∫ exp(-4 |u|²) over the unit disc, π (1 - e⁻⁴) / 4
const FOOTPRINT: f32 = 0.7710;

@fragment
fn fs_thickness(in: SplatOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 || hidden(in.center_view, in.clip.xy) {
        discard;
    }
    // a Gaussian footprint whose integral over the splat's area is the
    // particle's volume, so the sum is the water's length along the ray (m)
    let r = 2.0 * fv.radius;
    let peak = fv.particle_volume / (FOOTPRINT * r * r);
    return vec4<f32>(peak * exp(-4.0 * d2), 0.0, 0.0, 0.0);
}
