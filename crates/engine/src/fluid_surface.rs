//! Screen-space fluid surface: the particles are splatted as spheres into a
//! view-distance texture (`render::fluid_splat`), which a separable
//! bilateral blur melts into one surface (`render::fluid_blur`); the
//! engine's main pass then shades it as water with its own depth
//! (`render::fluid_composite`). Thickness, splatted additively, tints it.

use bytemuck::{Pod, Zeroable};

use crate::camera::Camera;
use crate::render::DEPTH_FORMAT;

/// Renderable everywhere, OpenGL included (32-bit float targets are not);
/// the shaders split the distance over two halves.
const SURFACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const THICKNESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// Horizontal + vertical blur rounds.
const BLUR_ROUNDS: usize = 2;
/// The surface is built at half the target's resolution (a quarter of the
/// pixels to splat and blur); the blur hides the difference.
const RESOLUTION_SCALE: f32 = 0.5;

macro_rules! shader {
    ($file:literal) => {
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shaders/render/",
            $file
        ))
    };
}

/// `FluidView` in the `render::fluid_*` shaders.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct FluidView {
    view: [[f32; 4]; 4],
    proj: [[f32; 4]; 4],
    inv_proj: [[f32; 4]; 4],
    viewport: [f32; 4],
    radius: f32,
    mode: u32,
    rest_density: f32,
    blur_scale: f32,
    blur_dir: [f32; 2],
    _pad: [f32; 2],
}

/// What one frame of the surface needs to know.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceStyle {
    pub radius: f32,
    pub mode: u32,
    pub rest_density: f32,
}

struct Targets {
    size: (u32, u32),
    surface: [wgpu::TextureView; 2],
    thickness: wgpu::TextureView,
    depth: wgpu::TextureView,
    blur_groups: [wgpu::BindGroup; 2],
    composite_group: wgpu::BindGroup,
}

pub struct SurfaceRenderer {
    splat_depth: wgpu::RenderPipeline,
    splat_thickness: wgpu::RenderPipeline,
    blur: wgpu::RenderPipeline,
    composite: wgpu::RenderPipeline,
    texture_layout: wgpu::BindGroupLayout,
    composite_layout: wgpu::BindGroupLayout,
    /// [main, horizontal, vertical]
    uniforms: [wgpu::Buffer; 3],
    view_groups: [wgpu::BindGroup; 3],
    targets: Option<Targets>,
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size_of::<FluidView>() as u64),
        },
        count: None,
    }
}

fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn particle_buffers() -> [Option<wgpu::VertexBufferLayout<'static>>; 2] {
    const POS: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x4];
    const VEL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x4];
    let layout = |attributes| wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes,
    };
    [Some(layout(&POS)), Some(layout(&VEL))]
}

struct PipelineSpec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    vertex: &'a str,
    fragment: &'a str,
    layouts: &'a [Option<&'a wgpu::BindGroupLayout>],
    particles: bool,
    target: wgpu::ColorTargetState,
    depth: Option<wgpu::DepthStencilState>,
    samples: u32,
}

fn pipeline(device: &wgpu::Device, spec: PipelineSpec) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(spec.label),
        bind_group_layouts: spec.layouts,
        immediate_size: 0,
    });
    let buffers = particle_buffers();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(spec.vertex),
            compilation_options: Default::default(),
            buffers: if spec.particles { &buffers } else { &[] },
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: spec.depth,
        multisample: wgpu::MultisampleState {
            count: spec.samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: spec.module,
            entry_point: Some(spec.fragment),
            compilation_options: Default::default(),
            targets: &[Some(spec.target)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

fn depth_state(format: wgpu::TextureFormat) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    }
}

