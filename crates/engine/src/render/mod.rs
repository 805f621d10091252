//! The renderer: draws a [`Scene`] seen by a [`Camera`] into any
//! `&wgpu::TextureView` (a window's surface or an offscreen texture).
//!
//! One frame: the main pass, MSAA and depth-tested: sky → entities (one
//! draw call each) → outline of the highlighted entity → container
//! wireframe → [`Layers::opaque`] → resolve. With a see-through layer (the
//! water) the main pass resolves into a backdrop texture instead of the
//! target; the layer prepares its own passes reading the backdrop's colour
//! and depth; then a second pass, with the main pass's depth read-only,
//! draws the layer over the main pass's samples (kept for it; without MSAA
//! the backdrop is copied onto the target first, `render::backdrop`) and
//! resolves into the target. The
//! pipelines are in `pipelines`, their shaders in [`shaders`], the
//! uniforms in [`uniforms`].

pub mod builders;
pub mod geometry;
mod layers;
mod meshes;
mod pipelines;
pub mod shaders;
pub mod uniforms;
mod upload;

use glam::Vec4;
use onde_gpu::bindings;

use crate::camera::Camera;
use crate::level::MeshKind;
use crate::scene::Scene;
use builders::{UniformBlock, render_target};
pub use layers::{Backdrop, FrameContext, Layers};
use meshes::UnitMeshes;
/// Whether shaders may load from the main pass's depth (not on OpenGL):
/// where they cannot, the depth is not made sampleable and see-through
/// layers rely on the depth test alone.
pub use onde_gpu::render::depth_loads;
use pipelines::ScenePipelines;
pub use uniforms::{CameraUniform, Lighting, LineVertex, ObjectUniform};

/// Depth buffer format of the main pass.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Samples per pixel when the colour format allows it.
pub const PREFERRED_SAMPLES: u32 = 4;

