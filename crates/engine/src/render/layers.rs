//! What a frame draws beside the scene ([`Layers`]) and what those layers
//! get: the frame's context and, for a see-through layer, the opaque scene
//! behind it.

use super::CameraUniform;
use crate::camera::Camera;

/// What a frame draws beside the scene: opaque things inside the main pass,
/// and optionally a see-through layer that reads the opaque scene behind it.
#[allow(unused_variables)]
pub trait Layers {
    /// Inside the main pass, after the entities (MSAA, depth-tested).
    fn opaque(&mut self, pass: &mut wgpu::RenderPass<'_>, ctx: &FrameContext) {}
    /// Whether this frame has a see-through layer.
    fn see_through(&self) -> bool {
        false
    }
    /// After the main pass: passes of the layer's own that read the backdrop.
    fn prepare_see_through(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        ctx: &FrameContext,
        backdrop: &Backdrop,
    ) {
    }
    /// The second pass, over the opaque scene (the main pass's samples, or
    /// the backdrop copied onto the target): at [`Renderer::sample_count`](super::Renderer::sample_count),
    /// with the main pass's depth attached read-only (test against it with
    /// `depth_write_enabled` off).
    fn draw_see_through(&mut self, pass: &mut wgpu::RenderPass<'_>, ctx: &FrameContext) {}
}

/// The opaque scene, resolved, as a see-through layer reads it.
pub struct Backdrop<'a> {
    /// Colour, one sample per pixel, of [`Renderer::color_format`](super::Renderer::color_format).
    pub color: &'a wgpu::TextureView,
    /// Depth ([`DEPTH_FORMAT`](super::DEPTH_FORMAT)) at [`Renderer::sample_count`](super::Renderer::sample_count) samples; not
    /// bindable on OpenGL.
    pub depth: &'a wgpu::TextureView,
}

/// What the layers get inside the main pass.
pub struct FrameContext<'a> {
    /// Group 0: [`CameraUniform`], layout [`Renderer::camera_layout`](super::Renderer::camera_layout).
    pub camera_bind_group: &'a wgpu::BindGroup,
    pub camera_uniform: &'a CameraUniform,
    pub camera: &'a Camera,
    /// Target size (px).
    pub size: (u32, u32),
    pub color_format: wgpu::TextureFormat,
    pub depth_format: wgpu::TextureFormat,
    pub sample_count: u32,
    /// GPU milliseconds of a recent main pass (timestamp queries), if any.
    pub render_gpu_ms: Option<f32>,
}
