// water::normals — the filtered surface's view-space normal, from
// central differences where both neighbours agree, else from the side whose
// distance is closer to this one's, so a silhouette's normal comes from the
// surface, not from the jump to the background. w = 1 where there is fluid, 0 elsewhere, 0.5 on an edge
// (a neighbour missing or out of the filter's range), where the composite
// trusts the normal less.

@group(1) @binding(0) var source: texture_2d<f32>;

var<private> edge: bool;

fn point_at(p: vec2<i32>, size: vec2<i32>, fallback: vec3<f32>, d0: f32) -> vec3<f32> {
    let q = clamp(p, vec2<i32>(0), size - 1);
    let d = decode_surface(textureLoad(source, q, 0)).x;
    if d <= 0.0 || q.x != p.x || q.y != p.y || abs(d - d0) > fv.filter_range {
        edge = true;
        return fallback;
    }
    return view_point_uv((vec2<f32>(q) + 0.5) * fv.viewport.zw, d);
}

// Of the differences to the two neighbours along an axis (zero where one is
// missing): their mean where both exist and agree, else the one whose depth
// changes less, which on a silhouette is the one on the surface.
fn derivative(before: vec3<f32>, after: vec3<f32>) -> vec3<f32> {
    let has_before = dot(before, before) > 0.0;
    let has_after = dot(after, after) > 0.0;
    if has_before && has_after {
        if abs(before.z - after.z) < 0.5 * fv.filter_range {
            return 0.5 * (before + after);
        }
        return select(after, before, abs(before.z) < abs(after.z));
    }
    return select(after, before, has_before);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(source));
    let p = vec2<i32>(frag.xy);
    let d = decode_surface(textureLoad(source, p, 0)).x;
    if d <= 0.0 {
        return vec4<f32>(0.0);
    }
    let pos = view_point_uv((vec2<f32>(p) + 0.5) * fv.viewport.zw, d);
    edge = false;
    let right = point_at(p + vec2<i32>(1, 0), size, pos, d) - pos;
    let left = pos - point_at(p - vec2<i32>(1, 0), size, pos, d);
    let down = point_at(p + vec2<i32>(0, 1), size, pos, d) - pos;
    let up = pos - point_at(p - vec2<i32>(0, 1), size, pos, d);
    let ddx = derivative(left, right);
    let ddy = derivative(up, down);
    var n = cross(ddy, ddx);
    if dot(n, n) < 1e-20 {
        return vec4<f32>(0.0, 0.0, 1.0, 0.5); // a lone texel faces the camera
    }
    n = normalize(n);
    if dot(n, -pos) < 0.0 {
        n = -n;
    }
    return vec4<f32>(n, select(1.0, 0.5, edge));
}
