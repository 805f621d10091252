//! Draws the fluid straight from the simulation's buffers as lit sphere
//! impostors (`render::particles`), inside the engine's main pass so the
//! depth test sorts particles and entities against each other.

use bytemuck::{Pod, Zeroable};

use crate::render::builders::{
    PARTICLE_INSTANCES, PipelineSpec, UniformBlock, depth_state, render_pipeline,
};
use crate::render::shaders;

/// `FluidStyle` in `shaders/render/particles.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct FluidStyle {
    pub radius: f32,
    pub mode: u32,
    pub speed_scale: f32,
    pub rest_density: f32,
}

pub struct SpheresRenderer {
    pipeline: wgpu::RenderPipeline,
    style: UniformBlock<FluidStyle>,
    /// One impostor per living particle, counted on the GPU.
    instances: onde_gpu::IndirectInstances,
}

impl SpheresRenderer {
    /// Pipelines for the main pass: `camera_layout` is its group 0, the
    /// formats and sample count its targets'.
    pub fn new(
        device: &wgpu::Device,
        camera_layout: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let style = UniformBlock::new(
            device,
            "render::particles style",
            wgpu::ShaderStages::VERTEX_FRAGMENT,
        );
        let module = shaders::PARTICLES.module(device);
        let pipeline = render_pipeline(
            device,
            PipelineSpec {
                label: shaders::PARTICLES.label,
                module: &module,
                vertex: "vs_main",
                fragment: "fs_main",
                groups: &[camera_layout, &style.layout],
                buffers: &PARTICLE_INSTANCES,
                primitive: wgpu::PrimitiveState::default(),
                target: color_format.into(),
                depth: Some(depth_state(true, wgpu::CompareFunction::Less)),
                samples: sample_count,
            },
        );
        Self {
            pipeline,
            style,
            instances: onde_gpu::IndirectInstances::new(device, "render::particles instances", 6),
        }
    }

    /// Takes this frame's living count (`Fluid::count_buffer`); record
    /// after the fluid's step, before the pass that draws.
    pub fn copy_count(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        (count, at): (&wgpu::Buffer, u64),
    ) {
        self.instances.copy_count(encoder, count, at);
    }

    pub fn set_style(&self, queue: &wgpu::Queue, style: FluidStyle) {
        self.style.write(queue, &style);
    }

    /// Draws the living particles (the count of the last
    /// [`SpheresRenderer::copy_count`]) from the simulation's buffers; the
    /// camera bind group is the engine's group 0.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera: &wgpu::BindGroup,
        positions: &wgpu::Buffer,
        velocities: &wgpu::Buffer,
    ) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, camera, &[]);
        pass.set_bind_group(1, &self.style.group, &[]);
        pass.set_vertex_buffer(0, positions.slice(..));
        pass.set_vertex_buffer(1, velocities.slice(..));
        self.instances.draw(pass);
    }
}
