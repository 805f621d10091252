//! Draws the fluid straight from the simulation's buffers as lit sphere
//! impostors (`shaders/render/particles.wgsl`), inside the engine's main
//! pass so the depth test sorts particles and entities against each other.

use bytemuck::{Pod, Zeroable};

/// How particles are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMode {
    /// Deep blue at rest to foam white when fast.
    #[default]
    Speed,
    /// Blue below rest density, white at it, red above (±3 % full scale).
    Density,
    /// Plain water.
    Water,
    /// The solver's pressure: blue at 0, red at 10 kPa (1 m of water).
    Pressure,
}

impl ColorMode {
    pub const ALL: [ColorMode; 4] = [
        ColorMode::Speed,
        ColorMode::Density,
        ColorMode::Water,
        ColorMode::Pressure,
    ];
    pub fn label(self) -> &'static str {
        match self {
            ColorMode::Speed => "speed",
            ColorMode::Density => "density",
            ColorMode::Water => "water",
            ColorMode::Pressure => "pressure",
        }
    }
}

/// `FluidStyle` in `shaders/render/particles.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct FluidStyle {
    pub radius: f32,
    pub mode: u32,
    pub speed_scale: f32,
    pub rest_density: f32,
}

pub const SHADER: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shaders/render/particles.wgsl"
));

pub struct FluidRenderer {
    pipeline: wgpu::RenderPipeline,
    style: wgpu::Buffer,
    style_group: wgpu::BindGroup,
}

impl FluidRenderer {
    pub fn new(
        device: &wgpu::Device,
        camera_layout: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        depth_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let style_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::particles style"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<FluidStyle>() as u64),
                },
                count: None,
            }],
        });
        let style = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::particles style"),
            size: size_of::<FluidStyle>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let style_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render::particles style"),
            layout: &style_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: style.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render::particles"),
            bind_group_layouts: &[Some(camera_layout), Some(&style_layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render::particles"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let instance = |location| wgpu::VertexBufferLayout {
            array_stride: 16,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: match location {
                0 => &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x4,
                    offset: 0,
                    shader_location: 0,
                }],
                _ => &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x4,
                    offset: 0,
                    shader_location: 1,
                }],
            },
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("render::particles"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(instance(0)), Some(instance(1))],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: depth_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(color_format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            style,
            style_group,
        }
    }

    pub fn set_style(&self, queue: &wgpu::Queue, style: FluidStyle) {
        queue.write_buffer(&self.style, 0, bytemuck::bytes_of(&style));
    }

    /// Draws `count` particles from the simulation's buffers; the camera
    /// bind group is the engine's group 0.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera: &wgpu::BindGroup,
        positions: &wgpu::Buffer,
        velocities: &wgpu::Buffer,
        count: u32,
    ) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, camera, &[]);
        pass.set_bind_group(1, &self.style_group, &[]);
        pass.set_vertex_buffer(0, positions.slice(..));
        pass.set_vertex_buffer(1, velocities.slice(..));
        pass.draw(0..6, 0..count);
    }
}
