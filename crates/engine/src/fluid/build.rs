//! A level's fluid: its parameters and particles, sized as asked, with
//! nobody starting inside a collider.

use onde_sph::setup::{remove_inside, spacing_for_count};
use onde_sph::{Aabb, Collider, Emitter, Fluid, FluidError, FluidParams, Particle, Sim};

use crate::level::Level;
use crate::scene::Scene;

/// How the level's fluid is built: its size, and where it runs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FluidOptions {
    /// About this many particles (the spacing follows); `None`: the level's.
    pub particles: Option<usize>,
    /// Where the sub-steps run (`--sim`, `ONDE_SIM`): by default the CPU
    /// backend on a software rasterizer, the GPU elsewhere.
    pub sim: Sim,
    /// Keep the starting count where the level has no emitter, sink, open
    /// face or `max_particles`: no room for the pour key, so the fluid does
    /// not flow and each particle keeps its slot (tests that follow
    /// particles by index ask for it).
    pub fixed_count: bool,
}

/// Seconds of a level's emitters the default capacity holds (an emitter
/// that never stops, in a level with no sink, then holds back).
pub const EMITTER_SECONDS: f32 = 20.0;

/// The capacity a fluid of `initial` particles with `emitters` gets when
/// `fluid.max_particles` is not set: the `initial` particles, what the
/// emitters pour in [`EMITTER_SECONDS`] (or until they stop) at `spacing`,
/// and room for the pour key (a quarter more, at least 1 000). Returns the
/// total and the emitters' share.
pub fn default_capacity(emitters: &[Emitter], spacing: f32, initial: usize) -> (u32, usize) {
    let volume: f32 = emitters
        .iter()
        .map(|e| {
            let open = e
                .stop
                .map_or(EMITTER_SECONDS, |s| (s - e.start).min(EMITTER_SECONDS));
            e.volume_rate() * open
        })
        .sum();
    let emitted = (volume / spacing.powi(3)).ceil() as usize;
    let pour = (initial / 4).max(1_000);
    let total = (initial + emitted + pour).min(crate::level::MAX_LEVEL_PARTICLES);
    (total as u32, emitted)
}

/// The level's parameters and particles, with the size options applied and
/// nobody starting inside a collider. A requested count is met within a
/// few per cent: the spacing from the blocks' volume is corrected for the
/// lattice's whole rows and for the particles the colliders displace.
pub fn level_fluid(
    level: &Level,
    scene: &Scene,
    size: FluidOptions,
) -> (FluidParams, Vec<Particle>) {
    let mut params = level.fluid_params();
    let colliders = scene.colliders();
    let fill = |spacing: f32| fill_blocks(&level.fluid_blocks, spacing, &colliders);
    let Some(n) = size.particles else {
        return (params, fill(params.particle_spacing));
    };
    let off = |len: usize| (len as f32 - n as f32).abs();
    let mut spacing = spacing_for_count(&level.fluid_blocks, n);
    let mut best = (spacing, fill(spacing));
    for _ in 0..6 {
        if off(best.1.len()) <= 0.02 * n as f32 {
            break;
        }
        spacing *= (best.1.len().max(1) as f32 / n as f32).cbrt();
        let particles = fill(spacing);
        if off(particles.len()) < off(best.1.len()) {
            best = (spacing, particles);
        }
    }
    // the count is a staircase in the spacing: look around the best for a
    // closer step
    if off(best.1.len()) > 0.02 * n as f32 {
        let around = best.0;
        for k in -10..=10 {
            let spacing = around * (1.0 + 0.004 * k as f32);
            let particles = fill(spacing);
            if off(particles.len()) < off(best.1.len()) {
                best = (spacing, particles);
            }
        }
    }
    params.particle_spacing = best.0;
    (params, best.1)
}

/// `blocks` filled on a lattice of `spacing`, at rest, less the particles
/// within half a spacing of the inside of a collider.
pub fn fill_blocks(blocks: &[Aabb], spacing: f32, colliders: &[Collider]) -> Vec<Particle> {
    let mut particles: Vec<Particle> = blocks
        .iter()
        .flat_map(|b| onde_sph::setup::fill_box(*b, spacing))
        .collect();
    remove_inside(&mut particles, colliders, 0.5 * spacing);
    particles
}

/// A fluid of `particles` on `device` with its colliders set, relaxed to
/// ρ0 ([`Fluid::relax`]) so the first frame starts from rest, not with a
/// jolt from the lattice's walls: what [`build_fluid`] makes of a level,
/// and onde-bevy of a `FluidVolume`.
pub fn relaxed_fluid(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    params: FluidParams,
    particles: &[Particle],
    colliders: &[Collider],
    sim: Sim,
) -> Result<Fluid, FluidError> {
    let mut fluid = Fluid::with_sim(device, queue, params, particles, sim)?;
    fluid.set_colliders(colliders)?;
    fluid.relax();
    Ok(fluid)
}

/// A fluid for the level on `device`, colliders set, its starting
/// lattice relaxed to ρ0 ([`Fluid::relax`]) so the first frame starts from
/// rest, not with a jolt from the lattice's walls.
pub fn build_fluid(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    level: &Level,
    scene: &Scene,
    size: FluidOptions,
) -> Result<Fluid, FluidError> {
    let (mut params, particles) = level_fluid(level, scene, size);
    // WCSPH keeps its count: emitters, sinks and room run in DFSPH
    let still = size.fixed_count && level.emitters.is_empty() && level.sinks.is_empty();
    if params.max_particles == 0 && params.solver == onde_sph::Solver::Dfsph && !still {
        let n = particles.len();
        let (capacity, emitted) = default_capacity(&level.emitters, params.particle_spacing, n);
        let device_max = onde_sph::max_particles_for(&device.limits(), params.solver);
        params.max_particles = capacity.min(device_max as u32).max(n as u32);
        if !level.emitters.is_empty() {
            log::info!(
                "level `{}`: fluid.max_particles not set; the fluid holds {} particles ({n} to start, {emitted} for {EMITTER_SECONDS} s of its emitters, the rest for pouring)",
                level.name,
                params.max_particles
            );
        }
    }
    let mut fluid = relaxed_fluid(
        device,
        queue,
        params,
        &particles,
        &scene.colliders(),
        size.sim,
    )?;
    fluid.set_sinks(&level.sinks)?;
    fluid.set_emitters(&level.emitters)?;
    Ok(fluid)
}
