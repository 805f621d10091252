//! The main pass's own pipelines: sky, entities, the highlight's outline
//! and the container's lines.

use super::builders::{PipelineSpec, depth_state, render_pipeline};
use super::geometry::Vertex;
use super::shaders;
use super::uniforms::LineVertex;

pub(super) struct ScenePipelines {
    pub sky: wgpu::RenderPipeline,
    pub mesh: wgpu::RenderPipeline,
    pub outline: wgpu::RenderPipeline,
    pub lines: wgpu::RenderPipeline,
    /// The see-through pass's copy of the backdrop (group 0: the texture).
    pub backdrop: wgpu::RenderPipeline,
    pub backdrop_layout: wgpu::BindGroupLayout,
}

impl ScenePipelines {
    /// `camera` is group 0 of all four, `object` group 1 of the entities'.
    pub fn new(
        device: &wgpu::Device,
        camera: &wgpu::BindGroupLayout,
        object: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        let target = wgpu::ColorTargetState {
            format: color_format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        };
        let mesh_module = shaders::MESH.module(device);
        let outline_module = shaders::OUTLINE.module(device);
        let sky_module = shaders::SKY.module(device);
        let lines_module = shaders::LINES.module(device);
        let backdrop_module = shaders::BACKDROP.module(device);
        let backdrop_layout = onde_gpu::bindings::layout(
            device,
            "render::backdrop",
            &[onde_gpu::bindings::texture(0)],
        );
        let line_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let spec = |label, module, groups, buffers, primitive, depth| PipelineSpec {
            label,
            module,
            vertex: "vs_main",
            fragment: "fs_main",
            groups,
            buffers,
            primitive,
            target: target.clone(),
            depth: Some(depth),
            samples,
        };
        use wgpu::CompareFunction::{Always, Less, LessEqual};
        let backdrop = render_pipeline(
            device,
            PipelineSpec {
                label: shaders::BACKDROP.label,
                module: &backdrop_module,
                vertex: "vs_fullscreen",
                fragment: "fs_main",
                groups: &[&backdrop_layout],
                buffers: &[],
                primitive: wgpu::PrimitiveState::default(),
                target: target.clone(),
                depth: Some(depth_state(false, Always)),
                samples,
            },
        );
        Self {
            backdrop,
            backdrop_layout,
            sky: render_pipeline(
                device,
                spec(
                    shaders::SKY.label,
                    &sky_module,
                    &[camera],
                    &[],
                    wgpu::PrimitiveState::default(),
                    depth_state(false, Always),
                ),
            ),
            mesh: render_pipeline(
                device,
                spec(
                    shaders::MESH.label,
                    &mesh_module,
                    &[camera, object],
                    &[Some(Vertex::layout())],
                    wgpu::PrimitiveState {
                        cull_mode: None,
                        ..Default::default()
                    },
                    depth_state(true, Less),
                ),
            ),
            outline: render_pipeline(
                device,
                spec(
                    shaders::OUTLINE.label,
                    &outline_module,
                    &[camera, object],
                    &[Some(Vertex::layout())],
                    wgpu::PrimitiveState {
                        front_face: wgpu::FrontFace::Ccw,
                        cull_mode: Some(wgpu::Face::Front),
                        ..Default::default()
                    },
                    depth_state(true, LessEqual),
                ),
            ),
            lines: render_pipeline(
                device,
                spec(
                    shaders::LINES.label,
                    &lines_module,
                    &[camera],
                    &[Some(wgpu::VertexBufferLayout {
                        array_stride: size_of::<LineVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &line_attributes,
                    })],
                    wgpu::PrimitiveState {
                        topology: wgpu::PrimitiveTopology::LineList,
                        ..Default::default()
                    },
                    depth_state(true, LessEqual),
                ),
            ),
        }
    }
}
