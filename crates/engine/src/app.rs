//! The windowed game: a winit 0.30 [`ApplicationHandler`] around a
//! [`Game`]. The frame loop is [`App::frame`]: input → camera → hook step →
//! render → egui → present.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use glam::Vec2;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{
    DeviceEvent, DeviceId, ElementState, MouseButton, MouseScrollDelta, WindowEvent,
};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, OwnedDisplayHandle};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{CursorGrabMode, Window, WindowId};

use crate::camera::Ray;
use crate::game::Game;
use crate::hook::{FluidHook, Mode, NoFluid};
use crate::input::InputState;
use crate::level::{available_levels, load_level};
use crate::picking::{Drag, pick};
use crate::render::Renderer;
use crate::ui::{Hud, Ui, build_panels};

/// How to start the windowed game.
pub struct AppOptions {
    /// A level file (see [`crate::level::resolve_level`]).
    pub level: PathBuf,
    /// Initial window size (physical pixels).
    pub size: (u32, u32),
    /// Wait for vertical sync (`PresentMode::AutoVsync`); else `AutoNoVsync`.
    pub vsync: bool,
    /// Quit after this many frames (for smoke tests); `None`: run until closed.
    pub exit_after_frames: Option<u64>,
    /// The fluid; [`NoFluid`] runs the engine alone.
    pub hook: Box<dyn FluidHook>,
}

impl AppOptions {
    pub fn new(level: PathBuf) -> Self {
        Self {
            level,
            size: (1280, 720),
            vsync: true,
            exit_after_frames: None,
            hook: Box::new(NoFluid),
        }
    }
}

