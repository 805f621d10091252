//! Ready-made particle sets: blocks on a lattice, the dam break.

use glam::Vec3;

use crate::{Aabb, FluidParams, Particle};

/// Particles on a cubic lattice of `spacing` filling `block`, the first
/// half a spacing in from its corner (so a block flush with a wall sits
/// where a rest lattice against that wall would).
pub fn fill_box(block: Aabb, spacing: f32) -> Vec<Particle> {
    let counts = (block.size() / spacing).floor().max(Vec3::ZERO).as_uvec3();
    let mut out = Vec::with_capacity((counts.x * counts.y * counts.z) as usize);
    for z in 0..counts.z {
        for y in 0..counts.y {
            for x in 0..counts.x {
                let p = block.min + (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * spacing;
                out.push(Particle {
                    position: p,
                    velocity: Vec3::ZERO,
                });
            }
        }
    }
    out
}

/// A dam break of about `n` particles: a block filling the left 40 % of a
/// tank, as tall as needed, the spacing chosen to give the count.
pub fn dam_break(n: usize) -> (FluidParams, Vec<Particle>) {
    let tank = Vec3::new(2.0, 1.2, 0.8);
    let block = Vec3::new(0.8, 0.8, 0.8);
    let spacing = (block.x * block.y * block.z / n as f32).cbrt();
    let params = FluidParams {
        particle_spacing: spacing,
        container: Aabb::new(Vec3::ZERO, tank),
        ..FluidParams::default()
    };
    let particles = fill_box(Aabb::new(Vec3::ZERO, block), spacing);
    (params, particles)
}
