//! Screen-space water for any wgpu renderer: the particles of a fluid
//! (Onde's [`onde-sph`](https://docs.rs/onde-sph), or any buffer of
//! `vec4<f32>` positions and velocities) drawn as one smooth surface that
//! refracts and absorbs the scene behind it, reflects the sky and carries
//! foam.
//!
//! A frame, after the caller has drawn its opaque scene:
//! 1. [`WaterRenderer::prepare`] (its own passes, into its own textures):
//!    `water::splat` the particles as spheres into a view-distance texture
//!    and as soft footprints into a thickness texture, both clipped by the
//!    scene's depth; `water::filter` the narrow-range filter (Truong &
//!    Yuksel 2018) melts the spheres into one surface; `water::normals`.
//! 2. [`WaterRenderer::draw`], inside the caller's pass over its frame
//!    (colour target of [`WaterConfig::color_format`], the scene's depth
//!    attached read-only): `water::composite` upsamples the surface with
//!    depth awareness and draws the water over a copy of the scene's colour
//!    (refraction, Beer–Lambert absorption by thickness, Fresnel sky, sun),
//!    then `water::foam` the diffuse particles as soft sprites.
//!
//! The caller hands over its own matrices ([`WaterView`]), its scene's
//! colour and depth ([`SceneTextures`]) and the particle buffers; the
//! renderer takes none of an engine's types.
//!
//! ```no_run
//! # fn frame(device: &wgpu::Device, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder,
//! #          frame_view: &wgpu::TextureView, scene_copy: &wgpu::TextureView,
//! #          depth: &wgpu::TextureView, positions: &wgpu::Buffer, velocities: &wgpu::Buffer,
//! #          count: u32, view: glam::Mat4, proj: glam::Mat4) {
//! use onde_water::{Particles, SceneTextures, WaterConfig, WaterRenderer, WaterStyle, WaterView};
//! let config = WaterConfig::new(wgpu::TextureFormat::Rgba8UnormSrgb, wgpu::TextureFormat::Depth32Float);
//! let mut water = WaterRenderer::new(device, queue, &config);
//! // each frame, after the opaque scene was drawn and its colour copied:
//! let scene = SceneTextures { color: scene_copy, depth };
//! let particles = Particles { positions, velocities, count, live: None };
//! water.prepare(device, queue, encoder, &WaterView::new(view, proj), (1280, 720),
//!               WaterStyle::water(0.02, 1000.0), particles, scene);
//! let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
//!     label: Some("water"),
//!     color_attachments: &[Some(wgpu::RenderPassColorAttachment {
//!         view: frame_view, depth_slice: None, resolve_target: None,
//!         ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
//!     })],
//!     depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
//!         view: depth, depth_ops: None, stencil_ops: None, // read-only
//!     }),
//!     ..Default::default()
//! });
//! water.draw(&mut pass, None);
//! # }
//! ```

#![warn(missing_docs)]

mod pipelines;
mod record;
pub mod shaders;
mod targets;
mod uniforms;

use glam::Vec3;

use onde_gpu::render::UniformBlock;
use onde_gpu::render::render_texture;
use onde_gpu::timing::PassTimer;

pub use onde_gpu::render::depth_loads;
pub use pipelines::composed_for;
pub use uniforms::{FluidView, SurfaceDebug, WaterStyle, WaterView};

use pipelines::Pipelines;
use targets::Targets;

/// Renderable everywhere, OpenGL included (32-bit float targets are not);
/// the shaders split the distance over two halves.
const SURFACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const THICKNESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// The splat pass's own depth buffer (the nearest sphere).
const SPLAT_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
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
    "water::splat depth",
    "water::splat thickness",
    "water::filter 1",
    "water::filter 2",
    "water::normals",
];

/// What the renderer draws into, fixed for its life.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterConfig {
    /// The frame's colour format: the target of [`WaterRenderer::draw`],
    /// and that of the scene copy in [`SceneTextures::color`].
    pub color_format: wgpu::TextureFormat,
    /// The scene's depth format (the pass of [`WaterRenderer::draw`]
    /// attaches it read-only).
    pub depth_format: wgpu::TextureFormat,
    /// Samples per pixel of the scene's depth and of the frame's pass.
    pub scene_samples: u32,
    /// The surface's resolution relative to the frame's (0.25–1).
    pub scale: f32,
}