/// Opens the window and runs until it is closed. Errors (a bad level, no
/// adapter, no display) are returned, not panicked.
pub fn run(options: AppOptions) -> anyhow::Result<()> {
    let level = load_level(&options.level)?;
    let event_loop = EventLoop::new().context("cannot open a window (no display?)")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let display = event_loop.owned_display_handle();
    let game = Game::new(level, options.level.clone(), options.hook);
    let mut app = App {
        game,
        gfx: None,
        display,
        size: options.size,
        vsync: options.vsync,
        exit_after_frames: options.exit_after_frames,
        frames: 0,
        input: InputState::default(),
        captured: false,
        drag: None,
        cursor: None,
        last_frame: None,
        started: None,
        fps: FpsCounter::default(),
        message: None,
        show_help: false,
        fatal: None,
    };
    event_loop.run_app(&mut app).context("event loop")?;
    match app.fatal.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The window and everything drawn into it.
struct Gfx {
    window: Arc<Window>,
    instance: wgpu::Instance,
    surface: wgpu::Surface<'static>,
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    /// sRGB view of the surface textures (the scene).
    view_format: wgpu::TextureFormat,
    /// Non-sRGB view of the same textures (egui blends in gamma space).
    ui_format: wgpu::TextureFormat,
    renderer: Renderer,
    ui: Ui,
    /// The 3D scene is drawn at this fraction of the window's resolution
    /// and scaled up (egui stays sharp): 0.5 on software adapters, where
    /// every pixel is shaded on the CPU; 1 on GPUs. `ONDE_RENDER_SCALE`
    /// overrides it (0.25 ..= 1).
    render_scale: f32,
    scaled: Option<((u32, u32), wgpu::TextureView)>,
    blitter: wgpu::util::TextureBlitter,
}

impl Gfx {
    fn new(
        event_loop: &ActiveEventLoop,
        display: OwnedDisplayHandle,
        size: (u32, u32),
        vsync: bool,
    ) -> anyhow::Result<Self> {
        let attributes = Window::default_attributes()
            .with_title("Onde")
            .with_inner_size(PhysicalSize::new(size.0.max(1), size.1.max(1)));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .context("creating the window")?,
        );
        let backends = onde_sph::device::backends_from_env()?;
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(display));
        desc.backends = backends;
        desc.flags = onde_sph::device::instance_flags(desc.flags);
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .context("creating the window surface")?;
        let adapter = match onde_sph::device::best_adapter(&instance, backends)
            .filter(|a| a.is_surface_supported(&surface))
        {
            Some(a) => a,
            None => pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            }))
            .context("no graphics adapter can present to this window")?,
        };
        let info = adapter.get_info();
        log::info!("adapter: {} on {:?}", info.name, info.backend);
        let (device, queue) = onde_sph::device::open_device(&adapter)?;
        device.on_uncaptured_error(Arc::new(|e| log::error!("wgpu: {e}")));

        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .context("the surface supports no format")?;
        let view_format = format.add_srgb_suffix();
        let ui_format = format.remove_srgb_suffix();
        let inner = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: inner.width,
            height: inner.height,
            present_mode: if vsync {
                wgpu::PresentMode::AutoVsync
            } else {
                wgpu::PresentMode::AutoNoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: [view_format, ui_format]
                .into_iter()
                .filter(|f| *f != format)
                .collect(),
        };
        // a software adapter (lavapipe, llvmpipe) pays for every sample on
        // the CPU: draw without MSAA there to stay interactive
        let software = adapter.get_info().device_type == wgpu::DeviceType::Cpu;
        let render_scale = std::env::var("ONDE_RENDER_SCALE")
            .ok()
            .and_then(|v| v.parse::<f32>().ok())
            .filter(|v| v.is_finite())
            .map(|v| v.clamp(0.25, 1.0))
            .unwrap_or(if software { 0.5 } else { 1.0 });
        let blitter = wgpu::util::TextureBlitter::new(&device, view_format);
        let renderer = if software {
            Renderer::with_sample_count(&device, &queue, view_format, 1)
        } else {
            Renderer::new(&device, &queue, view_format)
        };
        let ui = Ui::new(&window, &device, ui_format);
        let mut gfx = Self {
            window,
            instance,
            surface,
            adapter,
            device,
            queue,
            config,
            view_format,
            ui_format,
            renderer,
            ui,
            render_scale,
            scaled: None,
            blitter,
        };
        gfx.configure();
        Ok(gfx)
    }

    fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// The reduced-resolution target for a window of `w` x `h`.
    fn scaled_target(&mut self, w: u32, h: u32) -> ((u32, u32), wgpu::TextureView) {
        let size = (
            ((w as f32 * self.render_scale) as u32).max(1),
            ((h as f32 * self.render_scale) as u32).max(1),
        );
        if self.scaled.as_ref().is_none_or(|(s, _)| *s != size) {
            let texture = self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("app::scaled scene"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.view_format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            self.scaled = Some((size, texture.create_view(&Default::default())));
        }
        self.scaled.clone().expect("just made")
    }

    fn minimised(&self) -> bool {
        self.config.width == 0 || self.config.height == 0
    }

    fn resize(&mut self, size: PhysicalSize<u32>) {
        let max = self.device.limits().max_texture_dimension_2d;
        self.config.width = size.width.min(max);
        self.config.height = size.height.min(max);
        self.configure();
    }

    /// Configures the surface unless the window has no area.
    fn configure(&mut self) {
        if !self.minimised() {
            self.surface.configure(&self.device, &self.config);
        }
    }

    /// After `Lost`: a new surface for the same window.
    fn recreate_surface(&mut self) {
        match self.instance.create_surface(self.window.clone()) {
            Ok(surface) => {
                self.surface = surface;
                if !self.adapter.is_surface_supported(&self.surface) {
                    log::error!("the recreated surface is not supported by the adapter");
                }
                self.configure();
            }
            Err(e) => log::error!("recreating the surface: {e}"),
        }
    }
}

#[derive(Default)]
struct FpsCounter {
    frames: u32,
    since: Option<Instant>,
    fps: f32,
    frame_ms: f32,
}

