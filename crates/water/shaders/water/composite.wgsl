// water::composite — last pass of the screen-space fluid, full screen
// at the frame's resolution, in the see-through pass, over the backdrop the
// renderer copied there: the water, seen through, written with its depth
// so the pass's depth test (the opaque scene's, read-only) hides it behind
// entities.
// - The surface is upsampled with depth awareness: of the 2×2 surface texels
//   around the pixel, only those within the filter's depth range of the
//   nearest are blended, and the fluid's coverage is their bilinear weight,
//   so silhouettes are as smooth as at full resolution and antialiased.
// - The backdrop is sampled where the refracted view ray leaves the water
//   (Snell, with the thickness as its length), and attenuated per channel by
//   Beer-Lambert over the thickness, so shallow water shows the floor and
//   deep water turns blue-green; light scattered in the water fills in
//   what was absorbed.
// - Schlick's Fresnel reflects the sky; the sun adds a highlight.
// The view's switches (debug view, colour mode) pick with select, not with a
// branch: Mesa 22's lavapipe compiles a shader again at every bind when a
// branch reads only uniforms (tests/uniform_branches.rs); && and || would
// branch, so they are & and | here.

@group(1) @binding(0) var surface: texture_2d<f32>;   // filtered distance (two halves), attribute
@group(1) @binding(1) var normals: texture_2d<f32>;   // view-space normal, w = fluid
@group(1) @binding(2) var thickness: texture_2d<f32>; // water along the view ray (m)
@group(1) @binding(3) var backdrop: texture_2d<f32>;  // the opaque scene, resolved
@group(1) @binding(4) var scene_depth: SceneDepth;

fn density_tint(e: f32) -> vec3<f32> {
    let x = clamp(e / 0.03, -1.0, 1.0);
    if x < 0.0 {
        return mix(vec3<f32>(0.85), vec3<f32>(0.05, 0.2, 0.9), -x);
    }
    return mix(vec3<f32>(0.85), vec3<f32>(0.9, 0.1, 0.05), x);
}

// the frame's pixel and NDC depth of view-space point v
fn project(v: vec3<f32>) -> vec3<f32> {
    let c = fv.proj * vec4<f32>(v, 1.0);
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    return vec3<f32>(uv * fv.target_size.xy, ndc.z);
}

const OFFSETS: array<vec2<i32>, 4> = array<vec2<i32>, 4>(
    vec2<i32>(0, 0), vec2<i32>(1, 0), vec2<i32>(0, 1), vec2<i32>(1, 1),
);