impl WaterConfig {
    /// One sample per pixel, the surface at the frame's resolution.
    ///
    /// ```
    /// let c = onde_water::WaterConfig::new(
    ///     wgpu::TextureFormat::Bgra8UnormSrgb,
    ///     wgpu::TextureFormat::Depth32Float,
    /// );
    /// assert_eq!((c.scene_samples, c.scale), (1, 1.0));
    /// ```
    pub fn new(color_format: wgpu::TextureFormat, depth_format: wgpu::TextureFormat) -> Self {
        Self {
            color_format,
            depth_format,
            scene_samples: 1,
            scale: 1.0,
        }
    }

    /// [`SOFTWARE_SCALE`] on a software adapter (llvmpipe, lavapipe, WARP),
    /// 1 on a GPU.
    pub fn scaled_for(mut self, device: &wgpu::Device) -> Self {
        let software = device.adapter_info().device_type == wgpu::DeviceType::Cpu;
        self.scale = if software { SOFTWARE_SCALE } else { 1.0 };
        self
    }
}

/// The opaque scene the water is seen against, as the caller drew it.
#[derive(Clone, Copy, Debug)]
pub struct SceneTextures<'a> {
    /// Its colour, one sample per pixel, of [`WaterConfig::color_format`],
    /// bindable (TEXTURE_BINDING), and not the target the water is drawn
    /// into (a copy or a resolve of it).
    pub color: &'a wgpu::TextureView,
    /// Its depth at [`WaterConfig::scene_samples`], bindable
    /// (TEXTURE_BINDING; not read on OpenGL).
    pub depth: &'a wgpu::TextureView,
}

/// The particles to draw: two buffers with VERTEX usage, `vec4<f32>` per
/// particle, the first `count` drawn. Onde's `Fluid::positions_buffer`
/// (xyz m, w density) and `Fluid::velocities_buffer` (xyz m/s, w pressure).
#[derive(Clone, Copy, Debug)]
pub struct Particles<'a> {
    /// xyz (m), w: density (kg/m³).
    pub positions: &'a wgpu::Buffer,
    /// xyz (m/s), w: pressure (Pa).
    pub velocities: &'a wgpu::Buffer,
    /// How many to draw: all of them, or where `live` is given, at most
    /// the buffers' slots.
    pub count: u32,
    /// Where the living count lies on the GPU (Onde's
    /// `Fluid::count_buffer()`: a buffer and a byte offset): the splats are
    /// then an indirect draw of that many, copied each frame, so a fluid
    /// whose particles come and go is drawn without a read-back. `None`:
    /// draw `count`.
    pub live: Option<(&'a wgpu::Buffer, u64)>,
}

/// The screen-space water: its pipelines, its textures (made at the first
/// [`WaterRenderer::prepare`] and again when the frame's size changes) and
/// its timers.
pub struct WaterRenderer {
    pipelines: Pipelines,
    view: UniformBlock<FluidView>,
    targets: Option<Targets>,
    /// On OpenGL, bound instead of the scene's depth, which GL's shaders
    /// cannot load from (they find nothing in front; see [`composed_for`]).
    depth_stand_in: Option<wgpu::TextureView>,
    timer: Option<PassTimer>,
    /// The splats' indirect draw, where the living count is on the GPU.
    splats: onde_gpu::IndirectInstances,
    /// The surface's resolution relative to the frame's (0.25–1).
    pub scale: f32,
    /// Beer-Lambert coefficients per channel (1/m).
    pub absorption: Vec3,
    /// What the composite draws instead of water, for tests.
    pub debug: SurfaceDebug,
}

impl WaterRenderer {
    /// The pipelines for `config`. Its GPU timers run where the device has
    /// `TIMESTAMP_QUERY`.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, config: &WaterConfig) -> Self {
        let pipelines = Pipelines::new(device, config);
        let view = UniformBlock::with_layout(device, "water view", &pipelines.layouts.view);
        let depth_stand_in = (!depth_loads(device)).then(|| {
            render_texture(
                device,
                "water depth stand-in",
                (1, 1),
                config.depth_format,
                config.scene_samples,
                wgpu::TextureUsages::TEXTURE_BINDING,
            )
            .create_view(&Default::default())
        });
        Self {
            pipelines,
            view,
            targets: None,
            depth_stand_in,
            timer: PassTimer::new(device, queue, PREPASSES.len(), "water timestamps"),
            splats: onde_gpu::IndirectInstances::new(device, "water splats", 6),
            scale: config.scale,
            absorption: Vec3::from(ABSORPTION),
            debug: SurfaceDebug::None,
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
}
