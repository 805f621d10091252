// render::fluid_blur — separable bilateral blur of the splatted view
// distance (and its attribute): neighbours at a similar distance are
// averaged, so the spheres melt into one surface while silhouettes stay.

struct FluidView {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    viewport: vec4<f32>,
    radius: f32,
    mode: u32,
    rest_density: f32,
    blur_scale: f32,
    blur_dir: vec2<f32>,
    _pad: vec2<f32>,
}

@group(0) @binding(0) var<uniform> fv: FluidView;
@group(1) @binding(0) var source: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    return vec4<f32>(xy * 2.0 - 1.0, 0.0, 1.0);
}

// (distance, attribute) from the two-half encoding of render::fluid_splat
fn decode(t: vec4<f32>) -> vec2<f32> {
    return vec2<f32>(t.x + t.y, t.z);
}

fn encode(v: vec2<f32>) -> vec4<f32> {
    let hi = unpack2x16float(pack2x16float(vec2<f32>(v.x, 0.0))).x;
    return vec4<f32>(hi, v.x - hi, v.y, 0.0);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(source));
    let p = vec2<i32>(frag.xy);
    let center = decode(textureLoad(source, p, 0));
    if center.x <= 0.0 {
        return vec4<f32>(0.0); // no fluid here
    }
    // a particle radius on screen, in pixels, at this distance
    let px = fv.blur_scale * fv.radius * fv.proj[1][1] * 0.5 * fv.viewport.y / center.x;
    let reach = i32(clamp(px, 1.0, 20.0));
    let sigma = max(f32(reach) * 0.5, 0.5);
    let depth_falloff = 2.0 * fv.radius;
    var sum = vec2<f32>(0.0);
    var weight = 0.0;
    let dir = vec2<i32>(fv.blur_dir);
    for (var i = -reach; i <= reach; i++) {
        let q = clamp(p + dir * i, vec2<i32>(0), size - 1);
        let s = decode(textureLoad(source, q, 0));
        if s.x <= 0.0 {
            continue;
        }
        let dz = (s.x - center.x) / depth_falloff;
        let fi = f32(i) / sigma;
        let w = exp(-0.5 * fi * fi - dz * dz);
        sum += s * w;
        weight += w;
    }
    return encode(sum / weight);
}
