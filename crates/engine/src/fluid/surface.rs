//! Screen-space fluid surface, drawn as a see-through layer
//! ([`crate::render::Layers`]) after the opaque scene:
//! 1. `render::fluid_splat`: the particles as spheres into a view-distance
//!    texture, and as soft footprints into a thickness texture, both clipped
//!    by the scene's depth;
//! 2. `render::fluid_filter`: the narrow-range filter melts the spheres into
//!    one smooth surface;
//! 3. `render::fluid_normals`: its normals;
//! 4. `render::fluid_composite`, full screen at the frame's resolution: the
//!    water upsampled with depth awareness, refracting and absorbing the
//!    backdrop, reflecting the sky; then `render::fluid_foam`, the diffuse
//!    particles as soft sprites.
//!
//! Steps 1–3 run at [`SurfaceRenderer::scale`] of the frame's resolution:
//! 1 on a GPU, [`SOFTWARE_SCALE`] on a software adapter; the environment's
//! `ONDE_SURFACE_SCALE` (0.25–1) overrides.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use onde_sph::bindings;
use onde_sph::timing::PassTimer;

use crate::camera::Camera;
use crate::render::builders::{
    PARTICLE_INSTANCES, PipelineSpec, UniformBlock, depth_state, render_pipeline, render_texture,
};
use crate::render::shaders::{self, Shader};
use crate::render::{Backdrop, DEPTH_FORMAT};

/// Renderable everywhere, OpenGL included (32-bit float targets are not);
/// the shaders split the distance over two halves.
const SURFACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const THICKNESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// The surface's resolution on a software adapter, relative to the frame's
/// (a quarter of the pixels to splat and filter); the composite upsamples
/// it with depth awareness.
pub const SOFTWARE_SCALE: f32 = 0.5;
/// The narrow-range filter's radius, in particle radii.
pub const FILTER_RADII: f32 = 2.5;
/// Times the filter runs: twice at 2.5 radii smooths like once at 3.5,
/// with the same 13 × 13 taps at most per pixel, so wide footprints are
/// sampled less sparsely.
const FILTER_PASSES: usize = 2;
/// The texture of `surface` the filter leaves its result in.
const FILTERED: usize = FILTER_PASSES % 2;
/// The depth range it averages over, in particle radii.
pub const FILTER_RANGE_RADII: f32 = 2.0;
/// Beer-Lambert absorption of the water, per channel (1/m): red goes
/// first, as in real water, but about five times faster, so a game-sized
/// pool shows its colour.
pub const ABSORPTION: [f32; 3] = [2.2, 0.9, 0.6];
/// Refractive index of air over water's.
const AIR_OVER_WATER: f32 = 1.0 / 1.333;

/// The prepasses' labels, in order, as their GPU times are reported.
pub const PREPASSES: [&str; 3 + FILTER_PASSES] = [
    "render::fluid_splat depth",
    "render::fluid_splat thickness",
    "render::fluid_filter 1",
    "render::fluid_filter 2",
    "render::fluid_normals",
];

/// `FluidView` in `shaders/render/fluid_common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FluidView {
    pub view: [[f32; 4]; 4],
    pub proj: [[f32; 4]; 4],
    pub inv_proj: [[f32; 4]; 4],
    /// width, height, 1/width, 1/height (px) of the surface textures.
    pub viewport: [f32; 4],
    /// width, height, 1/width, 1/height (px) of the frame.
    pub target_size: [f32; 4],
    /// Beer-Lambert coefficients per channel (1/m); w: refraction index ratio.
    pub absorption: [f32; 4],
    /// Particle splat radius (m).
    pub radius: f32,
    /// [`super::ColorMode`] as a number.
    pub mode: u32,
    pub rest_density: f32,
    /// The narrow-range filter's radius (m).
    pub filter_radius: f32,
    /// The depth range it averages over (m).
    pub filter_range: f32,
    /// What one particle adds to the thickness (m³).
    pub particle_volume: f32,
    /// 1: the composite draws the surface's coverage in white, nothing
    /// else; 2: its thickness (1 m white).
    pub debug: u32,
    pub _pad: f32,
}

/// The composite's debug views.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SurfaceDebug {
    /// The water.
    #[default]
    None = 0,
    /// The surface's coverage: white where the fluid is, black elsewhere.
    Coverage = 1,
    /// The thickness along the view ray, as grey (1 m white, linear).
    Thickness = 2,
}

