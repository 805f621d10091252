//! DFSPH's invariants beside the twin comparisons of `tests/dfsph.rs`:
//! momentum is conserved without gravity and walls, and the squeeze term
//! acts only between a body and a solid facing it.

mod common;

use common::{Rng, frame, gpu, jitter, serial};
use glam::Vec3;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, Collider, ColliderShape, Fluid, FluidParams, Particle, ParticleState};

fn new_fluid(params: FluidParams, particles: &[Particle]) -> Fluid {
    let g = gpu();
    Fluid::new(&g.device, &g.queue, params, particles).unwrap()
}

/// Mean and max compression max(ρ − ρ0, 0) / ρ0, as the stats report it.
#[test]
fn momentum_is_conserved_without_gravity_and_walls() {
    let _serial = serial();
    // a blob with random velocities in the middle of a big box: pressure and
    // viscosity are pairwise antisymmetric, so Σ m v stays put
    let s = 0.02;
    let params = FluidParams {
        particle_spacing: s,
        gravity: Vec3::ZERO,
        container: Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)),
        ..FluidParams::default()
    };
    let mut particles = fill_box(Aabb::new(Vec3::splat(-0.1), Vec3::splat(0.1)), s);
    // compressed by 5 % so the solves have work to do
    for p in &mut particles {
        p.position *= 0.95;
    }
    jitter(&mut particles, &mut Rng(3), 0.1 * s, 0.3);
    let mut fluid = new_fluid(params, &particles);
    let m = fluid.derived().mass as f64;
    let momentum = |ps: &[ParticleState]| {
        ps.iter()
            .map(|p| p.velocity.as_dvec3() * m)
            .sum::<glam::DVec3>()
    };
    let scale: f64 = particles
        .iter()
        .map(|p| p.velocity.length() as f64 * m)
        .sum();
    let before = momentum(&fluid.read_particles().unwrap());
    for _ in 0..10 {
        frame(&mut fluid, 1.0 / 60.0);
    }
    let ps = fluid.read_particles().unwrap();
    let extent = ps
        .iter()
        .map(|p| p.position.abs().max_element())
        .fold(0.0, f32::max);
    assert!(extent < 0.9, "the blob reached a wall ({extent} m)");
    let stats = fluid.solver_stats().unwrap();
    assert!(stats.iterations[1] > 0, "the density solve did nothing");
    let drift = (momentum(&ps) - before).length();
    eprintln!("momentum drift {drift:.3e} of Σ m|v| = {scale:.3e}");
    // exact in real numbers; in f32 each pair's two terms round apart by
    // ~1e-7 of the force, over ~50 neighbours and ~30 sub-steps of both
    // solves' iterations: 1e-4 of the momentum's scale is that round-off
    assert!(
        drift <= 1e-4 * scale,
        "momentum drifted by {drift} (scale {scale})"
    );
}

/// The squeeze of `wall_terms` (the twin's, which the GPU matches above): 0 at a single
/// wall, in an edge and in a corner of the container, where a particle can
/// always leave; near 1 between the floor and a body's bottom face parallel
/// to it, where the two pushes cancel; and 0 there when the solid above is
/// static, which no pressure can throw.
#[test]
fn squeeze_is_only_between_a_body_and_a_facing_solid() {
    let params = FluidParams {
        particle_spacing: 0.04,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.4, 0.4)),
        ..FluidParams::default()
    };
    let d = params.derive().unwrap();
    let h = d.h;
    let plate = |coupled: bool| Collider {
        coupled,
        ..Collider::fixed(
            ColliderShape::Box {
                half_extents: Vec3::new(0.1, 0.05, 0.1),
            },
            Vec3::new(0.3, 0.4 * h + 0.05, 0.2),
            glam::Quat::IDENTITY,
        )
    };
    let squeeze = |colliders: &[Collider], p: Vec3| {
        let bodies = colliders.iter().filter(|c| c.coupled).count() as u32;
        let sp = onde_sph::gpu_types::SimParams::new(
            &params,
            &d,
            0,
            colliders.len() as u32,
            bodies,
            None,
        );
        let gpu: Vec<_> = colliders
            .iter()
            .map(onde_sph::gpu_types::GpuCollider::from)
            .collect();
        onde_sph::cpu::wall_terms(&sp, &gpu, p).squeeze
    };
    let near = 0.2 * h;
    for (what, p) in [
        ("floor", Vec3::new(0.3, near, 0.2)),
        ("edge", Vec3::new(near, near, 0.2)),
        ("corner", Vec3::splat(near)),
        ("bulk", Vec3::new(0.3, 0.2, 0.2)),
    ] {
        assert_eq!(squeeze(&[], p), 0.0, "{what}");
        // with the body beside them (1.25 h from the floor point, past 2h
        // from the others): still 0
        assert_eq!(
            squeeze(&[plate(true)], p + Vec3::new(0.0, 0.0, 0.15)),
            0.0,
            "{what}, a body beside"
        );
    }
    // under the plate, 0.2 h below its face and 0.2 h above the floor
    let gap = Vec3::new(0.3, near, 0.2);
    let with_body = squeeze(&[plate(true)], gap);
    assert!(with_body > 0.5, "between the floor and a body: {with_body}");
    assert_eq!(squeeze(&[plate(false)], gap), 0.0, "under a static plate");
}
