// render::mesh — lit entities: a directional sun, hemispheric ambient,
// Blinn-Phong specular, distance fog; a highlighted entity is brighter with
// a rim. Output is linear; the sRGB target encodes it.

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> object: Object;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let world = object.model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = camera.view_proj * world;
    out.world = world.xyz;
    out.normal = (object.normal * vec4<f32>(v.normal, 0.0)).xyz;
    return out;
}

const SKY_AMBIENT: vec3<f32> = vec3<f32>(0.55, 0.68, 0.90);
const GROUND_AMBIENT: vec3<f32> = vec3<f32>(0.30, 0.27, 0.24);
const FOG_COLOR: vec3<f32> = vec3<f32>(0.62, 0.72, 0.86);

fn checker(p: vec3<f32>, cell: f32) -> f32 {
    let c = floor(p.xz / cell);
    let odd = (i32(c.x) + i32(c.y)) & 1;
    return select(1.0, 0.82, odd == 1);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if !front {
        n = -n;
    }
    let l = normalize(camera.sun_dir.xyz);
    let to_eye = camera.position.xyz - in.world;
    let dist = length(to_eye);
    let v = to_eye / max(dist, 1e-4);
    let h = normalize(l + v);

    // selects, not branches, on the object's values: every entity binds its
    // own uniform offset, and Mesa 22's lavapipe compiles a shader again at
    // every bind when a branch reads only uniforms
    let checkered = object.params.z > 0.0;
    let albedo = object.color.rgb * select(1.0, checker(in.world, select(1.0, object.params.z, checkered)), checkered);
    let highlight = object.color.a;

    let diffuse = max(dot(n, l), 0.0);
    let spec = pow(max(dot(n, h), 0.0), object.params.y) * object.params.x * step(0.0, dot(n, l));
    let ambient = mix(GROUND_AMBIENT, SKY_AMBIENT, n.y * 0.5 + 0.5) * camera.sun_color.w;
    var color = albedo * (ambient + camera.sun_color.rgb * diffuse) + camera.sun_color.rgb * spec;

    let rim = pow(1.0 - max(dot(n, v), 0.0), 2.0);
    let lit_up = color * 1.3 + vec3<f32>(0.10, 0.08, 0.02) + vec3<f32>(1.0, 0.75, 0.25) * rim * 0.8;
    color = select(color, lit_up, highlight > 0.0);

    let fog = 1.0 - exp(-dist * camera.sun_dir.w);
    color = mix(color, FOG_COLOR, clamp(fog, 0.0, 1.0));
    return vec4<f32>(color, 1.0);
}