impl SurfaceRenderer {
    pub fn new(
        device: &wgpu::Device,
        camera_layout: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::fluid view"),
            entries: &[uniform_entry(0)],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::fluid_blur source"),
            entries: &[texture_entry(0)],
        });
        let composite_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::fluid_composite inputs"),
            entries: &[uniform_entry(0), texture_entry(1), texture_entry(2)],
        });
        let module = |label, source: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let splat = module("render::fluid_splat", shader!("fluid_splat.wgsl"));
        let blur = module("render::fluid_blur", shader!("fluid_blur.wgsl"));
        let composite = module("render::fluid_composite", shader!("fluid_composite.wgsl"));
        let additive = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent::OVER,
        };
        let uniforms = [0, 1, 2].map(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("render::fluid view"),
                size: size_of::<FluidView>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let view_groups = [0, 1, 2].map(|i| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("render::fluid view"),
                layout: &view_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms[i].as_entire_binding(),
                }],
            })
        });
        Self {
            splat_depth: pipeline(
                device,
                PipelineSpec {
                    label: "render::fluid_splat depth",
                    module: &splat,
                    vertex: "vs_main",
                    fragment: "fs_depth",
                    layouts: &[Some(&view_layout)],
                    particles: true,
                    target: SURFACE_FORMAT.into(),
                    depth: Some(depth_state(DEPTH_FORMAT)),
                    samples: 1,
                },
            ),
            splat_thickness: pipeline(
                device,
                PipelineSpec {
                    label: "render::fluid_splat thickness",
                    module: &splat,
                    vertex: "vs_thickness",
                    fragment: "fs_thickness",
                    layouts: &[Some(&view_layout)],
                    particles: true,
                    target: wgpu::ColorTargetState {
                        format: THICKNESS_FORMAT,
                        blend: Some(additive),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                    depth: None,
                    samples: 1,
                },
            ),
            blur: pipeline(
                device,
                PipelineSpec {
                    label: "render::fluid_blur",
                    module: &blur,
                    vertex: "vs_main",
                    fragment: "fs_main",
                    layouts: &[Some(&view_layout), Some(&texture_layout)],
                    particles: false,
                    target: SURFACE_FORMAT.into(),
                    depth: None,
                    samples: 1,
                },
            ),
            composite: pipeline(
                device,
                PipelineSpec {
                    label: "render::fluid_composite",
                    module: &composite,
                    vertex: "vs_main",
                    fragment: "fs_main",
                    layouts: &[Some(camera_layout), Some(&composite_layout)],
                    particles: false,
                    target: color_format.into(),
                    depth: Some(depth_state(DEPTH_FORMAT)),
                    samples: sample_count,
                },
            ),
            texture_layout,
            composite_layout,
            uniforms,
            view_groups,
            targets: None,
        }
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let texture = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0,
                        height: size.1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let surface = [
            texture("render::fluid surface a", SURFACE_FORMAT),
            texture("render::fluid surface b", SURFACE_FORMAT),
        ];
        let thickness = texture("render::fluid thickness", THICKNESS_FORMAT);
        let depth = texture("render::fluid depth", DEPTH_FORMAT);
        let blur_groups = [0, 1].map(|i| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("render::fluid_blur source"),
                layout: &self.texture_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&surface[i]),
                }],
            })
        });
        let composite_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render::fluid_composite inputs"),
            layout: &self.composite_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniforms[0].as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&surface[0]),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&thickness),
                },
            ],
        });
        self.targets = Some(Targets {
            size,
            surface,
            thickness,
            depth,
            blur_groups,
            composite_group,
        });
    }

    /// Splats and blurs this frame's surface (before the main pass).
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        camera: &Camera,
        size: (u32, u32),
        style: SurfaceStyle,
        particles: (&wgpu::Buffer, &wgpu::Buffer, u32),
    ) {
        let size = (
            ((size.0 as f32 * RESOLUTION_SCALE) as u32).max(1),
            ((size.1 as f32 * RESOLUTION_SCALE) as u32).max(1),
        );
        self.ensure_targets(device, size);
        let (w, h) = (size.0 as f32, size.1 as f32);
        let proj = camera.projection(w / h);
        let base = FluidView {
            view: camera.view().to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            inv_proj: proj.inverse().to_cols_array_2d(),
            viewport: [w, h, 1.0 / w, 1.0 / h],
            radius: style.radius,
            mode: style.mode,
            rest_density: style.rest_density,
            blur_scale: 4.0,
            blur_dir: [0.0, 0.0],
            _pad: [0.0; 2],
        };
        for (i, dir) in [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]].into_iter().enumerate() {
            let v = FluidView {
                blur_dir: dir,
                ..base
            };
            queue.write_buffer(&self.uniforms[i], 0, bytemuck::bytes_of(&v));
        }
        let Some(t) = &self.targets else { return };
        let (positions, velocities, count) = particles;
        let color = |view, load| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render::fluid_splat depth"),
                color_attachments: &[color(&t.surface[0], clear)],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(&self.splat_depth);
            pass.set_bind_group(0, &self.view_groups[0], &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..count);
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render::fluid_splat thickness"),
                color_attachments: &[color(&t.thickness, clear)],
                ..Default::default()
            });
            pass.set_pipeline(&self.splat_thickness);
            pass.set_bind_group(0, &self.view_groups[0], &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..count);
        }
        for _ in 0..BLUR_ROUNDS {
            // a -> b horizontally, b -> a vertically
            for (src, dst, uniform) in [(0usize, 1usize, 1usize), (1, 0, 2)] {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("render::fluid_blur"),
                    color_attachments: &[color(&t.surface[dst], wgpu::LoadOp::Load)],
                    ..Default::default()
                });
                pass.set_pipeline(&self.blur);
                pass.set_bind_group(0, &self.view_groups[uniform], &[]);
                pass.set_bind_group(1, &t.blur_groups[src], &[]);
                pass.draw(0..3, 0..1);
            }
        }
    }

    /// Shades the surface inside the main pass.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, camera_group: &wgpu::BindGroup) {
        let Some(t) = &self.targets else { return };
        pass.set_pipeline(&self.composite);
        pass.set_bind_group(0, camera_group, &[]);
        pass.set_bind_group(1, &t.composite_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
