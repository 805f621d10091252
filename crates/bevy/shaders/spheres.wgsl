// onde_bevy::spheres: each particle a lit sphere impostor, coloured by
// speed (deep blue at rest, white at `speed_scale`), depth-tested and
// written against the view's converted depth so spheres and the scene
// hide one another.

struct View {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    light: vec4<f32>,  // xyz: towards the sun (view space)
    radius: f32,       // m
    speed_scale: f32,  // m/s that reads white
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> v: View;

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) center: vec3<f32>,
    @location(2) speed: f32,
};

@vertex
fn vs_main(
    @builtin(vertex_index) i: u32,
    @location(0) position: vec4<f32>,
    @location(1) velocity: vec4<f32>,
) -> Out {
    var corners = array<vec2<f32>, 6>(
        vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
        vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0),
    );
    let uv = corners[i];
    let center = (v.view * vec4<f32>(position.xyz, 1.0)).xyz;
    // the quad sits in front of the sphere so its nearest point is inside
    let corner = center + vec3<f32>(uv * v.radius, v.radius);
    var out: Out;
    out.clip = v.proj * vec4<f32>(corner, 1.0);
    out.uv = uv;
    out.center = center;
    out.speed = length(velocity.xyz);
    return out;
}

struct Frag {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

@fragment
fn fs_main(in: Out) -> Frag {
    let r2 = dot(in.uv, in.uv);
    if r2 > 1.0 {
        discard;
    }
    let n = vec3<f32>(in.uv, sqrt(1.0 - r2));
    let p = in.center + n * v.radius;
    let clip = v.proj * vec4<f32>(p, 1.0);
    let lit = 0.35 + 0.65 * max(dot(n, v.light.xyz), 0.0);
    let t = clamp(in.speed / v.speed_scale, 0.0, 1.0);
    let base = mix(vec3<f32>(0.05, 0.22, 0.55), vec3<f32>(0.9, 0.95, 1.0), t);
    return Frag(vec4<f32>(base * lit, 1.0), clip.z / clip.w);
}