struct Targets {
    size: (u32, u32),
    /// Sampled too, by see-through layers.
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
    /// The main pass's resolved colour when a see-through layer is drawn.
    backdrop: wgpu::TextureView,
    backdrop_group: wgpu::BindGroup,
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    color_format: wgpu::TextureFormat,
    sample_count: u32,
    camera: UniformBlock<CameraUniform>,
    object_layout: wgpu::BindGroupLayout,
    object_buffer: wgpu::Buffer,
    object_bind_group: wgpu::BindGroup,
    object_stride: u64,
    object_capacity: usize,
    object_staging: Vec<u8>,
    pipelines: ScenePipelines,
    meshes: UnitMeshes,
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
    timer: Option<onde_gpu::PassTimer>,
    /// GPU time of the see-through pass.
    see_through_timer: Option<onde_gpu::PassTimer>,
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
        let visibility = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let camera = UniformBlock::new(device, "render::camera", visibility);
        let object_size = size_of::<ObjectUniform>() as u64;
        let object_layout = bindings::layout(
            device,
            "render::object layout",
            &[bindings::uniform(0, visibility, true, object_size)],
        );
        let object_stride = align_up(
            object_size,
            device.limits().min_uniform_buffer_offset_alignment as u64,
        );
        let object_capacity = 64;
        let (object_buffer, object_bind_group) =
            Self::object_resources(device, &object_layout, object_stride, object_capacity);
        let pipelines = ScenePipelines::new(
            device,
            &camera.layout,
            &object_layout,
            color_format,
            sample_count,
        );
        let line_capacity = 256;
        Self {
            device: device.clone(),
            queue: queue.clone(),
            color_format,
            sample_count,
            camera,
            object_layout,
            object_buffer,
            object_bind_group,
            object_stride,
            object_capacity,
            object_staging: Vec::new(),
            pipelines,
            meshes: UnitMeshes::new(device),
            line_buffer: Self::line_resources(device, line_capacity),
            line_capacity,
            targets: None,
            start: std::time::Instant::now(),
            lighting: Lighting::default(),
            show_container: true,
            container_color: Vec4::new(0.75, 0.9, 1.0, 1.0),
            show_fluid_blocks: true,
            fluid_block_color: Vec4::new(0.1, 0.45, 1.0, 1.0),
            timer: onde_gpu::PassTimer::new(device, queue, 1, "render::timestamps"),
            see_through_timer: onde_gpu::PassTimer::new(
                device,
                queue,
                1,
                "render::see-through timestamps",
            ),
        }
    }

    /// Call after submitting a frame: starts reading its main-pass time.
    pub fn fetch_timing(&mut self) {
        for t in [&mut self.timer, &mut self.see_through_timer]
            .into_iter()
            .flatten()
        {
            t.fetch();
        }
    }

    /// GPU milliseconds of a recent main pass (sky, entities and the opaque
    /// layers), where the adapter has timestamp queries.
    pub fn gpu_ms(&self) -> Option<f32> {
        self.timer.as_ref()?.latest()?.first().copied()
    }

    /// GPU milliseconds of a recent see-through pass (the water's composite),
    /// where one was drawn and the adapter has timestamp queries.
    pub fn see_through_gpu_ms(&self) -> Option<f32> {
        self.see_through_timer.as_ref()?.latest()?.first().copied()
    }

    /// Layout of group 0 ([`CameraUniform`]) for pipelines drawn in `extra`.
    pub fn camera_layout(&self) -> &wgpu::BindGroupLayout {
        &self.camera.layout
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
        let (d, samples) = (&self.device, self.sample_count);
        let sampled = depth_loads(d);
        let depth = render_target(d, "render::depth", size, DEPTH_FORMAT, samples, sampled);
        let format = self.color_format;
        let msaa = (samples > 1)
            .then(|| render_target(d, "render::msaa colour", size, format, samples, false));
        let backdrop = render_target(d, "render::backdrop", size, format, 1, true);
        let backdrop_group = bindings::group(
            d,
            "render::backdrop",
            &self.pipelines.backdrop_layout,
            [wgpu::BindingResource::TextureView(&backdrop)],
        );
        self.targets = Some(Targets {
            size,
            depth,
            msaa,
            backdrop,
            backdrop_group,
        });
    }

    /// The camera uniform for a frame of `size` pixels.
    pub fn camera_uniform(&self, camera: &Camera, size: (u32, u32)) -> CameraUniform {
        let time = self.start.elapsed().as_secs_f32();
        CameraUniform::new(camera, size, &self.lighting, time)
    }

    /// Draws `scene` from `camera` into `target` (of [`Renderer::color_format`]
    /// and `size` pixels), with `layers` (see [`Layers`]).
    pub fn render(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        scene: &Scene,
        camera: &Camera,
        layers: &mut dyn Layers,
    ) {
        if size.0 == 0 || size.1 == 0 {
            return;
        }
        self.ensure_targets(size);
        let uniform = self.camera_uniform(camera, size);
        self.camera.write(&self.queue, &uniform);
        self.upload_objects(scene);
        let line_count = self.upload_lines(scene);

        let targets = self.targets.as_ref().expect("targets made above");
        let see_through = layers.see_through();
        let opaque_out = if see_through {
            &targets.backdrop
        } else {
            target
        };
        let (view, resolve_target) = match &targets.msaa {
            Some(msaa) => (msaa, Some(opaque_out)),
            None => (opaque_out, None),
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
                    // kept for the see-through pass, which draws over it
                    store: if resolve_target.is_some() && !see_through {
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
        pass.set_bind_group(0, &self.camera.group, &[]);
        pass.set_pipeline(&self.pipelines.sky);
        pass.draw(0..3, 0..1);

        // entities: one draw call each
        pass.set_pipeline(&self.pipelines.mesh);
        pass.set_vertex_buffer(0, self.meshes.vertices.slice(..));
        pass.set_index_buffer(self.meshes.indices.slice(..), wgpu::IndexFormat::Uint32);
        for (i, e) in scene.entities.iter().enumerate() {
            let offset = (i as u64 * self.object_stride) as u32;
            pass.set_bind_group(1, &self.object_bind_group, &[offset]);
            let r = self.meshes.range(&e.mesh);
            pass.draw_indexed(r.indices.clone(), r.base_vertex, 0..1);
        }

        // outline of the highlighted box or sphere
        if let Some(h) = scene.highlighted
            && let Some(e) = scene.get(h)
            && !matches!(e.mesh, MeshKind::Plane { .. })
        {
            pass.set_pipeline(&self.pipelines.outline);
            let offset = (h.0 as u64 * self.object_stride) as u32;
            pass.set_bind_group(1, &self.object_bind_group, &[offset]);
            let r = self.meshes.range(&e.mesh);
            pass.draw_indexed(r.indices.clone(), r.base_vertex, 0..1);
        }

        if line_count > 0 {
            pass.set_pipeline(&self.pipelines.lines);
            pass.set_vertex_buffer(0, self.line_buffer.slice(..));
            pass.draw(0..line_count, 0..1);
        }

        let ctx = FrameContext {
            camera_bind_group: &self.camera.group,
            camera_uniform: &uniform,
            camera,
            size,
            color_format: self.color_format,
            depth_format: DEPTH_FORMAT,
            sample_count: self.sample_count,
            render_gpu_ms: gpu_ms,
        };
        layers.opaque(&mut pass, &ctx);
        drop(pass);
        if timed && let Some(t) = &mut self.timer {
            t.finish(encoder);
        }
        if !see_through {
            return;
        }
        let backdrop = Backdrop {
            color: &targets.backdrop,
            depth: &targets.depth,
        };
        layers.prepare_see_through(encoder, &ctx, &backdrop);
        let timer = self.see_through_timer.as_mut().filter(|t| t.can_time());
        let (view, resolve_target) = match &targets.msaa {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("render::see-through pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    // multisampled: the main pass's samples, kept; else the
                    // backdrop is copied in below
                    load: if resolve_target.is_some() {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                    },
                    store: if resolve_target.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            // read-only: the layer is depth-tested against the opaque scene
            // and may read the same depth as a texture
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: None,
                stencil_ops: None,
            }),
            timestamp_writes: timer.as_ref().map(|t| t.render_writes(0)),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if resolve_target.is_none() {
            pass.set_pipeline(&self.pipelines.backdrop);
            pass.set_bind_group(0, &targets.backdrop_group, &[]);
            pass.draw(0..3, 0..1);
        }
        layers.draw_see_through(&mut pass, &ctx);
        drop(pass);
        if let Some(t) = timer {
            t.finish(encoder);
        }
    }
}
