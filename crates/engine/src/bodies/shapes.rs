//! What a body's shape gives the coupling: its section at the waterline,
//! and the drag spring that pulls a picked body after the cursor.

use glam::{Quat, Vec3};

use crate::level::MeshKind;

/// The drag spring's natural frequency (Hz) and damping ratio: critically
/// damped, so a dragged body follows the cursor without ringing.
const DRAG_HZ: f32 = 2.5;
const DRAG_DAMPING: f32 = 1.0;
/// The most the drag spring may accelerate a body (m/s²), so a fling
/// across the screen cannot launch it through a wall.
const DRAG_MAX_ACCEL: f32 = 150.0;
/// The area of a body's section at the waterline (m²), from `afloat`, the
/// share of it under water: a sphere's where the cap of that volume ends, a
/// box's its shadow along `down` (its section when upright, an upper bound
/// when tilted). Zero in the air and wholly under water, where buoyancy
/// does not change with depth.
pub(super) fn waterplane(shape: MeshKind, rotation: Quat, down: Vec3, afloat: f32) -> f32 {
    if !(afloat > 0.0 && afloat < 1.0) {
        return 0.0;
    }
    match shape {
        MeshKind::Sphere { radius } => {
            // a cap of depth x r holds x² (3 − x) / 4 of the ball
            let (mut lo, mut hi) = (0.0f32, 2.0f32);
            for _ in 0..24 {
                let x = 0.5 * (lo + hi);
                if x * x * (3.0 - x) / 4.0 < afloat {
                    lo = x;
                } else {
                    hi = x;
                }
            }
            let x = 0.5 * (lo + hi);
            std::f32::consts::PI * radius * radius * x * (2.0 - x)
        }
        MeshKind::Box { half_extents: h } => {
            let d = (rotation.inverse() * down).abs();
            4.0 * (h.y * h.z * d.x + h.x * h.z * d.y + h.x * h.y * d.z)
        }
        MeshKind::Plane { .. } => 0.0,
    }
}

/// The drag spring's force: critically damped towards `offset` (target −
/// centre), gravity held, capped at [`DRAG_MAX_ACCEL`].
pub(super) fn drag_force(mass: f32, gravity: Vec3, offset: Vec3, velocity: Vec3) -> Vec3 {
    let w = std::f32::consts::TAU * DRAG_HZ;
    let a = w * w * offset - 2.0 * DRAG_DAMPING * w * velocity - gravity;
    mass * a.clamp_length_max(DRAG_MAX_ACCEL)
}
