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

/// Drops particles that start inside (or within `margin` of) a solid
/// collider, where the constraint would fling them out.
pub fn remove_inside(particles: &mut Vec<Particle>, colliders: &[crate::Collider], margin: f32) {
    let sp = crate::gpu_types::SimParams {
        substep_alpha: 1.0,
        ..bytemuck::Zeroable::zeroed()
    };
    let gpu: Vec<crate::gpu_types::GpuCollider> = colliders.iter().map(Into::into).collect();
    particles.retain(|p| {
        gpu.iter()
            .all(|c| crate::cpu::collider_surface(&sp, c, p.position).0 > margin)
    });
}

/// The spacing that fills `blocks` with about `n` particles.
pub fn spacing_for_count(blocks: &[Aabb], n: usize) -> f32 {
    let volume: f32 = blocks
        .iter()
        .map(|b| b.size().max(Vec3::ZERO).element_product())
        .sum();
    (volume / n.max(1) as f32).cbrt()
}

/// salva3d's dam break, the scene its benchmarks and ours share: a tank
/// 1.6 × 0.8 × 0.6 m, a column 0.4 m wide and 0.8 m tall over the full
/// depth at the left wall, `cells` particles across the column's width
/// (14: 8 232 particles, 22: 31 944).
pub fn salva_dam_break(cells: u32) -> (FluidParams, Vec<Particle>) {
    let spacing = 0.4 / cells as f32;
    let params = FluidParams {
        particle_spacing: spacing,
        container: Aabb::new(Vec3::ZERO, Vec3::new(1.6, 0.8, 0.6)),
        max_substeps: 64,
        ..FluidParams::default()
    };
    // a hair inside the block so float rounding cannot drop a layer
    let block = Aabb::new(Vec3::ZERO, Vec3::new(0.4, 0.8, 0.6) + 1e-4 * spacing);
    (params, fill_box(block, spacing))
}
