//! Where the fluid plugs in: a [`FluidHook`] is told when a level loads,
//! steps once a frame, draws inside the main pass and adds UI panels. The
//! engine runs alone with [`NoFluid`].

use glam::Vec2;

use crate::camera::{Camera, Ray};
use crate::level::Level;
use crate::render::{Layers, Renderer};
use crate::scene::{EntityId, Scene};

/// Movement: look and walk, no interaction. Interaction: camera frozen,
/// cursor free, click to pick and drag.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    #[default]
    Movement,
    Interaction,
}

impl Mode {
    pub fn toggled(self) -> Self {
        match self {
            Mode::Movement => Mode::Interaction,
            Mode::Interaction => Mode::Movement,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            Mode::Movement => "movement",
            Mode::Interaction => "interaction",
        }
    }
}

/// The pointer as the fluid may want it (push/pull under the cursor).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InteractionState {
    pub mode: Mode,
    /// Cursor in pixels from the top left, when inside the window.
    pub cursor: Option<Vec2>,
    /// The ray under the cursor (interaction mode) or along the view
    /// (movement mode).
    pub pointer_ray: Option<Ray>,
    pub left_down: bool,
    pub right_down: bool,
    /// The entity being dragged.
    pub dragging: Option<EntityId>,
    /// The pour key is held (interaction mode: water pours along the
    /// cursor's ray).
    pub pouring: bool,
}

/// What a hook's [`FluidHook::update`] sees of the frame about to be drawn.
pub struct FrameInput<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    /// Mutable: the fluid's hook moves the dynamic bodies.
    pub scene: &'a mut Scene,
    pub camera: &'a Camera,
    /// Real seconds since the last frame.
    pub dt: f32,
    pub interaction: &'a InteractionState,
    /// Size of the target this frame is drawn into (px).
    pub target_size: (u32, u32),
    /// GPU milliseconds of a recent main pass, where the adapter has
    /// timestamp queries.
    pub render_gpu_ms: Option<f32>,
    /// GPU milliseconds of a recent see-through pass, where one was drawn.
    pub see_through_gpu_ms: Option<f32>,
}

/// Per-frame simulation and drawing beside the engine (the fluid).
/// Every method has a no-op default.
#[allow(unused_variables)]
pub trait FluidHook: Layers {
    /// Once, when the renderer exists: build pipelines here
    /// (`renderer.camera_layout()`, `color_format()`, `sample_count()`,
    /// [`crate::render::DEPTH_FORMAT`]).
    fn init(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, renderer: &Renderer) {}

    /// A level was (re)loaded: rebuild the fluid from `level.fluid_params()`
    /// and `level.particles()`, colliders from `scene.colliders()`. An error
    /// is shown on screen; the level still runs.
    fn on_level_loaded(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        level: &Level,
        scene: &Scene,
    ) -> anyhow::Result<()> {
        Ok(())
    }

    /// Once a frame, before rendering. `frame.scene.colliders()` carries
    /// this frame's collider motion; work may be recorded into `encoder`,
    /// which is submitted with the frame.
    fn update(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut FrameInput) {}

    /// Extra egui panels (windowed runs only).
    fn ui(&mut self, ctx: &egui::Context) {}

    /// A line for the on-screen overlay, e.g. "4 800 particles, 2.1 ms".
    fn status(&self) -> Option<String> {
        None
    }

    /// Whether the hook draws the fluid itself (then the renderer stops
    /// outlining the fluid blocks).
    fn draws_fluid(&self) -> bool {
        false
    }

    /// The hook as `Any`, for tools and tests that know its type.
    fn as_any(&self) -> Option<&dyn std::any::Any> {
        None
    }

    /// As [`FluidHook::as_any`], mutable.
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        None
    }

    /// A level the hook's panel asked for; taken once.
    fn take_level_request(&mut self) -> Option<std::path::PathBuf> {
        None
    }
}

/// No fluid: the engine alone.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoFluid;

impl Layers for NoFluid {}
impl FluidHook for NoFluid {}