impl FpsCounter {
    fn tick(&mut self, now: Instant) {
        self.frames += 1;
        let since = *self.since.get_or_insert(now);
        let span = now.duration_since(since).as_secs_f32();
        if span >= 0.5 {
            self.fps = self.frames as f32 / span;
            self.frame_ms = 1000.0 * span / self.frames as f32;
            self.frames = 0;
            self.since = Some(now);
        }
    }
}

/// The windowed game. See [`App::frame`] for one frame.
pub struct App {
    /// Level, scene, camera, pointer and fluid hook.
    pub game: Game,
    gfx: Option<Gfx>,
    display: OwnedDisplayHandle,
    size: (u32, u32),
    vsync: bool,
    exit_after_frames: Option<u64>,
    frames: u64,
    input: InputState,
    /// Cursor grabbed and hidden for mouse look.
    captured: bool,
    drag: Option<Drag>,
    cursor: Option<Vec2>,
    last_frame: Option<Instant>,
    /// When the first frame was drawn (the exit log's wall time).
    started: Option<Instant>,
    fps: FpsCounter,
    message: Option<(String, bool, Instant)>,
    show_help: bool,
    fatal: Option<anyhow::Error>,
}

impl App {
    fn set_message(&mut self, text: String, error: bool) {
        if error {
            log::error!("{text}");
        } else {
            log::info!("{text}");
        }
        self.message = Some((text, error, Instant::now()));
    }

    fn capture_cursor(&mut self, capture: bool) {
        let Some(gfx) = &self.gfx else { return };
        let w = &gfx.window;
        if capture {
            let grabbed = w
                .set_cursor_grab(CursorGrabMode::Locked)
                .or_else(|_| w.set_cursor_grab(CursorGrabMode::Confined));
            if let Err(e) = grabbed {
                log::warn!("cannot grab the cursor: {e}");
            }
            w.set_cursor_visible(false);
        } else {
            let _ = w.set_cursor_grab(CursorGrabMode::None);
            w.set_cursor_visible(true);
        }
        self.captured = capture;
        self.input.look = Vec2::ZERO;
    }

    fn set_mode(&mut self, mode: Mode) {
        self.game.interaction.mode = mode;
        self.input.release_all();
        self.drag = None;
        self.game.interaction.dragging = None;
        match mode {
            Mode::Movement => {
                self.game.scene.highlighted = None;
                self.capture_cursor(true);
            }
            Mode::Interaction => self.capture_cursor(false),
        }
    }

    /// Switches to a level file; on error the current level keeps running.
    fn switch_level(&mut self, path: PathBuf) {
        let Some(gfx) = &self.gfx else { return };
        match self.game.switch_to(&path, &gfx.device, &gfx.queue) {
            Ok(()) => {
                self.drag = None;
                gfx.window
                    .set_title(&format!("Onde — {}", self.game.level.name));
                let text = match &self.game.hook_error {
                    Some(e) => (
                        format!("loaded {}, but the fluid failed: {e}", path.display()),
                        true,
                    ),
                    None => (format!("loaded {}", path.display()), false),
                };
                self.set_message(text.0, text.1);
            }
            Err(e) => self.set_message(format!("{e} (keeping the current level)"), true),
        }
    }

    /// The current level's index in `levels/`, if it is one of them.
    fn level_slot(&self) -> Option<(usize, usize)> {
        let levels = available_levels();
        let current = std::fs::canonicalize(&self.game.level_path).ok()?;
        let i = levels
            .iter()
            .position(|(_, p)| std::fs::canonicalize(p).ok().as_ref() == Some(&current))?;
        Some((i + 1, levels.len()))
    }

    fn switch_relative(&mut self, step: isize) {
        let levels = available_levels();
        if levels.is_empty() {
            self.set_message("no levels in levels/".into(), true);
            return;
        }
        let n = levels.len() as isize;
        let i = match self.level_slot() {
            Some((slot, _)) => (slot as isize - 1 + step).rem_euclid(n),
            None => 0,
        };
        self.switch_level(levels[i as usize].1.clone());
    }

