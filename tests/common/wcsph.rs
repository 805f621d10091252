//! The WCSPH fixtures the seed's solver is tested with (`tests/sph.rs`,
//! `tests/sph_twin.rs`).

use glam::Vec3;
use onde_sph::{Fluid, FluidParams, Particle, ParticleState, Solver};

use super::{Rng, gpu, jitter};

/// The defaults, with the seed's weakly compressible solver.
pub fn wcsph_defaults() -> FluidParams {
    FluidParams {
        solver: Solver::Wcsph,
        ..FluidParams::default()
    }
}

pub fn dam_break(n: usize) -> (FluidParams, Vec<Particle>) {
    let (params, particles) = onde_sph::setup::dam_break(n);
    (
        FluidParams {
            solver: Solver::Wcsph,
            ..params
        },
        particles,
    )
}

pub fn new_fluid(params: FluidParams, particles: &[Particle]) -> Fluid {
    let g = gpu();
    Fluid::new(&g.device, &g.queue, params, particles).unwrap()
}

/// `steps` frames of one full-length sub-step each.
pub fn run(fluid: &mut Fluid, steps: u32) {
    let g = gpu();
    let dt = fluid.derived().max_dt;
    for chunk in 0..steps.div_ceil(32) {
        let mut enc = g.device.create_command_encoder(&Default::default());
        for _ in 0..32.min(steps - chunk * 32) {
            fluid.step(&mut enc, dt);
        }
        g.queue.submit([enc.finish()]);
    }
}

/// A dam break of `n` particles, jittered so no pair sits on a lattice tie.
pub fn small_dam(n: usize, seed: u64) -> (FluidParams, Vec<Particle>) {
    let (params, mut particles) = dam_break(n);
    jitter(
        &mut particles,
        &mut Rng(seed),
        0.2 * params.particle_spacing,
        0.5,
    );
    (params, particles)
}

pub fn kinetic_energy(mass: f32, ps: &[ParticleState]) -> f64 {
    ps.iter()
        .map(|p| 0.5 * mass as f64 * p.velocity.length_squared() as f64)
        .sum()
}

pub fn mean_density(ps: &[ParticleState]) -> f64 {
    ps.iter().map(|p| p.density as f64).sum::<f64>() / ps.len() as f64
}

pub fn centre_of_mass(ps: &[ParticleState]) -> Vec3 {
    ps.iter().map(|p| p.position).sum::<Vec3>() / ps.len() as f32
}
