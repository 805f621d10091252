// water/common.wgsl — the prelude of the screen-space water's shaders
// (water::splat, water::filter, water::normals, water::composite,
// water::foam), after onde-gpu's fullscreen.wgsl: their view uniform
// (`FluidView` in crates/water/src/uniforms.rs, group 0 of all five), the
// one encoding of a view distance in the surface texture, and how the
// scene's depth is read. The Rust side (`composed_for` in
// crates/water/src/pipelines.rs)
// swaps in `texture_depth_multisampled_2d` where the main pass is
// multisampled (`textureLoad(t, p, 0)` reads sample or level 0 of either),
// and, on OpenGL, whose shading language cannot load from a depth texture,
// a `scene_depth_at` that finds nothing in front; there the see-through
// pass's depth test alone hides the water behind entities.

alias SceneDepth = texture_depth_2d;

// The opaque scene's depth at the frame's pixel p (1: nothing there).
fn scene_depth_at(t: SceneDepth, p: vec2<i32>) -> f32 {
    return textureLoad(t, p, 0);
}

struct FluidView {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    viewport: vec4<f32>,    // surface textures: width, height, 1/width, 1/height (px)
    target_size: vec4<f32>, // the frame: width, height, 1/width, 1/height (px)
    absorption: vec4<f32>,  // Beer-Lambert coefficients per channel (1/m); w: refraction index ratio
    radius: f32,            // particle splat radius (m)
    mode: u32,              // 0 = speed, 1 = density, 2 = water, 3 = pressure
    rest_density: f32,
    filter_radius: f32,     // the narrow-range filter's radius (m)
    filter_range: f32,      // the depth range it averages over (m)
    particle_volume: f32,   // m³: what a particle adds to the thickness
    debug: u32,             // 1: the surface's coverage in white; 2: its thickness, 1 m white
    _pad: f32,
    sun_dir: vec4<f32>,     // xyz: unit vector towards the sun (world)
    sun_color: vec4<f32>,   // rgb: sun radiance, w: ambient strength
}

@group(0) @binding(0) var<uniform> fv: FluidView;

// Rgba16Float renders on every adapter (32-bit float targets do not on
// OpenGL): a texel holds the view distance (m) as its half-float value plus
// the rest, which keeps about 20 bits, then a shading attribute (speed,
// density error or pressure). Distance 0: no fluid.
fn encode_surface(distance: f32, shade: f32) -> vec4<f32> {
    let hi = unpack2x16float(pack2x16float(vec2<f32>(distance, 0.0))).x;
    return vec4<f32>(hi, distance - hi, shade, 0.0);
}

// (distance, attribute) of a texel written by `encode_surface`.
fn decode_surface(t: vec4<f32>) -> vec2<f32> {
    return vec2<f32>(t.x + t.y, t.z);
}

// The frame's pixel under surface-texture fragment `frag` (the surface may
// be drawn at a reduced resolution).
fn target_pixel(frag: vec2<f32>) -> vec2<i32> {
    let p = vec2<i32>(frag * fv.target_size.xy * fv.viewport.zw);
    return clamp(p, vec2<i32>(0), vec2<i32>(fv.target_size.xy) - 1);
}

// View-space point at view distance d on the ray through `uv` (0..1, y down).
fn view_point_uv(uv: vec2<f32>, d: f32) -> vec3<f32> {
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let h = fv.inv_proj * vec4<f32>(ndc, 1.0, 1.0);
    let ray = h.xyz / h.w;
    return ray * (d / -ray.z);
}