    fn switch_numbered(&mut self, number: usize) {
        let levels = available_levels();
        match levels.get(number - 1) {
            Some((_, p)) => self.switch_level(p.clone()),
            None => self.set_message(
                format!("no level {number}: there are {} in levels/", levels.len()),
                true,
            ),
        }
    }

    fn cursor_ray(&self) -> Option<Ray> {
        let gfx = self.gfx.as_ref()?;
        let c = self.cursor?;
        let (w, h) = gfx.size();
        (w > 0 && h > 0).then(|| self.game.camera.ray_from_screen(c.x, c.y, w, h))
    }

    fn on_key(&mut self, code: KeyCode, pressed: bool, repeat: bool) {
        let i = &mut self.input;
        match code {
            KeyCode::KeyW => i.forward = pressed,
            KeyCode::KeyS => i.back = pressed,
            KeyCode::KeyA => i.left = pressed,
            KeyCode::KeyD => i.right = pressed,
            KeyCode::Space | KeyCode::KeyE => i.up = pressed,
            KeyCode::ShiftLeft | KeyCode::ShiftRight | KeyCode::KeyQ => i.down = pressed,
            KeyCode::ControlLeft | KeyCode::ControlRight => i.fast = pressed,
            KeyCode::ArrowLeft => i.turn_left = pressed,
            KeyCode::ArrowRight => i.turn_right = pressed,
            KeyCode::ArrowUp => i.turn_up = pressed,
            KeyCode::ArrowDown => i.turn_down = pressed,
            _ => {}
        }
        if !pressed || repeat {
            return;
        }
        match code {
            KeyCode::Tab => self.set_mode(self.game.interaction.mode.toggled()),
            KeyCode::Escape => self.capture_cursor(false),
            KeyCode::Equal | KeyCode::NumpadAdd => {
                self.game.camera.speed = (self.game.camera.speed * 1.25).min(50.0)
            }
            KeyCode::Minus | KeyCode::NumpadSubtract => {
                self.game.camera.speed = (self.game.camera.speed / 1.25).max(0.05)
            }
            KeyCode::PageUp => self.switch_relative(-1),
            KeyCode::PageDown => self.switch_relative(1),
            KeyCode::KeyR => self.switch_level(self.game.level_path.clone()),
            KeyCode::KeyH | KeyCode::F1 => self.show_help = !self.show_help,
            _ => {
                if let Some(n) = digit(code) {
                    self.switch_numbered(n);
                }
            }
        }
    }

    fn on_mouse_button(&mut self, button: MouseButton, pressed: bool) {
        match button {
            MouseButton::Left => self.game.interaction.left_down = pressed,
            MouseButton::Right => self.game.interaction.right_down = pressed,
            _ => {}
        }
        if button != MouseButton::Left {
            return;
        }
        match self.game.interaction.mode {
            Mode::Movement => {
                if pressed && !self.captured {
                    self.capture_cursor(true);
                }
            }
            Mode::Interaction => {
                if !pressed {
                    self.drag = None;
                    self.game.interaction.dragging = None;
                    return;
                }
                let Some(ray) = self.cursor_ray() else { return };
                let scene = &mut self.game.scene;
                match pick(scene, &ray) {
                    Some((id, t)) => {
                        scene.highlighted = Some(id);
                        if scene.get(id).is_some_and(|e| e.movable) {
                            self.drag = Drag::start(scene, id, &ray, t, self.game.camera.forward());
                            self.game.interaction.dragging = Some(id);
                        }
                    }
                    None => scene.highlighted = None,
                }
            }
        }
    }

    /// One frame: camera from input, the hook's step, the scene, egui on
    /// top, present. The fluid runs in `self.game.update` (→ `FluidHook::update`)
    /// and draws in `self.game.render` (→ `FluidHook::draw`).
    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        if gfx.minimised() {
            return;
        }
        let now = Instant::now();
        let dt = self
            .last_frame
            .map(|t| now.duration_since(t).as_secs_f32())
            .unwrap_or(1.0 / 60.0)
            .clamp(0.0, 0.1);
        self.last_frame = Some(now);
        self.fps.tick(now);
        self.started.get_or_insert(now);

