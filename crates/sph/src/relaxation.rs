//! The starting lattice relaxed before the first frame: a lattice block
//! against a wall reads up to 7 % over ρ0 there (its first layer against
//! the continuum share beyond the wall, more at edges and corners), and the
//! first sub-step would turn that into a jolt of kinetic energy. Both
//! backends relax on this schedule, from these parameters
//! ([`crate::Fluid::relax`], [`crate::cpu::CpuFluid::relax`]).

use glam::Vec3;

use crate::dfsph::recorded_iterations;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::validate::num_bodies;
use crate::{Collider, DerivedParams, FluidParams, Solver};

/// Sub-steps [`crate::Fluid::relax`] takes: DFSPH's projection, velocities
/// cleared after each, and WCSPH's descent, velocities cleared every
/// [`WCSPH_COAST`] sub-steps. Measured on `tests/relax.rs`'s block (no
/// gravity, 10 frames after): DFSPH's fastest particle 2.4 m/s as built,
/// 0.031 m/s after 8 sub-steps, 0.0093 after 16, 0.00085 after 32.
pub const RELAX_SUBSTEPS_DFSPH: u32 = 32;
/// WCSPH's: 1.8 m/s as built; 1.0 after 64 sub-steps each cleared, 0.16
/// after 64 coasting 16, 0.0045 after 128 coasting 16.
pub const RELAX_SUBSTEPS_WCSPH: u32 = 128;
/// WCSPH's relaxation lets the particles coast this many sub-steps before
/// it clears their velocities (kinetic damping): a descent that clears them
/// every sub-step moves a particle by a dt² a step, too little to relieve a
/// wall's layer in a hundred. Coasting 24 overshoots: the block grew past
/// rest (top layer 0.3 s higher, mean density 1 % lower than coasting 16).
pub const WCSPH_COAST: u32 = 16;

/// The relaxation's sub-steps and how many of them coast between clears.
pub(crate) fn relax_schedule(solver: Solver) -> (u32, u32) {
    match solver {
        Solver::Dfsph => (RELAX_SUBSTEPS_DFSPH, 1),
        Solver::Wcsph => (RELAX_SUBSTEPS_WCSPH, WCSPH_COAST),
    }
}

/// What every relaxation sub-step reads, for the GPU and the twin alike:
/// the parameters with no gravity or viscosity and no pointer, at the
/// longest sub-step the fluid allows, and the colliders held still where
/// they stand.
pub(crate) fn relax_setup(
    params: &FluidParams,
    derived: &DerivedParams,
    n: u32,
    colliders: &[Collider],
) -> (SimParams, Vec<GpuCollider>) {
    let calm = FluidParams {
        gravity: Vec3::ZERO,
        viscosity: 0.0,
        surface_tension: 0.0,
        adhesion: 0.0,
        ..*params
    };
    let still: Vec<GpuCollider> = colliders
        .iter()
        .map(|c| {
            GpuCollider::from(&Collider {
                prev_center: c.center,
                velocity: Vec3::ZERO,
                angular_velocity: Vec3::ZERO,
                ..*c
            })
        })
        .collect();
    let dt = derived.max_dt;
    let mut sp = SimParams::new(
        &calm,
        derived,
        n,
        colliders.len() as u32,
        num_bodies(colliders) as u32,
        None,
    );
    sp.dt = dt;
    sp.max_speed = derived.speed_cap(dt);
    sp.substep_alpha = 1.0;
    // the iterations the GPU records before any statistics came back
    // (`Fluid::relax` runs before the first frame), so the twin stops where
    // the GPU must
    let [divergence, density] = recorded_iterations(None, params);
    sp.max_iterations = divergence;
    sp.max_iterations_density = density;
    (sp, still)
}