struct Out {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

fn paint(color: vec3<f32>, depth: f32) -> Out {
    return Out(vec4<f32>(color, 1.0), depth);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> Out {
    let pix = vec2<i32>(frag.xy);
    let behind = textureLoad(backdrop, pix, 0);
    // the 2×2 surface texels around this pixel, with bilinear weights
    let tex = vec2<i32>(textureDimensions(surface));
    let uv = frag.xy * fv.target_size.zw;
    let f = uv * fv.viewport.xy - 0.5;
    let base = vec2<i32>(floor(f));
    let t = f - floor(f);
    var dist: array<f32, 4>;
    var bil: array<f32, 4>;
    var nearest = 1e30;
    var coverage = 0.0;
    for (var k = 0; k < 4; k++) {
        let o = OFFSETS[k];
        let q = clamp(base + o, vec2<i32>(0), tex - 1);
        dist[k] = decode_surface(textureLoad(surface, q, 0)).x;
        bil[k] = select(1.0 - t.x, t.x, o.x == 1) * select(1.0 - t.y, t.y, o.y == 1);
        if dist[k] > 0.0 {
            coverage += bil[k];
            nearest = min(nearest, dist[k]);
        }
    }
    let coverage_view = fv.debug == 1u;
    // coverage 0.5 is the silhouette; a ramp a surface texel wide antialiases it
    let alpha = clamp((coverage - 0.25) * 2.0, 0.0, 1.0);
    if (alpha <= 0.0) & !coverage_view {
        discard;
    }
    var d = 0.0;
    var shade = 0.0;
    var n = vec3<f32>(0.0);
    var trust = 0.0; // 1 inside the surface, less on its edges
    var w_sum = 0.0;
    var depth_through = 0.0;
    for (var k = 0; k < 4; k++) {
        let q = clamp(base + OFFSETS[k], vec2<i32>(0), tex - 1);
        depth_through += bil[k] * textureLoad(thickness, q, 0).x;
        if dist[k] <= 0.0 || dist[k] - nearest > fv.filter_range {
            continue;
        }
        let w = bil[k];
        d += w * dist[k];
        shade += w * decode_surface(textureLoad(surface, q, 0)).y;
        let nq = textureLoad(normals, q, 0);
        n += w * nq.xyz;
        trust += w * (2.0 * nq.w - 1.0);
        w_sum += w;
    }
    d /= w_sum;
    shade /= w_sum;
    trust /= w_sum;
    n = normalize(n + vec3<f32>(0.0, 0.0, 1e-6));
    let pos = view_point_uv(uv, d);
    let here = project(pos);
    let v = normalize(-pos);
    if dot(n, v) < 0.0 {
        n = -n;
    }

    // what is seen through the water: where the refracted ray leaves it,
    // unless something in front of the water is there
    let ray = refract(-v, n, fv.absorption.w);
    let exit = project(pos + ray * min(depth_through, 1.0));
    var seen_at = clamp(vec2<i32>(exit.xy), vec2<i32>(0), vec2<i32>(fv.target_size.xy) - 1);
    if scene_depth_at(scene_depth, seen_at) < here.z {
        seen_at = pix;
    }
    let seen = textureLoad(backdrop, seen_at, 0).rgb;

    let water = vec3<f32>(0.02, 0.16, 0.22);
    // speed (mode 0): fast water is aerated, it scatters white and lets less through
    let fast = clamp(shade / 3.0, 0.0, 1.0);
    var scatter = mix(water, vec3<f32>(0.75, 0.85, 0.9), fast * fast);
    var sigma = fv.absorption.xyz + vec3<f32>(12.0 * fast * fast);
    // density (1) and pressure (3) tint an opaque fluid; water (2) is plain
    let tinted = (fv.mode == 1u) | (fv.mode == 3u);
    let tint = density_tint(select(shade, 0.06 * clamp(shade, 0.0, 1.0) - 0.03, fv.mode == 3u));
    scatter = select(select(water, tint, tinted), scatter, fv.mode == 0u);
    sigma = select(select(fv.absorption.xyz, vec3<f32>(12.0), tinted), sigma, fv.mode == 0u);
    let l = normalize((fv.view * vec4<f32>(fv.sun_dir.xyz, 0.0)).xyz);
    let ambient = fv.sun_color.w;
    let lit = ambient + (1.0 - ambient) * (0.5 + 0.5 * max(dot(n, l), 0.0));
    let transmitted = exp(-sigma * depth_through);
    var color = seen * transmitted + scatter * lit * (1.0 - transmitted);
    // reflection of a sky gradient, weighted by Schlick's Fresnel (water F0 = 0.02)
    let r = reflect(-v, n);
    let r_world = (transpose(fv.view) * vec4<f32>(r, 0.0)).xyz;
    let sky = mix(vec3<f32>(0.75, 0.82, 0.9), vec3<f32>(0.35, 0.55, 0.85), clamp(r_world.y, 0.0, 1.0));
    // on an edge the normal is a guess: reflect and glint less there
    let fresnel = (0.02 + 0.98 * pow(1.0 - max(dot(n, v), 0.0), 5.0)) * mix(0.3, 1.0, trust);
    color = mix(color, sky, fresnel);
    let h = normalize(l + v);
    color += pow(max(dot(n, h), 0.0), 200.0) * 1.5 * trust * fv.sun_color.rgb;
    // debug views: 1 the coverage, 2 the thickness (1 m = white)
    let debug_color = select(vec3<f32>(depth_through), vec3<f32>(select(0.0, 1.0, coverage >= 0.5)), coverage_view);
    let debug_view = (fv.debug == 1u) | (fv.debug == 2u);
    return paint(
        select(mix(behind.rgb, color, alpha), debug_color, debug_view),
        select(here.z, 0.0, debug_view),
    );
}
