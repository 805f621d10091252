// render/fluid_common.wgsl — the prelude of the screen-space surface's
// shaders (render::fluid_splat, render::fluid_blur, render::fluid_composite),
// after render/common.wgsl: their view uniform (`FluidView` in
// crates/engine/src/fluid/surface.rs) and the one encoding of a view
// distance in the surface texture.

struct FluidView {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    inv_proj: mat4x4<f32>,
    viewport: vec4<f32>,    // width, height, 1/width, 1/height (px)
    radius: f32,            // particle radius (m)
    mode: u32,              // 0 = speed, 1 = density, 2 = water, 3 = pressure
    rest_density: f32,
    blur_scale: f32,        // blur radius in particle radii
    blur_dir: vec2<f32>,    // (1, 0) or (0, 1) in the blur passes
    _pad: vec2<f32>,
}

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
