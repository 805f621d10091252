// render/common.wgsl — the prelude of every render shader: the frame's
// camera uniform (`CameraUniform` in crates/engine/src/render/uniforms.rs)
// and the full-screen triangle. Bindings stay in each shader.

struct Camera {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    // xyz: eye (m), w: time (s)
    position: vec4<f32>,
    // width, height, 1/width, 1/height (px)
    viewport: vec4<f32>,
    // xyz: unit vector towards the sun, w: fog density (1/m)
    sun_dir: vec4<f32>,
    // rgb: sun radiance, w: ambient strength
    sun_color: vec4<f32>,
}

// Normalised device coordinates of vertex `vi` of a triangle that covers
// the screen (vertices 0, 1, 2 at (-1, -1), (3, -1), (-1, 3)).
fn fullscreen_ndc(vi: u32) -> vec2<f32> {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    return xy * 2.0 - 1.0;
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    return vec4<f32>(fullscreen_ndc(vi), 0.0, 1.0);
}
