//! The starting lattice relaxed before the first frame (`Fluid::relax`):
//! the GPU against its twin, and a relaxed block that starts from rest.

mod common;

use common::gpu;
use glam::{Quat, Vec3};
use onde_sph::cpu::CpuFluid;
use onde_sph::{Aabb, Collider, ColliderShape, Fluid, FluidParams, Particle, Solver};

/// With no gravity, a block in a tank's corner over the tank's full depth (so it meets five
/// walls, their edges and corners), a tilted box standing in it.
fn block(solver: Solver) -> (FluidParams, Vec<Particle>, Vec<Collider>) {
    let s = 0.03;
    let params = FluidParams {
        solver,
        particle_spacing: s,
        gravity: Vec3::ZERO,
        container: Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.5, 0.3)),
        ..FluidParams::default()
    };
    let colliders = vec![Collider::fixed(
        ColliderShape::Box {
            half_extents: Vec3::new(0.05, 0.2, 0.05),
        },
        Vec3::new(0.3, 0.1, 0.15),
        Quat::from_rotation_z(0.4),
    )];
    let mut particles = onde_sph::setup::fill_box(
        Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.3, 0.3) + 1e-4 * s),
        s,
    );
    onde_sph::setup::remove_inside(&mut particles, &colliders, 0.5 * s);
    (params, particles, colliders)
}

fn relaxed_on_the_gpu(solver: Solver, relax: bool) -> Fluid {
    let g = gpu();
    let (params, particles, colliders) = block(solver);
    let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    fluid.set_colliders(&colliders).unwrap();
    if relax {
        fluid.relax();
    }
    fluid
}

fn relax_matches_its_twin(solver: Solver) {
    let _serial = common::serial();
    let (params, particles, colliders) = block(solver);
    let fluid = relaxed_on_the_gpu(solver, true);
    let gpu = fluid.read_particles().unwrap();
    let mut cpu = CpuFluid::new(params, &particles).unwrap();
    cpu.set_colliders(&colliders).unwrap();
    cpu.relax();
    let cpu = cpu.particles();
    let moved: Vec<f32> = particles
        .iter()
        .zip(&cpu)
        .map(|(a, b)| (b.position - a.position).length())
        .collect();
    let largest = moved.iter().copied().fold(0.0, f32::max);
    let off = gpu
        .iter()
        .zip(&cpu)
        .map(|(a, b)| (a.position - b.position).length())
        .fold(0.0, f32::max);
    let fastest = gpu.iter().map(|p| p.velocity.length()).fold(0.0, f32::max);
    eprintln!("{solver:?}: largest move {largest:.3e} m, GPU off the twin by {off:.3e} m");
    // the relaxation does move the walls' layer (a tenth of a spacing is
    // the size of the 4-7 % excess spread over a layer)
    assert!(
        largest > 0.01 * params.particle_spacing,
        "{solver:?}: the relaxation moved nothing ({largest} m)"
    );
    // f32 sums in other orders only: measured 1.4e-5 (DFSPH) and 4e-5
    // (WCSPH) of the largest move; the bound is 25 times that. (When the
    // twin's solves could run 100 iterations where the GPU records 16, DFSPH
    // parted by 1.8 %.)
    assert!(
        off <= 1e-3 * largest,
        "{solver:?}: the GPU's relaxed positions are {off} m off the twin's (largest move {largest} m)"
    );
    assert_eq!(fastest, 0.0, "{solver:?}: a relaxed particle moves");
}

#[test]
fn relax_matches_its_twin_dfsph() {
    relax_matches_its_twin(Solver::Dfsph);
}

#[test]
fn relax_matches_its_twin_wcsph() {
    relax_matches_its_twin(Solver::Wcsph);
}

/// Left alone with no gravity, fluid at rest stays at rest: the lattice
/// against the walls is what sets it moving. And the relaxation moves the
/// walls' layers only: the bulk still reads ρ0, neither squeezed nor
/// grown past rest (coasting too long between clears grows it).
fn starts_from_rest(solver: Solver) {
    let _serial = common::serial();
    let [(built, _), (relaxed, median)] = [false, true].map(|relax| {
        let mut fluid = relaxed_on_the_gpu(solver, relax);
        let mut fastest = 0.0f32;
        for _ in 0..10 {
            common::frame(&mut fluid, 1.0 / 60.0);
            let ps = fluid.read_particles().unwrap();
            fastest = ps
                .iter()
                .map(|p| p.velocity.length())
                .fold(fastest, f32::max);
        }
        let mut rho: Vec<f32> = fluid
            .read_particles()
            .unwrap()
            .iter()
            .map(|p| p.density)
            .collect();
        rho.sort_by(f32::total_cmp);
        (fastest, rho[rho.len() / 2] / fluid.params().rest_density)
    });
    eprintln!(
        "{solver:?}: fastest in 10 frames, as built {built:.3e} m/s, relaxed {relaxed:.3e}; relaxed median density {median:.5} ρ0"
    );
    // measured 2026-12-16: relaxed 0.035 % (DFSPH) and 0.25 % (WCSPH) of
    // the jolt as built (2.4 and 1.8 m/s)
    assert!(
        relaxed < 0.01 * built,
        "{solver:?}: {relaxed} m/s after relaxing against {built} m/s as built"
    );
    // the bulk within the solver's own accuracy at rest: DFSPH's 0.5 %
    // (ten times its mean tolerance: the median takes in the thinner
    // surface layers), WCSPH's compression under gravity over this block,
    // g H / c² (0.74 % at k = 400). WCSPH's relaxation coasts, so it can
    // overshoot and leave the bulk grown: measured 0.65 %, against 0.06 %
    // for DFSPH
    let (params, ..) = block(solver);
    let d = params.derive().unwrap();
    let bound = match solver {
        Solver::Dfsph => 0.005,
        Solver::Wcsph => 9.81 * 0.3 / (d.sound_speed * d.sound_speed),
    };
    assert!(
        (median - 1.0).abs() < bound,
        "{solver:?}: the relaxed bulk reads {median} ρ0, bound 1 ± {bound}"
    );
}

#[test]
fn a_relaxed_block_starts_from_rest_dfsph() {
    starts_from_rest(Solver::Dfsph);
}

#[test]
fn a_relaxed_block_starts_from_rest_wcsph() {
    starts_from_rest(Solver::Wcsph);
}
