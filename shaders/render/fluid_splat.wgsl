// render::fluid_splat — first pass of the screen-space fluid: each particle
// as a camera-facing sphere impostor. `fs_depth` keeps the nearest sphere's
// view distance and a shading attribute (speed or density error) per pixel;
// `fs_thickness` adds up how much water each pixel looks through.

@group(0) @binding(0) var<uniform> fv: FluidView;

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
    if fv.mode == 1u {
        out.shade = (position.w - fv.rest_density) / fv.rest_density;
    } else if fv.mode == 3u {
        out.shade = velocity.w / 1e4; // 10 kPa = 1 m of water, full scale
    } else {
        out.shade = length(velocity.xyz);
    }
    return out;
}

struct DepthOut {
    // view distance (m) (see encode_surface in render/fluid_common.wgsl), attribute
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
    let clip = fv.proj * vec4<f32>(surface, 1.0);
    var out: DepthOut;
    out.value = encode_surface(-surface.z, in.shade);
    out.depth = clip.z / clip.w;
    return out;
}

@fragment
fn fs_thickness(in: SplatOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    // a Gaussian footprint holding about one particle's chord (m)
    return vec4<f32>(2.0 * fv.radius * exp(-4.0 * d2), 0.0, 0.0, 0.0);
}
