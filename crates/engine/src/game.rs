//! The state one run of the engine advances: the level, its scene, the
//! camera, the pointer and the fluid hook. Windowed and offscreen runs step
//! it the same way ([`Game::update`], [`Game::render`], [`Game::end_frame`]).

use std::path::{Path, PathBuf};

use crate::camera::Camera;
use crate::hook::{FluidHook, FrameInput, InteractionState};
use crate::level::{Level, LevelError, load_level};
use crate::render::Renderer;
use crate::scene::Scene;

pub struct Game {
    pub level: Level,
    pub level_path: PathBuf,
    pub scene: Scene,
    pub camera: Camera,
    pub interaction: InteractionState,
    pub hook: Box<dyn FluidHook>,
    /// The hook's last error, if its `on_level_loaded` failed.
    pub hook_error: Option<String>,
}

impl Game {
    /// A game on `level`; call [`Game::attach`] once a device exists.
    pub fn new(level: Level, level_path: PathBuf, hook: Box<dyn FluidHook>) -> Self {
        Self {
            scene: Scene::from_level(&level),
            camera: Camera::from_start(&level.camera),
            level,
            level_path,
            interaction: InteractionState::default(),
            hook,
            hook_error: None,
        }
    }

    /// Starts the game on a device: the hook builds its pipelines for
    /// `renderer` (which stops outlining the fluid blocks if the hook draws
    /// the fluid), then loads the current level.
    pub fn attach(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, renderer: &mut Renderer) {
        self.hook.init(device, queue, renderer);
        renderer.show_fluid_blocks = !self.hook.draws_fluid();
        self.level_loaded(device, queue);
    }

    /// Tells the hook the current level is loaded.
    pub fn level_loaded(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        self.hook_error = self
            .hook
            .on_level_loaded(device, queue, &self.level, &self.scene)
            .err()
            .map(|e| format!("{e:#}"));
        if let Some(e) = &self.hook_error {
            log::error!("fluid: {e}");
        }
    }

    /// Replaces the level, scene and camera; keeps the mode.
    pub fn set_level(
        &mut self,
        level: Level,
        path: PathBuf,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) {
        self.scene = Scene::from_level(&level);
        self.camera = Camera {
            speed: self.camera.speed,
            ..Camera::from_start(&level.camera)
        };
        self.level = level;
        self.level_path = path;
        self.interaction.dragging = None;
        self.level_loaded(device, queue);
    }

    /// Loads a level file and switches to it; on error nothing changes.
    pub fn switch_to(
        &mut self,
        path: &Path,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<(), LevelError> {
        let level = load_level(path)?;
        self.set_level(level, path.to_path_buf(), device, queue);
        Ok(())
    }

    /// Once a frame before rendering: entity velocities from this frame's
    /// moves, then the hook's step. `size` is the target the frame will be
    /// drawn into by `renderer`.
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        renderer: &Renderer,
        size: (u32, u32),
        dt: f32,
    ) {
        self.scene.update_motion(dt);
        let mut frame = FrameInput {
            device,
            queue,
            scene: &mut self.scene,
            camera: &self.camera,
            dt,
            interaction: &self.interaction,
            target_size: size,
            render_gpu_ms: renderer.gpu_ms(),
            see_through_gpu_ms: renderer.see_through_gpu_ms(),
        };
        self.hook.update(encoder, &mut frame);
    }

    /// Draws the scene, and the hook's layers (see
    /// [`Layers`](crate::render::Layers), which every [`FluidHook`] is).
    pub fn render(
        &mut self,
        renderer: &mut Renderer,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
    ) {
        renderer.render(
            encoder,
            target,
            size,
            &self.scene,
            &self.camera,
            &mut *self.hook,
        );
    }

    /// Once a frame after submitting: this frame's positions become the
    /// previous ones.
    pub fn end_frame(&mut self) {
        self.scene.commit_motion();
    }
}