        // input → camera and pointer
        let game = &mut self.game;
        if game.interaction.mode == Mode::Movement && self.captured {
            game.camera.update(&self.input, dt);
        }
        self.input.look = Vec2::ZERO;
        let (w, h) = gfx.size();
        game.interaction.cursor = self.cursor;
        game.interaction.pointer_ray = match (game.interaction.mode, self.cursor) {
            (Mode::Interaction, Some(c)) => Some(game.camera.ray_from_screen(c.x, c.y, w, h)),
            (Mode::Interaction, None) => None,
            (Mode::Movement, _) => Some(Ray::new(game.camera.position, game.camera.forward())),
        };

        let frame = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => t,
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // use this one, reconfigure for the next
                gfx.configure();
                t
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return,
            wgpu::CurrentSurfaceTexture::Outdated => {
                gfx.configure();
                return;
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                gfx.recreate_surface();
                return;
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                log::error!("surface texture validation error");
                return;
            }
        };
        let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("app::surface view"),
            format: Some(gfx.view_format),
            ..Default::default()
        });
        let ui_view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("app::surface ui view"),
            format: Some(gfx.ui_format),
            ..Default::default()
        });
        let mut encoder = gfx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("app::frame"),
            });

        // ── the frame ─────────────────────────────────────────────────
        game.update(&gfx.device, &gfx.queue, &mut encoder, dt);
        if gfx.render_scale < 1.0 {
            let scaled = gfx.scaled_target(w, h);
            game.render(&mut gfx.renderer, &mut encoder, &scaled.1, scaled.0);
            gfx.blitter
                .copy(&gfx.device, &mut encoder, &scaled.1, &view);
        } else {
            game.render(&mut gfx.renderer, &mut encoder, &view, (w, h));
        }

        if self.message.as_ref().is_some_and(|(_, error, at)| {
            at.elapsed() > Duration::from_secs(if *error { 20 } else { 6 })
        }) {
            self.message = None;
        }
        let info = gfx.adapter.get_info();
        let hud = Hud {
            fps: self.fps.fps,
            frame_ms: self.fps.frame_ms,
            mode: game.interaction.mode,
            cursor_captured: self.captured,
            level_name: game.level.name.clone(),
            level_slot: None,
            entities: game.scene.entities.len(),
            highlighted: game
                .scene
                .highlighted
                .and_then(|h| game.scene.get(h))
                .map(|e| {
                    format!(
                        "{}{}{}",
                        e.name,
                        if e.movable { " (movable)" } else { "" },
                        if e.collider { " (collider)" } else { "" }
                    )
                }),
            camera_speed: game.camera.speed,
            adapter: format!("{} ({:?})", info.name, info.backend),
            message: self.message.as_ref().map(|(m, e, _)| (m.clone(), *e)),
            hook_status: game.hook.status(),
            show_help: self.show_help,
        };
        let hook = &mut game.hook;
        gfx.ui.paint(
            &gfx.window,
            &gfx.device,
            &gfx.queue,
            &mut encoder,
            &ui_view,
            (w, h),
            |ctx| build_panels(ctx, &hud, hook.as_mut()),
        );
        gfx.queue.submit([encoder.finish()]);
        gfx.renderer.fetch_timing();
        gfx.window.pre_present_notify();
        gfx.queue.present(frame);
        game.end_frame();
        let status = game.hook.status().unwrap_or_default();
        if let Some(path) = game.hook.take_level_request() {
            self.switch_level(path);
        }

        self.frames += 1;
        if self.exit_after_frames.is_some_and(|n| self.frames >= n) {
            log::info!(
                "{} frames drawn in {:.1} s, exiting; last second: {:.1} fps ({:.1} ms per frame); {}",
                self.frames,
                self.started.map_or(0.0, |t| t.elapsed().as_secs_f32()),
                self.fps.fps,
                self.fps.frame_ms,
                status
            );
            event_loop.exit();
        }
    }
}

