//! One windowed frame: input → camera and pointer → the game's update (the
//! fluid's step) → render → egui → present; and the FPS counter.

use std::time::{Duration, Instant};

use glam::Vec2;
use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::camera::Ray;
use crate::hook::Mode;
use crate::ui::{Hud, build_panels};

#[derive(Default)]
pub(super) struct FpsCounter {
    frames: u32,
    since: Option<Instant>,
    pub fps: f32,
    pub frame_ms: f32,
}

impl FpsCounter {
    pub fn tick(&mut self, now: Instant) {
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

impl App {
    /// One frame: camera from input, the hook's step, the scene, egui on
    /// top, present. The fluid runs in `self.game.update` (→ `FluidHook::update`)
    /// and draws in `self.game.render` (→ `FluidHook::draw`).
    pub(super) fn frame(&mut self, event_loop: &ActiveEventLoop) {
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
                static SEEN: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
                let n = SEEN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if n < 5 || n.is_multiple_of(1000) {
                    log::error!("surface texture validation error ({} so far)", n + 1);
                }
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
        let scaled = (gfx.render_scale < 1.0).then(|| gfx.scaled_target(w, h));
        let target_size = scaled.as_ref().map_or((w, h), |(size, _)| *size);
        game.update(
            &gfx.device,
            &gfx.queue,
            &mut encoder,
            &gfx.renderer,
            target_size,
            dt,
        );
        if let Some(scaled) = scaled {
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
        let level_slot = self.level_slot();
        let Some(gfx) = self.gfx.as_mut() else { return };
        let game = &mut self.game;
        let info = gfx.adapter.get_info();
        let hud = Hud {
            fps: self.fps.fps,
            frame_ms: self.fps.frame_ms,
            mode: game.interaction.mode,
            cursor_captured: self.captured,
            level_name: game.level.name.clone(),
            level_slot,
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
