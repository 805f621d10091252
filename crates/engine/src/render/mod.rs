//! The renderer: draws a [`Scene`] seen by a [`Camera`] into any
//! `&wgpu::TextureView` (a window's surface or an offscreen texture).
//!
//! One frame, one MSAA depth-tested pass: sky → entities (one draw call
//! each) → outline of the highlighted entity → container wireframe →
//! `extra` (the fluid) → resolve into the target.

pub mod geometry;

use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};
use wgpu::util::DeviceExt;

use crate::camera::Camera;
use crate::level::MeshKind;
use crate::scene::Scene;
use geometry::{MeshData, Vertex};

/// Depth buffer format of the main pass.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Samples per pixel when the colour format allows it.
pub const PREFERRED_SAMPLES: u32 = 4;

const MESH_WGSL: &str = include_str!("../../../../shaders/render/mesh.wgsl");
const OUTLINE_WGSL: &str = include_str!("../../../../shaders/render/outline.wgsl");
const SKY_WGSL: &str = include_str!("../../../../shaders/render/sky.wgsl");
const LINES_WGSL: &str = include_str!("../../../../shaders/render/lines.wgsl");

/// Group 0 of every render shader (`struct Camera` in `shaders/render/*.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct CameraUniform {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    /// xyz: eye (m), w: time (s).
    pub position: [f32; 4],
    /// width, height, 1/width, 1/height (px).
    pub viewport: [f32; 4],
    /// xyz: unit vector towards the sun, w: fog density (1/m).
    pub sun_dir: [f32; 4],
    /// rgb: sun radiance, w: ambient strength.
    pub sun_color: [f32; 4],
}

/// Group 1 of `render/mesh.wgsl` and `render/outline.wgsl`, one per entity.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ObjectUniform {
    pub model: [[f32; 4]; 4],
    pub normal: [[f32; 4]; 4],
    /// rgb: linear albedo, a: 1 when highlighted.
    pub color: [f32; 4],
    /// x: specular strength, y: shininess, z: checker cell (m, 0 = none).
    pub params: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    pub position: [f32; 3],
    pub color: [f32; 4],
}

/// The light of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Towards the sun.
    pub sun_dir: Vec3,
    /// Linear radiance.
    pub sun_color: Vec3,
    pub ambient: f32,
    /// Exponential fog density (1/m).
    pub fog: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            sun_dir: Vec3::new(0.45, 0.85, 0.55).normalize(),
            sun_color: Vec3::new(1.0, 0.95, 0.85) * 1.1,
            ambient: 0.32,
            fog: 0.02,
        }
    }
}

/// What `extra` gets inside the main pass.
pub struct FrameContext<'a> {
    /// Group 0: [`CameraUniform`], layout [`Renderer::camera_layout`].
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

struct Targets {
    size: (u32, u32),
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
}

struct MeshRange {
    indices: std::ops::Range<u32>,
    base_vertex: i32,
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    color_format: wgpu::TextureFormat,
    sample_count: u32,
    camera_layout: wgpu::BindGroupLayout,
    camera_buffer: wgpu::Buffer,
    camera_bind_group: wgpu::BindGroup,
    object_layout: wgpu::BindGroupLayout,
    object_buffer: wgpu::Buffer,
    object_bind_group: wgpu::BindGroup,
    object_stride: u64,
    object_capacity: usize,
    object_staging: Vec<u8>,
    sky_pipeline: wgpu::RenderPipeline,
    mesh_pipeline: wgpu::RenderPipeline,
    outline_pipeline: wgpu::RenderPipeline,
    lines_pipeline: wgpu::RenderPipeline,
    vertex_buffer: wgpu::Buffer,
    index_buffer: wgpu::Buffer,
    box_mesh: MeshRange,
    sphere_mesh: MeshRange,
    plane_mesh: MeshRange,
    line_buffer: wgpu::Buffer,
    line_capacity: usize,
    targets: Option<Targets>,
    start: std::time::Instant,
    pub lighting: Lighting,
    /// Draw the container's edges.
    pub show_container: bool,
    /// Colour of the container's edges (linear RGBA).
    pub container_color: Vec4,
    /// Draw the edges of the fluid's starting blocks (a stand-in while no
    /// fluid is drawn; turn off once the fluid draws itself).
    pub show_fluid_blocks: bool,
    pub fluid_block_color: Vec4,
    /// GPU time of the main pass, where the adapter has timestamps.
    timer: Option<onde_sph::timing::PassTimer>,
}

