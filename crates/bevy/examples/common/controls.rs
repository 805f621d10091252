//! In a window: the fly camera, the mouse's push and pull, and
//! `--exit-after`'s timing.

use bevy::app::AppExit;
use bevy::input::mouse::AccumulatedMouseMotion;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use onde_bevy::prelude::*;

use super::{Args, FlyCamera};

/// WASD to move (Q/E down and up, Shift faster), right button to look.
pub fn fly_camera(
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    time: Res<Time<Real>>,
    mut cameras: Query<(&mut Transform, &mut FlyCamera)>,
) {
    let dt = time.delta_secs();
    for (mut t, mut fly) in &mut cameras {
        if buttons.pressed(MouseButton::Right) {
            fly.yaw -= 0.003 * motion.delta.x;
            fly.pitch = (fly.pitch - 0.003 * motion.delta.y).clamp(-1.5, 1.5);
            t.rotation = Quat::from_euler(EulerRot::YXZ, fly.yaw, fly.pitch, 0.0);
        }
        let mut d = Vec3::ZERO;
        for (key, dir) in [
            (KeyCode::KeyW, t.forward().as_vec3()),
            (KeyCode::KeyS, t.back().as_vec3()),
            (KeyCode::KeyA, t.left().as_vec3()),
            (KeyCode::KeyD, t.right().as_vec3()),
            (KeyCode::KeyE, Vec3::Y),
            (KeyCode::KeyQ, -Vec3::Y),
        ] {
            if keys.pressed(key) {
                d += dir;
            }
        }
        let speed = if keys.pressed(KeyCode::ShiftLeft) {
            4.0
        } else {
            1.5
        };
        t.translation += d.normalize_or_zero() * speed * dt;
    }
}

/// Left button pushes the water away from the cursor's ray, Ctrl + left
/// pulls it in.
pub fn push_and_pull(
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    cameras: Query<(&Camera, &GlobalTransform), With<FlyCamera>>,
    mut pointer: ResMut<FluidPointer>,
) {
    let ray = (|| {
        if !buttons.pressed(MouseButton::Left) {
            return None;
        }
        let cursor = windows.single().ok()?.cursor_position()?;
        let (camera, transform) = cameras.single().ok()?;
        let ray = camera.viewport_to_world(transform, cursor).ok()?;
        let pull = keys.pressed(KeyCode::ControlLeft) || keys.pressed(KeyCode::ControlRight);
        Some(PointerRay {
            origin: ray.origin,
            direction: *ray.direction,
            radius: 0.15,
            strength: if pull { -40.0 } else { 40.0 },
        })
    })();
    if pointer.0 != ray {
        pointer.0 = ray;
    }
}

/// In a window, `--exit-after N`: quits after N frames, logging their wall
/// time and how much the fluid simulated (as Onde's own `--exit-after`).
pub fn exit_after(
    mut frames: Local<u32>,
    mut started: Local<Option<std::time::Instant>>,
    args: Res<Args>,
    stats: Res<FluidStats>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(n) = args.exit_after else { return };
    let t0 = *started.get_or_insert_with(std::time::Instant::now);
    *frames += 1;
    if *frames == n {
        let wall = t0.elapsed().as_secs_f64();
        info!(
            "{n} frames drawn in {wall:.1} s, exiting: {:.1} ms per frame, {:.1} fps; the fluid \
             simulated {:.2} s ({:.1} % of real time), {} particles on the {:?}",
            1e3 * wall / n as f64,
            n as f64 / wall,
            stats.time,
            100.0 * stats.time / wall,
            stats.particles,
            stats.sim
        );
        exit.write(AppExit::Success);
    }
}
