// render::particles — the fluid as lit sphere impostors: one camera-facing
// quad per particle (instanced straight from the simulation's buffers), the
// sphere's depth written per fragment so entities and particles occlude
// each other correctly.

struct FluidStyle {
    radius: f32,            // drawn radius (m)
    mode: u32,              // 0 = speed, 1 = density, 2 = water, 3 = pressure
    speed_scale: f32,       // m/s that maps to the top of the speed ramp
    rest_density: f32,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> style: FluidStyle;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) center_view: vec3<f32>,
    @location(2) color: vec3<f32>,
}

fn ramp(t: f32) -> vec3<f32> {
    // deep water -> bright water -> foam
    let deep = vec3<f32>(0.02, 0.16, 0.42);
    let mid = vec3<f32>(0.08, 0.38, 0.72);
    let foam = vec3<f32>(0.80, 0.92, 1.0);
    let x = clamp(t, 0.0, 1.0);
    if x < 0.5 {
        return mix(deep, mid, x * 2.0);
    }
    return mix(mid, foam, (x - 0.5) * 2.0);
}

fn density_ramp(e: f32) -> vec3<f32> {
    // blue below rest density, white at it, red above; ±3 % full scale
    let x = clamp(e / 0.03, -1.0, 1.0);
    if x < 0.0 {
        return mix(vec3<f32>(0.9), vec3<f32>(0.05, 0.2, 0.9), -x);
    }
    return mix(vec3<f32>(0.9), vec3<f32>(0.9, 0.1, 0.05), x);
}

@vertex
fn vs_main(
    @builtin(vertex_index) vi: u32,
    @location(0) position: vec4<f32>,  // xyz, w = density
    @location(1) velocity: vec4<f32>,  // xyz, w = pressure
) -> VertexOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let uv = corners[vi];
    let center = (camera.view * vec4<f32>(position.xyz, 1.0)).xyz;
    // a little larger than the radius so perspective never clips the disc
    let corner = center + vec3<f32>(uv * style.radius * 1.15, 0.0);
    var out: VertexOut;
    out.clip = camera.proj * vec4<f32>(corner, 1.0);
    out.uv = uv * 1.15;
    out.center_view = center;
    let speed = length(velocity.xyz);
    // selects, not branches, on the mode: Mesa 22's lavapipe compiles a
    // shader again at every bind when a branch reads only uniforms
    let by_speed = ramp(speed / style.speed_scale);
    let by_density = density_ramp((position.w - style.rest_density) / style.rest_density);
    // 10 kPa, the pressure 1 m under water, full scale
    let by_pressure = density_ramp(0.03 * (2.0 * clamp(velocity.w / 1e4, 0.0, 1.0) - 1.0));
    let plain = ramp(0.35 + 0.15 * clamp(speed / style.speed_scale, 0.0, 1.0));
    out.color = select(select(select(plain, by_pressure, style.mode == 3u), by_density, style.mode == 1u), by_speed, style.mode == 0u);
    return out;
}

struct FragmentOut {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_main(in: VertexOut) -> FragmentOut {
    let d2 = dot(in.uv, in.uv);
    if d2 > 1.0 {
        discard;
    }
    let n_true = vec3<f32>(in.uv, sqrt(1.0 - d2));       // view-space normal
    let surface = in.center_view + n_true * style.radius;
    // overlapping spheres should read as one surface, not as balls: shade
    // with a flattened normal, keep the true one for depth
    let n = normalize(vec3<f32>(in.uv * 0.55, 1.0));
    let clip = camera.proj * vec4<f32>(surface, 1.0);

    let l = normalize((camera.view * vec4<f32>(camera.sun_dir.xyz, 0.0)).xyz);
    let v = normalize(-surface);
    let h = normalize(l + v);
    let ambient = camera.sun_color.w;
    let diffuse = ambient + (1.0 - ambient) * max(dot(n, l), 0.0);
    let specular = pow(max(dot(n, h), 0.0), 120.0) * 0.7 * camera.sun_color.rgb;
    let fresnel = pow(1.0 - max(dot(n_true, v), 0.0), 4.0);
    let sky = vec3<f32>(0.55, 0.72, 0.9);
    var color = in.color * diffuse * max(camera.sun_color.rgb, vec3<f32>(0.6));
    color = mix(color, sky, 0.45 * fresnel) + vec3<f32>(specular);

    var out: FragmentOut;
    out.color = vec4<f32>(color, 1.0);
    out.depth = clip.z / clip.w;
    return out;
}
