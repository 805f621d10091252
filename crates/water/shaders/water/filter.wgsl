// water::filter — the narrow-range filter of Truong & Yuksel (I3D
// 2018) on the splatted view distance: a 2-D Gaussian whose radius is in
// world units, projected at each pixel's distance, that averages only
// depths within a narrow range of the centre's. A sample farther than the
// range belongs to a surface behind and is left out; a nearer one is
// clamped to the range's near end, so a foreground edge pulls the surface
// only a little and silhouettes keep their place. Being 2-D, it leaves none
// of a separable bilateral blur's streaks. Wide footprints are sampled
// sparsely: at most (2·TAPS + 1)² texels.
// One change to the paper: the range is centred on the plane through the
// centre with the local depth slope, not on the centre's depth alone. A
// surface seen at a grazing angle changes depth across the footprint by
// more than the range; centred on the depth alone, the far side would be
// left out and the near side clamped, pulling the surface towards the eye
// and tilting its normal. And the result is not the samples' weighted mean
// but the value at the centre of the plane fitted to them by weighted least
// squares: the same where the footprint is whole, but at an edge, where
// samples lie on one side only, the mean would lean the surface over and
// the plane does not.

@group(1) @binding(0) var source: texture_2d<f32>;

const TAPS: i32 = 6;
const MAX_REACH: f32 = 32.0;

// depth change per `step` at p, from the neighbours on both sides that are
// fluid and within the range of the centre (one side, or none: flat)
fn slope_along(p: vec2<i32>, step: vec2<i32>, d0: f32, size: vec2<i32>) -> f32 {
    let a = decode_surface(textureLoad(source, clamp(p + step, vec2<i32>(0), size - 1), 0)).x;
    let b = decode_surface(textureLoad(source, clamp(p - step, vec2<i32>(0), size - 1), 0)).x;
    let ok_a = a > 0.0 && abs(a - d0) < 2.0 * fv.filter_range;
    let ok_b = b > 0.0 && abs(b - d0) < 2.0 * fv.filter_range;
    if ok_a && ok_b {
        return 0.5 * (a - b);
    }
    if ok_a {
        return a - d0;
    }
    if ok_b {
        return d0 - b;
    }
    return 0.0;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(source));
    let p = vec2<i32>(frag.xy);
    let center = decode_surface(textureLoad(source, p, 0));
    if center.x <= 0.0 {
        return vec4<f32>(0.0); // no fluid here
    }
    // pixels per metre at this distance
    let px_per_m = fv.proj[1][1] * 0.5 * fv.viewport.y / center.x;
    let reach = clamp(fv.filter_radius * px_per_m, 1.0, MAX_REACH);
    let stride = max(ceil(reach / f32(TAPS)), 1.0);
    let n = i32(ceil(reach / stride));
    let inv_2s2 = 1.0 / (2.0 * 0.25 * reach * reach); // σ = reach / 2
    let slope = vec2<f32>(
        slope_along(p, vec2<i32>(i32(stride), 0), center.x, size),
        slope_along(p, vec2<i32>(0, i32(stride)), center.x, size),
    ) / stride;
    // weighted sums for the plane z = a + g · offset
    var sw = 0.0;
    var sx = vec2<f32>(0.0);   // Σ w o
    var sxx = vec3<f32>(0.0);  // Σ w (ox², oy², ox oy)
    var sz = 0.0;
    var szx = vec2<f32>(0.0);  // Σ w z o
    var shade = 0.0;
    for (var j = -n; j <= n; j++) {
        for (var i = -n; i <= n; i++) {
            let offset = vec2<f32>(f32(i), f32(j)) * stride;
            let r2 = dot(offset, offset);
            if r2 > reach * reach {
                continue;
            }
            let q = clamp(p + vec2<i32>(offset), vec2<i32>(0), size - 1);
            let s = decode_surface(textureLoad(source, q, 0));
            let plane = center.x + dot(slope, offset);
            if s.x <= 0.0 || s.x > plane + fv.filter_range {
                continue;
            }
            let w = exp(-r2 * inv_2s2);
            let z = max(s.x, plane - fv.filter_range);
            sw += w;
            sx += w * offset;
            sxx += w * vec3<f32>(offset.x * offset.x, offset.y * offset.y, offset.x * offset.y);
            sz += w * z;
            szx += w * z * offset;
            shade += w * s.y;
        }
    }
    // solve [sw sx; sx sxx] (a, g) = (sz, szx) for a by Cramer's rule
    let m = mat3x3<f32>(
        vec3<f32>(sw, sx.x, sx.y),
        vec3<f32>(sx.x, sxx.x, sxx.z),
        vec3<f32>(sx.y, sxx.z, sxx.y),
    );
    let det = determinant(m);
    var a = sz / sw; // the centre itself has weight 1
    let scale = sw * sxx.x * sxx.y;
    if abs(det) > 1e-3 * abs(scale) {
        let ma = mat3x3<f32>(vec3<f32>(sz, szx.x, szx.y), m[1], m[2]);
        a = determinant(ma) / det;
    }
    let mean = vec2<f32>(a, shade / sw);
    return encode_surface(mean.x, mean.y);
}