/// What one frame of the surface needs to know of the fluid.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceStyle {
    /// Splat radius (m).
    pub radius: f32,
    pub mode: u32,
    pub rest_density: f32,
    /// m / ρ0 (m³).
    pub particle_volume: f32,
}

/// The composite's texture group: (surface size, backdrop generation).
type Key = ((u32, u32), u64);

struct Targets {
    size: (u32, u32),
    /// Splatted distance, then filtered back and forth between the two.
    surface: [wgpu::TextureView; 2],
    normals_texture: wgpu::Texture,
    normals: wgpu::TextureView,
    thickness: wgpu::TextureView,
    depth: wgpu::TextureView,
    /// Each of `surface` as a source.
    source_groups: [wgpu::BindGroup; 2],
    /// Groups that hold the backdrop, made again when it changes.
    backdrop_groups: Option<(Key, wgpu::BindGroup, wgpu::BindGroup)>,
}

pub struct SurfaceRenderer {
    splat_depth: wgpu::RenderPipeline,
    splat_thickness: wgpu::RenderPipeline,
    filter: wgpu::RenderPipeline,
    normals: wgpu::RenderPipeline,
    composite: wgpu::RenderPipeline,
    foam: wgpu::RenderPipeline,
    texture_layout: wgpu::BindGroupLayout,
    scene_layout: wgpu::BindGroupLayout,
    composite_layout: wgpu::BindGroupLayout,
    view: UniformBlock<FluidView>,
    targets: Option<Targets>,
    /// On OpenGL, bound instead of the scene's depth, which GL's shaders
    /// cannot load from (theirs find nothing in front; see `composed_for`).
    depth_stand_in: Option<wgpu::TextureView>,
    timer: Option<PassTimer>,
    /// The surface's resolution relative to the frame's (0.25–1).
    pub scale: f32,
    /// Beer-Lambert coefficients per channel (1/m).
    pub absorption: Vec3,
    /// What the composite draws instead of water, for tests.
    pub debug: SurfaceDebug,
}

/// `shader` composed for a main pass of `samples` samples per pixel: the
/// prelude's `SceneDepth` becomes the multisampled depth texture where
/// there are several; where `depth_loads` is false (OpenGL, whose shading
/// language cannot load from a depth texture) `scene_depth_at` finds
/// nothing in front, and the see-through pass's depth test alone hides
/// water behind entities.
pub fn composed_for(shader: &Shader, samples: u32, depth_loads: bool) -> String {
    let mut source = shader.composed();
    if samples > 1 {
        source = source.replacen(
            "alias SceneDepth = texture_depth_2d;",
            "alias SceneDepth = texture_depth_multisampled_2d;",
            1,
        );
    }
    if !depth_loads {
        source = source.replacen(
            "    return textureLoad(t, p, 0);\n}",
            "    return 1.0;\n}",
            1,
        );
    }
    source
}

fn module(
    device: &wgpu::Device,
    shader: &Shader,
    samples: u32,
    depth_loads: bool,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(shader.label),
        source: wgpu::ShaderSource::Wgsl(composed_for(shader, samples, depth_loads).into()),
    })
}

