// render/common.wgsl — the prelude of every render shader of the engine,
// after the full-screen triangle (onde_gpu::with_fullscreen!): the frame's
// camera uniform (`CameraUniform` in crates/engine/src/render/uniforms.rs).
// Bindings stay in each shader.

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