fn digit(code: KeyCode) -> Option<usize> {
    Some(match code {
        KeyCode::Digit1 | KeyCode::Numpad1 => 1,
        KeyCode::Digit2 | KeyCode::Numpad2 => 2,
        KeyCode::Digit3 | KeyCode::Numpad3 => 3,
        KeyCode::Digit4 | KeyCode::Numpad4 => 4,
        KeyCode::Digit5 | KeyCode::Numpad5 => 5,
        KeyCode::Digit6 | KeyCode::Numpad6 => 6,
        KeyCode::Digit7 | KeyCode::Numpad7 => 7,
        KeyCode::Digit8 | KeyCode::Numpad8 => 8,
        KeyCode::Digit9 | KeyCode::Numpad9 => 9,
        _ => return None,
    })
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(event_loop, self.display.clone(), self.size, self.vsync) {
            Ok(mut gfx) => {
                gfx.window
                    .set_title(&format!("Onde — {}", self.game.level.name));
                self.game.hook.init(&gfx.device, &gfx.queue, &gfx.renderer);
                gfx.renderer.show_fluid_blocks = !self.game.hook.draws_fluid();
                self.game.level_loaded(&gfx.device, &gfx.queue);
                if let Some(e) = self.game.hook_error.clone() {
                    self.message = Some((format!("fluid: {e}"), true, Instant::now()));
                }
                self.gfx = Some(gfx);
                self.message = self.message.take().or(Some((
                    "Tab: interaction mode · click: capture the cursor · H: help".into(),
                    false,
                    Instant::now(),
                )));
            }
            Err(e) => {
                self.fatal = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        // egui sees everything but the pointer while the cursor is captured
        let pointer_event = matches!(
            event,
            WindowEvent::CursorMoved { .. }
                | WindowEvent::MouseInput { .. }
                | WindowEvent::MouseWheel { .. }
        );
        let egui_used = if self.captured && pointer_event {
            false
        } else {
            gfx.ui.on_window_event(&gfx.window, &event).consumed
        };
        let egui_pointer = gfx.ui.wants_pointer();
        let egui_keyboard = gfx.ui.ctx.egui_wants_keyboard_input();
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => gfx.resize(size),
            WindowEvent::RedrawRequested => self.frame(event_loop),
            WindowEvent::Focused(false) => {
                self.input.release_all();
                self.capture_cursor(false);
            }
            WindowEvent::KeyboardInput { event, .. } => {
                if egui_keyboard && egui_used {
                    return;
                }
                if let PhysicalKey::Code(code) = event.physical_key {
                    self.on_key(code, event.state == ElementState::Pressed, event.repeat);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                if pressed && egui_pointer && !self.captured {
                    return;
                }
                self.on_mouse_button(button, pressed);
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = Some(Vec2::new(position.x as f32, position.y as f32));
                if let (Some(drag), Some(ray)) = (self.drag, self.cursor_ray()) {
                    drag.update(&mut self.game.scene, &ray);
                }
            }
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => {
                if egui_used {
                    return;
                }
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                let c = &mut self.game.camera;
                c.speed = (c.speed * 1.15f32.powf(lines)).clamp(0.05, 50.0);
            }
            _ => {}
        }
    }

    fn device_event(&mut self, _event_loop: &ActiveEventLoop, _id: DeviceId, event: DeviceEvent) {
        if let DeviceEvent::MouseMotion { delta } = event
            && self.captured
            && self.game.interaction.mode == Mode::Movement
        {
            self.input.look += Vec2::new(delta.0 as f32, delta.1 as f32);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        match &self.gfx {
            Some(gfx) if !gfx.minimised() => {
                event_loop.set_control_flow(ControlFlow::Poll);
                gfx.window.request_redraw();
            }
            // minimised: sleep until an event (the resize that restores it)
            _ => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}