impl SurfaceRenderer {
    /// `camera_layout`: the renderer's camera group; `color_format`: the
    /// frame's; `scene_samples`: the main pass's samples per pixel (its
    /// depth is read here); `software`: the adapter is a CPU one.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        camera_layout: &wgpu::BindGroupLayout,
        color_format: wgpu::TextureFormat,
        scene_samples: u32,
        software: bool,
    ) -> Self {
        let view_size = size_of::<FluidView>() as u64;
        let view_entry =
            bindings::uniform(0, wgpu::ShaderStages::VERTEX_FRAGMENT, false, view_size);
        let view_layout = bindings::layout(device, "render::fluid view", &[view_entry]);
        let texture_layout =
            bindings::layout(device, "render::fluid source", &[bindings::texture(0)]);
        let ms = scene_samples > 1;
        let scene_layout = bindings::layout(
            device,
            "render::fluid scene depth",
            &[bindings::depth_texture(0, ms)],
        );
        let composite_layout = bindings::layout(
            device,
            "render::fluid_composite inputs",
            &[
                bindings::texture(0),
                bindings::texture(1),
                bindings::texture(2),
                bindings::texture(3),
                bindings::depth_texture(4, ms),
            ],
        );
        let loads = crate::render::depth_loads(device);
        let splat = module(device, &shaders::FLUID_SPLAT, scene_samples, loads);
        let filter = module(device, &shaders::FLUID_FILTER, scene_samples, loads);
        let normals = module(device, &shaders::FLUID_NORMALS, scene_samples, loads);
        let composite = module(device, &shaders::FLUID_COMPOSITE, scene_samples, loads);
        let foam = module(device, &shaders::FLUID_FOAM, scene_samples, loads);
        // the see-through pass: tested against the scene's depth, read-only
        let tested = || Some(depth_state(false, wgpu::CompareFunction::Less));
        let premultiplied = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent::OVER,
        };
        let additive = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent::OVER,
        };
        let spec = |label, module, vertex, groups, particles: bool| PipelineSpec {
            label,
            module,
            vertex,
            fragment: "fs_main",
            groups,
            buffers: if particles { &PARTICLE_INSTANCES } else { &[] },
            primitive: wgpu::PrimitiveState::default(),
            target: SURFACE_FORMAT.into(),
            depth: None,
            samples: 1,
        };
        let v = &view_layout;
        Self {
            splat_depth: render_pipeline(
                device,
                PipelineSpec {
                    fragment: "fs_depth",
                    depth: Some(depth_state(true, wgpu::CompareFunction::Less)),
                    ..spec(PREPASSES[0], &splat, "vs_main", &[v, &scene_layout], true)
                },
            ),
            splat_thickness: render_pipeline(
                device,
                PipelineSpec {
                    fragment: "fs_thickness",
                    target: wgpu::ColorTargetState {
                        format: THICKNESS_FORMAT,
                        blend: Some(additive),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                    ..spec(
                        PREPASSES[1],
                        &splat,
                        "vs_thickness",
                        &[v, &scene_layout],
                        true,
                    )
                },
            ),
            filter: render_pipeline(
                device,
                spec(
                    shaders::FLUID_FILTER.label,
                    &filter,
                    "vs_fullscreen",
                    &[v, &texture_layout],
                    false,
                ),
            ),
            normals: render_pipeline(
                device,
                PipelineSpec {
                    target: NORMAL_FORMAT.into(),
                    ..spec(
                        shaders::FLUID_NORMALS.label,
                        &normals,
                        "vs_fullscreen",
                        &[v, &texture_layout],
                        false,
                    )
                },
            ),
            composite: render_pipeline(
                device,
                PipelineSpec {
                    target: color_format.into(),
                    depth: tested(),
                    samples: scene_samples,
                    ..spec(
                        shaders::FLUID_COMPOSITE.label,
                        &composite,
                        "vs_fullscreen",
                        &[v, camera_layout, &composite_layout],
                        false,
                    )
                },
            ),
            foam: render_pipeline(
                device,
                PipelineSpec {
                    target: wgpu::ColorTargetState {
                        format: color_format,
                        blend: Some(premultiplied),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                    depth: tested(),
                    samples: scene_samples,
                    ..spec(
                        shaders::FLUID_FOAM.label,
                        &foam,
                        "vs_main",
                        &[v, camera_layout],
                        true,
                    )
                },
            ),
            texture_layout,
            scene_layout,
            composite_layout,
            view: UniformBlock::with_layout(device, "render::fluid view", &view_layout),
            targets: None,
            depth_stand_in: (!loads).then(|| {
                render_texture(
                    device,
                    "render::fluid depth stand-in",
                    (1, 1),
                    DEPTH_FORMAT,
                    scene_samples,
                    wgpu::TextureUsages::TEXTURE_BINDING,
                )
                .create_view(&Default::default())
            }),
            timer: PassTimer::new(device, queue, PREPASSES.len(), "render::fluid timestamps"),
            // ONDE_SURFACE_SCALE overrides, as ONDE_RENDER_SCALE does the scene's
            scale: std::env::var("ONDE_SURFACE_SCALE")
                .ok()
                .and_then(|v| v.parse::<f32>().ok())
                .filter(|v| v.is_finite())
                .map(|v| v.clamp(0.25, 1.0))
                .unwrap_or(if software { SOFTWARE_SCALE } else { 1.0 }),
            absorption: Vec3::from(ABSORPTION),
            debug: SurfaceDebug::None,
        }
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let texture = |label, format, extra| {
            render_texture(device, label, size, format, 1, extra).create_view(&Default::default())
        };
        let sampled = wgpu::TextureUsages::TEXTURE_BINDING;
        let surface = [
            texture("render::fluid surface a", SURFACE_FORMAT, sampled),
            texture("render::fluid surface b", SURFACE_FORMAT, sampled),
        ];
        let normals_texture = render_texture(
            device,
            "render::fluid normals",
            size,
            NORMAL_FORMAT,
            1,
            sampled | wgpu::TextureUsages::COPY_SRC,
        );
        let normals = normals_texture.create_view(&Default::default());
        let thickness = texture("render::fluid thickness", THICKNESS_FORMAT, sampled);
        let depth = texture(
            "render::fluid depth",
            DEPTH_FORMAT,
            wgpu::TextureUsages::empty(),
        );
        let source = |label, view: &wgpu::TextureView| {
            let r = wgpu::BindingResource::TextureView(view);
            bindings::group(device, label, &self.texture_layout, [r])
        };
        self.targets = Some(Targets {
            size,
            source_groups: [0, 1].map(|i| source("render::fluid source", &surface[i])),
            surface,
            normals_texture,
            normals,
            thickness,
            depth,
            backdrop_groups: None,
        });
    }

    fn ensure_backdrop_groups(&mut self, device: &wgpu::Device, backdrop: &Backdrop) {
        let Some(t) = &mut self.targets else { return };
        let key = (t.size, backdrop.generation);
        if t.backdrop_groups.as_ref().is_some_and(|g| g.0 == key) {
            return;
        }
        let view = wgpu::BindingResource::TextureView;
        let scene = bindings::group(
            device,
            "render::fluid scene depth",
            &self.scene_layout,
            [view(self.depth_stand_in.as_ref().unwrap_or(backdrop.depth))],
        );
        let composite = bindings::group(
            device,
            "render::fluid_composite inputs",
            &self.composite_layout,
            [
                view(&t.surface[FILTERED]),
                view(&t.normals),
                view(&t.thickness),
                view(backdrop.color),
                view(self.depth_stand_in.as_ref().unwrap_or(backdrop.depth)),
            ],
        );
        t.backdrop_groups = Some((key, scene, composite));
    }

    /// Splats, filters and takes the normals of this frame's surface, after
    /// the main pass, reading its depth in `backdrop`.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        camera: &Camera,
        target_size: (u32, u32),
        style: SurfaceStyle,
        particles: (&wgpu::Buffer, &wgpu::Buffer, u32),
        backdrop: &Backdrop,
    ) {
        let scale = self.scale.clamp(0.25, 1.0);
        let size = (
            ((target_size.0 as f32 * scale).round() as u32).max(1),
            ((target_size.1 as f32 * scale).round() as u32).max(1),
        );
        self.ensure_targets(device, size);
        self.ensure_backdrop_groups(device, backdrop);
        let (w, h) = (size.0 as f32, size.1 as f32);
        let (tw, th) = (target_size.0.max(1) as f32, target_size.1.max(1) as f32);
        // the frame's projection, so surface texels and frame pixels share rays
        let proj = camera.projection(tw / th);
        let a = self.absorption;
        self.view.write(
            queue,
            &FluidView {
                view: camera.view().to_cols_array_2d(),
                proj: proj.to_cols_array_2d(),
                inv_proj: proj.inverse().to_cols_array_2d(),
                viewport: [w, h, 1.0 / w, 1.0 / h],
                target_size: [tw, th, 1.0 / tw, 1.0 / th],
                absorption: [a.x, a.y, a.z, AIR_OVER_WATER],
                radius: style.radius,
                mode: style.mode,
                rest_density: style.rest_density,
                filter_radius: FILTER_RADII * style.radius,
                filter_range: FILTER_RANGE_RADII * style.radius,
                particle_volume: style.particle_volume,
                debug: self.debug as u32,
                _pad: 0.0,
            },
        );
        let Some(t) = &self.targets else { return };
        let Some((_, scene_group, _)) = &t.backdrop_groups else {
            return;
        };
        let timer = self.timer.as_mut().filter(|t| t.can_time());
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
        let writes = |i| timer.as_ref().map(|t| t.render_writes(i));
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(PREPASSES[0]),
                color_attachments: &[color(&t.surface[0], clear)],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: writes(0),
                ..Default::default()
            });
            pass.set_pipeline(&self.splat_depth);
            pass.set_bind_group(0, &self.view.group, &[]);
            pass.set_bind_group(1, scene_group, &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..count);
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(PREPASSES[1]),
                color_attachments: &[color(&t.thickness, clear)],
                timestamp_writes: writes(1),
                ..Default::default()
            });
            pass.set_pipeline(&self.splat_thickness);
            pass.set_bind_group(0, &self.view.group, &[]);
            pass.set_bind_group(1, scene_group, &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..count);
        }
        // filter a -> b -> a ..., then the normals of the last
        let mut passes: Vec<(
            usize,
            &wgpu::RenderPipeline,
            &wgpu::BindGroup,
            &wgpu::TextureView,
        )> = (0..FILTER_PASSES)
            .map(|k| {
                (
                    2 + k,
                    &self.filter,
                    &t.source_groups[k % 2],
                    &t.surface[1 - k % 2],
                )
            })
            .collect();
        passes.push((
            2 + FILTER_PASSES,
            &self.normals,
            &t.source_groups[FILTERED],
            &t.normals,
        ));
        for (i, pipeline, group, out) in passes {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(PREPASSES[i]),
                color_attachments: &[color(out, wgpu::LoadOp::Load)],
                timestamp_writes: writes(i),
                ..Default::default()
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.view.group, &[]);
            pass.set_bind_group(1, group, &[]);
            pass.draw(0..3, 0..1);
        }
        if let Some(t) = timer {
            t.finish(encoder);
        }
    }

    /// Draws the water over the backdrop, full screen, in the see-through
    /// pass, then the diffuse particles `foam` (positions, velocities,
    /// slots) over it.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        camera_group: &wgpu::BindGroup,
        foam: Option<(&wgpu::Buffer, &wgpu::Buffer, u32)>,
    ) {
        let Some(t) = &self.targets else { return };
        let Some((_, _, composite_group)) = &t.backdrop_groups else {
            return;
        };
        pass.set_pipeline(&self.composite);
        pass.set_bind_group(0, &self.view.group, &[]);
        pass.set_bind_group(1, camera_group, &[]);
        pass.set_bind_group(2, composite_group, &[]);
        pass.draw(0..3, 0..1);
        if let Some((positions, velocities, slots)) = foam {
            pass.set_pipeline(&self.foam);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, velocities.slice(..));
            pass.draw(0..6, 0..slots);
        }
    }

    /// Call after submitting a frame: starts reading its prepasses' times.
    pub fn fetch_timing(&mut self) {
        if let Some(t) = &mut self.timer {
            t.fetch();
        }
    }

    /// GPU milliseconds of each of [`PREPASSES`] in a recent frame, where
    /// the adapter has timestamp queries.
    pub fn gpu_ms(&self) -> Option<Vec<f32>> {
        self.timer.as_ref()?.latest()
    }

    /// The surface textures' size (px), once a frame was prepared.
    pub fn size(&self) -> Option<(u32, u32)> {
        self.targets.as_ref().map(|t| t.size)
    }

    /// The last frame's view-space normals, row by row (w = 1 where there
    /// is fluid), read back with a stall: for tests and tools.
    pub fn read_normals(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> anyhow::Result<Vec<[f32; 4]>> {
        let t = self
            .targets
            .as_ref()
            .ok_or_else(|| anyhow::anyhow!("no surface drawn yet"))?;
        let bytes = crate::offscreen::read_texture(device, queue, &t.normals_texture, 8)?;
        Ok(bytes
            .chunks_exact(8)
            .map(|c| {
                std::array::from_fn(|i| f16_to_f32(u16::from_le_bytes([c[2 * i], c[2 * i + 1]])))
            })
            .collect())
    }
}

/// An IEEE half float's value.
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let mantissa = (h & 0x3ff) as f32 / 1024.0;
    sign * match exp {
        0 => mantissa * 2f32.powi(-14),
        31 if mantissa == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        _ => (1.0 + mantissa) * 2f32.powi(exp - 15),
    }
}
