//! Small builders every renderer shares (from `onde_gpu::render`): render
//! pipelines from a spec, render targets, uniform blocks, and the particle
//! instance layout; depth states here test against the engine's
//! [`DEPTH_FORMAT`].

pub use onde_gpu::render::{
    PARTICLE_INSTANCES, PipelineSpec, UniformBlock, render_pipeline, render_target, render_texture,
};

use super::DEPTH_FORMAT;

/// Depth testing against [`DEPTH_FORMAT`] with `compare`, writing if `write`.
pub fn depth_state(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    onde_gpu::render::depth_state(DEPTH_FORMAT, write, compare)
}
