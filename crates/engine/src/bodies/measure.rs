//! How far a floating box is under water, as the Archimedes tests measure
//! it (Onde's `tests/bodies_archimedes.rs`, onde-bevy's `tests/plugin/floating.rs`).

use glam::{Quat, Vec3};

/// The water level the water's volume gives: N particles of m / ρ0 each
/// plus what the bodies displace below it, over the tank's floor area
/// (solved by fixed point; the planks' share depends on the level). The
/// top particles' heights are no reference: at a free surface they sink
/// into the layer below (no pressure holds them up), so "top + s/2" reads
/// about 1 cm low in a tank of 3 cm spacing.
pub fn volume_level(
    n: usize,
    spacing: f32,
    area: f32,
    planks: &[(Vec3, Quat)],
    half: Vec3,
    sunk: f32,
) -> f32 {
    let plank_volume = 8.0 * half.x * half.y * half.z;
    let mut level = 0.0;
    for _ in 0..50 {
        let displaced: f32 = planks
            .iter()
            .map(|(c, r)| submerged_fraction(*c, *r, half, level) * plank_volume)
            .sum();
        level = (n as f32 * spacing.powi(3) + displaced + sunk) / area;
    }
    level
}

/// Volume fraction of an oriented box below the plane y = `level`, by a
/// 24³ sample of its interior.
pub fn submerged_fraction(center: Vec3, rotation: Quat, half: Vec3, level: f32) -> f32 {
    let n = 24;
    let mut below = 0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let u = Vec3::new(i as f32, j as f32, k as f32) + 0.5;
                let local = (u / n as f32 * 2.0 - 1.0) * half;
                if (center + rotation * local).y < level {
                    below += 1;
                }
            }
        }
    }
    below as f32 / (n * n * n) as f32
}