fn sample_count_for(format: wgpu::TextureFormat, device: &wgpu::Device) -> u32 {
    let features = device.features();
    let color = format.guaranteed_format_features(features);
    let depth = DEPTH_FORMAT.guaranteed_format_features(features);
    let ok = color.flags.sample_count_supported(PREFERRED_SAMPLES)
        && color
            .flags
            .contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE)
        && depth.flags.sample_count_supported(PREFERRED_SAMPLES);
    if ok { PREFERRED_SAMPLES } else { 1 }
}

fn align_up(v: u64, a: u64) -> u64 {
    v.div_ceil(a) * a
}

impl Renderer {
    /// A renderer for targets of `color_format`, 4× MSAA when the format
    /// guarantees it (else 1). Use an sRGB format: shaders output linear.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        color_format: wgpu::TextureFormat,
    ) -> Self {
        let samples = sample_count_for(color_format, device);
        Self::with_sample_count(device, queue, color_format, samples)
    }

    /// As [`Renderer::new`] with a chosen sample count (1 or 4).
    pub fn with_sample_count(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::camera layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<CameraUniform>() as u64),
                },
                count: None,
            }],
        });
        let camera_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::camera uniform"),
            size: size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render::camera bind group"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera_buffer.as_entire_binding(),
            }],
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::object layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(size_of::<ObjectUniform>() as u64),
                },
                count: None,
            }],
        });
        let object_stride = align_up(
            size_of::<ObjectUniform>() as u64,
            device.limits().min_uniform_buffer_offset_alignment as u64,
        );
        let object_capacity = 64;
        let (object_buffer, object_bind_group) =
            Self::object_resources(device, &object_layout, object_stride, object_capacity);

        let scene_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render::scene pipeline layout"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let object_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("render::object pipeline layout"),
                bind_group_layouts: &[Some(&camera_layout), Some(&object_layout)],
                immediate_size: 0,
            });
        let module = |label: &str, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            })
        };
        let mesh_module = module("render::mesh", MESH_WGSL);
        let outline_module = module("render::outline", OUTLINE_WGSL);
        let sky_module = module("render::sky", SKY_WGSL);
        let lines_module = module("render::lines", LINES_WGSL);

        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let depth = |write: bool, compare: wgpu::CompareFunction| {
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            })
        };
        let targets = [Some(wgpu::ColorTargetState {
            format: color_format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let pipeline = |label: &str,
                        layout: &wgpu::PipelineLayout,
                        module: &wgpu::ShaderModule,
                        buffers: &[Option<wgpu::VertexBufferLayout>],
                        primitive: wgpu::PrimitiveState,
                        depth_stencil: Option<wgpu::DepthStencilState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive,
                depth_stencil,
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let sky_pipeline = pipeline(
            "render::sky",
            &scene_layout,
            &sky_module,
            &[],
            wgpu::PrimitiveState::default(),
            depth(false, wgpu::CompareFunction::Always),
        );
        let mesh_pipeline = pipeline(
            "render::mesh",
            &object_pipeline_layout,
            &mesh_module,
            &[Some(Vertex::layout())],
            wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth(true, wgpu::CompareFunction::Less),
        );
        let outline_pipeline = pipeline(
            "render::outline",
            &object_pipeline_layout,
            &outline_module,
            &[Some(Vertex::layout())],
            wgpu::PrimitiveState {
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: Some(wgpu::Face::Front),
                ..Default::default()
            },
            depth(true, wgpu::CompareFunction::LessEqual),
        );
        let line_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let lines_pipeline = pipeline(
            "render::lines",
            &scene_layout,
            &lines_module,
            &[Some(wgpu::VertexBufferLayout {
                array_stride: size_of::<LineVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &line_attributes,
            })],
            wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth(true, wgpu::CompareFunction::LessEqual),
        );

        // all unit meshes in one vertex and one index buffer
        let meshes = [
            geometry::unit_box(),
            geometry::unit_sphere(24, 48),
            geometry::unit_plane(),
        ];
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut ranges = Vec::new();
        for MeshData {
            vertices: v,
            indices: i,
        } in &meshes
        {
            let start = indices.len() as u32;
            ranges.push(MeshRange {
                indices: start..start + i.len() as u32,
                base_vertex: vertices.len() as i32,
            });
            vertices.extend_from_slice(v);
            indices.extend_from_slice(i);
        }
        let mut ranges = ranges.into_iter();
        let (box_mesh, sphere_mesh, plane_mesh) = (
            ranges.next().unwrap(),
            ranges.next().unwrap(),
            ranges.next().unwrap(),
        );
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("render::mesh vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("render::mesh indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let line_capacity = 256;
        let line_buffer = Self::line_resources(device, line_capacity);

        Self {
            device: device.clone(),
            queue: queue.clone(),
            color_format,
            sample_count,
            camera_layout,
            camera_buffer,
            camera_bind_group,
            object_layout,
            object_buffer,
            object_bind_group,
            object_stride,
            object_capacity,
            object_staging: Vec::new(),
            sky_pipeline,
            mesh_pipeline,
            outline_pipeline,
            lines_pipeline,
            vertex_buffer,
            index_buffer,
            box_mesh,
            sphere_mesh,
            plane_mesh,
            line_buffer,
            line_capacity,
            targets: None,
            start: std::time::Instant::now(),
            lighting: Lighting::default(),
            show_container: true,
            container_color: Vec4::new(0.75, 0.9, 1.0, 1.0),
            show_fluid_blocks: true,
            fluid_block_color: Vec4::new(0.1, 0.45, 1.0, 1.0),
            timer: onde_sph::timing::PassTimer::new(device, queue, 1, "render::timestamps"),
        }
    }

    /// Call after submitting a frame: starts reading its main-pass time.
    pub fn fetch_timing(&mut self) {
        if let Some(t) = &mut self.timer {
            t.fetch();
        }
    }

    /// GPU milliseconds of a recent main pass (sky, entities and whatever
    /// `extra` drew), where the adapter has timestamp queries.
    pub fn gpu_ms(&self) -> Option<f32> {
        self.timer.as_ref()?.latest()?.first().copied()
    }

    fn object_resources(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        stride: u64,
        capacity: usize,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::object uniforms"),
            size: stride * capacity as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render::object bind group"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<ObjectUniform>() as u64),
                }),
            }],
        });
        (buffer, bind_group)
    }

    fn line_resources(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::line vertices"),
            size: (capacity * size_of::<LineVertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Layout of group 0 ([`CameraUniform`]) for pipelines drawn in `extra`.
    pub fn camera_layout(&self) -> &wgpu::BindGroupLayout {
        &self.camera_layout
    }

    /// MSAA samples of the main pass (4, or 1 where the format lacks it).
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    pub fn color_format(&self) -> wgpu::TextureFormat {
        self.color_format
    }

    pub fn depth_format(&self) -> wgpu::TextureFormat {
        DEPTH_FORMAT
    }

    /// The depth buffer of the last frame (stored, at [`Renderer::sample_count`]),
    /// for passes after the main one.
    pub fn depth_view(&self) -> Option<&wgpu::TextureView> {
        self.targets.as_ref().map(|t| &t.depth)
    }

    fn ensure_targets(&mut self, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format| {
            self.device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor {
                    label: Some(label),
                    ..Default::default()
                })
        };
        let depth = texture("render::depth", DEPTH_FORMAT);
        let msaa =
            (self.sample_count > 1).then(|| texture("render::msaa colour", self.color_format));
        self.targets = Some(Targets { size, depth, msaa });
    }

    /// The camera uniform for a frame of `size` pixels.
    pub fn camera_uniform(&self, camera: &Camera, size: (u32, u32)) -> CameraUniform {
        let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
        let view = camera.view();
        let proj = camera.projection(w / h);
        let view_proj = proj * view;
        let l = &self.lighting;
        CameraUniform {
            view: view.to_cols_array_2d(),
            proj: proj.to_cols_array_2d(),
            view_proj: view_proj.to_cols_array_2d(),
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            position: camera
                .position
                .extend(self.start.elapsed().as_secs_f32())
                .to_array(),
            viewport: [w, h, 1.0 / w, 1.0 / h],
            sun_dir: l.sun_dir.normalize().extend(l.fog).to_array(),
            sun_color: l.sun_color.extend(l.ambient).to_array(),
        }
    }

    fn object_uniform(e: &crate::scene::Entity, highlighted: bool) -> ObjectUniform {
        let model = e.model_matrix();
        let normal = model.inverse().transpose();
        let (spec, shininess, checker) = match e.mesh {
            MeshKind::Plane { .. } => (0.08, 16.0, 0.5),
            MeshKind::Sphere { .. } => (0.5, 64.0, 0.0),
            MeshKind::Box { .. } => (0.25, 32.0, 0.0),
        };
        ObjectUniform {
            model: model.to_cols_array_2d(),
            normal: normal.to_cols_array_2d(),
            color: e
                .color
                .extend(if highlighted { 1.0 } else { 0.0 })
                .to_array(),
            params: [spec, shininess, checker, 0.0],
        }
    }

    fn upload_objects(&mut self, scene: &Scene) {
        let n = scene.entities.len();
        if n > self.object_capacity {
            self.object_capacity = n.next_power_of_two();
            let (buffer, bind_group) = Self::object_resources(
                &self.device,
                &self.object_layout,
                self.object_stride,
                self.object_capacity,
            );
            self.object_buffer = buffer;
            self.object_bind_group = bind_group;
        }
        let stride = self.object_stride as usize;
        self.object_staging.clear();
        self.object_staging.resize(stride * n, 0);
        for (i, e) in scene.entities.iter().enumerate() {
            let u = Self::object_uniform(e, scene.highlighted.is_some_and(|h| h.0 == i));
            self.object_staging[i * stride..i * stride + size_of::<ObjectUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&u));
        }
        if n > 0 {
            self.queue
                .write_buffer(&self.object_buffer, 0, &self.object_staging);
        }
    }

    fn upload_lines(&mut self, scene: &Scene) -> u32 {
        let mut lines = Vec::new();
        if self.show_container {
            box_edges(
                &mut lines,
                scene.container.min,
                scene.container.max,
                self.container_color,
            );
        }
        if self.show_fluid_blocks {
            for b in &scene.fluid_blocks {
                box_edges(&mut lines, b.min, b.max, self.fluid_block_color);
            }
        }
        if lines.is_empty() {
            return 0;
        }
        if lines.len() > self.line_capacity {
            self.line_capacity = lines.len().next_power_of_two();
            self.line_buffer = Self::line_resources(&self.device, self.line_capacity);
        }
        self.queue
            .write_buffer(&self.line_buffer, 0, bytemuck::cast_slice(&lines));
        lines.len() as u32
    }

    fn mesh_range(&self, kind: &MeshKind) -> &MeshRange {
        match kind {
            MeshKind::Box { .. } => &self.box_mesh,
            MeshKind::Sphere { .. } => &self.sphere_mesh,
            MeshKind::Plane { .. } => &self.plane_mesh,
        }
    }

    /// Draws `scene` from `camera` into `target` (of [`Renderer::color_format`]
    /// and `size` pixels). `extra` runs inside the main pass after the
    /// entities, depth-tested against them, at [`Renderer::sample_count`].
    pub fn render(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        scene: &Scene,
        camera: &Camera,
        extra: &mut dyn FnMut(&mut wgpu::RenderPass<'_>, &FrameContext),
    ) {
        if size.0 == 0 || size.1 == 0 {
            return;
        }
        self.ensure_targets(size);
        let uniform = self.camera_uniform(camera, size);
        self.queue
            .write_buffer(&self.camera_buffer, 0, bytemuck::bytes_of(&uniform));
        self.upload_objects(scene);
        let line_count = self.upload_lines(scene);

        let targets = self.targets.as_ref().expect("targets made above");
        let (view, resolve_target) = match &targets.msaa {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let timed = self.timer.as_ref().is_some_and(|t| t.can_time());
        let gpu_ms = self.gpu_ms();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("render::main pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: if resolve_target.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self
                .timer
                .as_ref()
                .filter(|_| timed)
                .map(|t| t.render_writes(0)),
            occlusion_query_set: None,
            multiview_mask: None,
        });

        // sky
        pass.set_bind_group(0, &self.camera_bind_group, &[]);
        pass.set_pipeline(&self.sky_pipeline);
        pass.draw(0..3, 0..1);

        // entities: one draw call each
        pass.set_pipeline(&self.mesh_pipeline);
        pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
        pass.set_index_buffer(self.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        for (i, e) in scene.entities.iter().enumerate() {
            let offset = (i as u64 * self.object_stride) as u32;
            pass.set_bind_group(1, &self.object_bind_group, &[offset]);
            let r = self.mesh_range(&e.mesh);
            pass.draw_indexed(r.indices.clone(), r.base_vertex, 0..1);
        }

        // outline of the highlighted box or sphere
        if let Some(h) = scene.highlighted
            && let Some(e) = scene.get(h)
            && !matches!(e.mesh, MeshKind::Plane { .. })
        {
            pass.set_pipeline(&self.outline_pipeline);
            let offset = (h.0 as u64 * self.object_stride) as u32;
            pass.set_bind_group(1, &self.object_bind_group, &[offset]);
            let r = self.mesh_range(&e.mesh);
            pass.draw_indexed(r.indices.clone(), r.base_vertex, 0..1);
        }

        if line_count > 0 {
            pass.set_pipeline(&self.lines_pipeline);
            pass.set_vertex_buffer(0, self.line_buffer.slice(..));
            pass.draw(0..line_count, 0..1);
        }

        let ctx = FrameContext {
            camera_bind_group: &self.camera_bind_group,
            camera_uniform: &uniform,
            camera,
            size,
            color_format: self.color_format,
            depth_format: DEPTH_FORMAT,
            sample_count: self.sample_count,
            render_gpu_ms: gpu_ms,
        };
        extra(&mut pass, &ctx);
        drop(pass);
        if timed && let Some(t) = &mut self.timer {
            t.finish(encoder);
        }
    }
}

/// The 12 edges of the box `a..b` as line-list vertices.
fn box_edges(out: &mut Vec<LineVertex>, a: Vec3, b: Vec3, color: Vec4) {
    let corner = |i: u32| {
        Vec3::new(
            if i & 1 != 0 { b.x } else { a.x },
            if i & 2 != 0 { b.y } else { a.y },
            if i & 4 != 0 { b.z } else { a.z },
        )
    };
    for i in 0..8u32 {
        for bit in [1u32, 2, 4] {
            if i & bit == 0 {
                for p in [corner(i), corner(i | bit)] {
                    out.push(LineVertex {
                        position: p.to_array(),
                        color: color.to_array(),
                    });
                }
            }
        }
    }
}
