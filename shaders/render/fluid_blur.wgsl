// render::fluid_blur — separable bilateral blur of the splatted view
// distance (and its attribute): neighbours at a similar distance are
// averaged, so the spheres melt into one surface while silhouettes stay.

@group(0) @binding(0) var<uniform> fv: FluidView;
@group(1) @binding(0) var source: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(source));
    let p = vec2<i32>(frag.xy);
    let center = decode_surface(textureLoad(source, p, 0));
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
        let s = decode_surface(textureLoad(source, q, 0));
        if s.x <= 0.0 {
            continue;
        }
        let dz = (s.x - center.x) / depth_falloff;
        let fi = f32(i) / sigma;
        let w = exp(-0.5 * fi * fi - dz * dz);
        sum += s * w;
        weight += w;
    }
    let mean = sum / weight;
    return encode_surface(mean.x, mean.y);
}
