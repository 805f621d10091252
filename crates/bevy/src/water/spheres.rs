//! The particles as lit spheres (`shaders/spheres.wgsl`), the option to the
//! water surface.

use bytemuck::{Pod, Zeroable};
use onde_gpu::render::{PARTICLE_INSTANCES, PipelineSpec, UniformBlock, depth_state};

use super::depth::WATER_DEPTH_FORMAT;

const SOURCE: &str = include_str!("../../shaders/spheres.wgsl");
const LABEL: &str = "onde_bevy::spheres";

/// `View` in the shader.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct SpheresUniform {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub light: [f32; 4],
    pub radius: f32,
    pub speed_scale: f32,
    pub _pad: [f32; 2],
}

pub struct Spheres {
    pipeline: wgpu::RenderPipeline,
    uniform: UniformBlock<SpheresUniform>,
    /// One impostor per living particle, counted on the GPU.
    instances: onde_gpu::IndirectInstances,
}

impl Spheres {
    pub fn new(device: &wgpu::Device, color_format: wgpu::TextureFormat) -> Self {
        let uniform = UniformBlock::new(device, LABEL, wgpu::ShaderStages::VERTEX_FRAGMENT);
        let module = onde_gpu::shader::module(device, LABEL, SOURCE.to_string());
        let pipeline = onde_gpu::render::render_pipeline(
            device,
            PipelineSpec {
                label: LABEL,
                module: &module,
                vertex: "vs_main",
                fragment: "fs_main",
                groups: &[&uniform.layout],
                buffers: &PARTICLE_INSTANCES,
                primitive: wgpu::PrimitiveState::default(),
                target: color_format.into(),
                depth: Some(depth_state(
                    WATER_DEPTH_FORMAT,
                    true,
                    wgpu::CompareFunction::Less,
                )),
                samples: 1,
            },
        );
        Self {
            pipeline,
            uniform,
            instances: onde_gpu::IndirectInstances::new(device, "onde_bevy::spheres", 6),
        }
    }

    pub fn write(&self, queue: &wgpu::Queue, value: &SpheresUniform) {
        self.uniform.write(queue, value);
    }

    /// Takes the frame's living count (`Fluid::count_buffer`), before the
    /// pass that draws.
    pub fn copy_count(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        (count, at): (&wgpu::Buffer, u64),
    ) {
        self.instances.copy_count(encoder, count, at);
    }

    /// Draws the living particles (the last [`Spheres::copy_count`]).
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        positions: &wgpu::Buffer,
        velocities: &wgpu::Buffer,
    ) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.uniform.group, &[]);
        pass.set_vertex_buffer(0, positions.slice(..));
        pass.set_vertex_buffer(1, velocities.slice(..));
        self.instances.draw(pass);
    }
}
