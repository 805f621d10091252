//! The view's depth as the water reads it (`shaders/depth_convert.wgsl`).

use bytemuck::{Pod, Zeroable};
use onde_gpu::bindings;

/// The depth the water's passes test against: standard 0..1, one sample.
pub const WATER_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

const SOURCE: &str = include_str!("../../shaders/depth_convert.wgsl");
const LABEL: &str = "onde_bevy::depth convert";

/// `Convert` in the shader.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ConvertUniform {
    pub bevy_inv_proj: [[f32; 4]; 4],
    pub water_proj: [[f32; 4]; 4],
    pub size: [f32; 4],
}

/// The conversion for one sample count.
pub struct DepthConvert {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
}

impl DepthConvert {
    pub fn new(device: &wgpu::Device, samples: u32) -> Self {
        let multisampled = samples > 1;
        let alias = if multisampled {
            "alias BevyDepth = texture_depth_multisampled_2d;\n"
        } else {
            "alias BevyDepth = texture_depth_2d;\n"
        };
        let module = onde_gpu::shader::module(device, LABEL, format!("{alias}{SOURCE}"));
        let size = size_of::<ConvertUniform>() as u64;
        let layout = bindings::layout(
            device,
            LABEL,
            &[
                bindings::uniform(0, wgpu::ShaderStages::FRAGMENT, false, size),
                bindings::depth_texture(1, multisampled),
            ],
        );
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(LABEL),
            layout: Some(&bindings::pipeline_layout(device, LABEL, &[&layout])),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_fullscreen"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(onde_gpu::render::depth_state(
                WATER_DEPTH_FORMAT,
                true,
                wgpu::CompareFunction::Always,
            )),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[],
            }),
            multiview_mask: None,
            cache: None,
        });
        let uniform = bindings::uniform_buffer(device, LABEL, size);
        Self {
            layout,
            pipeline,
            uniform,
        }
    }

    /// Records the conversion of `bevy_depth` into `out`.
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        value: &ConvertUniform,
        bevy_depth: &wgpu::TextureView,
        out: &wgpu::TextureView,
    ) {
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(value));
        let group = bindings::group(
            device,
            LABEL,
            &self.layout,
            [
                self.uniform.as_entire_binding(),
                wgpu::BindingResource::TextureView(bevy_depth),
            ],
        );
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(LABEL),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: out,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.draw(0..3, 0..1);
    }
}
