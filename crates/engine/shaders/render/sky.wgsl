// render::sky — a full-screen triangle behind everything: zenith-to-horizon
// gradient, a sun disc with a glow, a hazy ground colour below the horizon.

@group(0) @binding(0) var<uniform> camera: Camera;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VertexOut {
    let ndc = fullscreen_ndc(i);
    var out: VertexOut;
    out.clip = vec4<f32>(ndc, 1.0, 1.0);
    out.ndc = ndc;
    return out;
}

const ZENITH: vec3<f32> = vec3<f32>(0.16, 0.36, 0.78);
const HORIZON: vec3<f32> = vec3<f32>(0.62, 0.72, 0.86);
const GROUND: vec3<f32> = vec3<f32>(0.42, 0.42, 0.44);

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let far = camera.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - camera.position.xyz);
    var color: vec3<f32>;
    if dir.y >= 0.0 {
        color = mix(HORIZON, ZENITH, pow(dir.y, 0.6));
    } else {
        color = mix(HORIZON, GROUND, pow(-dir.y, 0.4));
    }
    let s = max(dot(dir, normalize(camera.sun_dir.xyz)), 0.0);
    color += vec3<f32>(1.0, 0.9, 0.7) * (pow(s, 800.0) * 6.0 + pow(s, 24.0) * 0.25);
    return vec4<f32>(color, 1.0);
}
