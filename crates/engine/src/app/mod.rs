//! The windowed game: a winit 0.30 [`ApplicationHandler`] around a
//! [`Game`]. The frame loop is in `frame` (input → camera → hook step →
//! render → egui → present), the window's graphics in `gfx`, the controls
//! in `keys`, level switching in `levels`.

mod frame;
mod gfx;
mod keys;
mod levels;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use glam::Vec2;
use winit::application::ApplicationHandler;
use winit::event::{DeviceEvent, DeviceId, ElementState, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, OwnedDisplayHandle};
use winit::keyboard::PhysicalKey;
use winit::window::{CursorGrabMode, WindowId};

use crate::camera::Ray;
use crate::game::Game;
use crate::hook::{FluidHook, Mode, NoFluid};
use crate::input::InputState;
use crate::level::load_level;
use crate::picking::Drag;
use frame::FpsCounter;
use gfx::Gfx;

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

/// The windowed game. See `App::frame` for one frame.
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

    /// Ends a drag, if one is on: a thrown body flies on.
    fn end_drag(&mut self) {
        if let Some(drag) = self.drag.take() {
            drag.release(&mut self.game.scene);
        }
        self.game.interaction.dragging = None;
    }

    fn set_mode(&mut self, mode: Mode) {
        self.game.interaction.mode = mode;
        self.input.release_all();
        self.end_drag();
        match mode {
            Mode::Movement => {
                self.game.scene.highlighted = None;
                self.capture_cursor(true);
            }
            Mode::Interaction => self.capture_cursor(false),
        }
    }

    fn cursor_ray(&self) -> Option<Ray> {
        let gfx = self.gfx.as_ref()?;
        let c = self.cursor?;
        let (w, h) = gfx.size();
        (w > 0 && h > 0).then(|| self.game.camera.ray_from_screen(c.x, c.y, w, h))
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(event_loop, self.display.clone(), self.size, self.vsync) {
            Ok(mut gfx) => {
                gfx.window.set_title(&format!(
                    "Onde — {}",
                    crate::level::printable(&self.game.level.name)
                ));
                self.game.attach(&gfx.device, &gfx.queue, &mut gfx.renderer);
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
        // Ctrl-C or SIGTERM: close the window the ordinary way
        if onde_sph::output::interrupted() {
            event_loop.exit();
            return;
        }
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
