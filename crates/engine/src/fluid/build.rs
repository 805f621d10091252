//! A level's fluid: its parameters and particles, sized as asked, with
//! nobody starting inside a collider.

use onde_sph::setup::{remove_inside, spacing_for_count};
use onde_sph::{Fluid, FluidError, FluidParams, Particle};

use crate::level::Level;
use crate::scene::Scene;

/// How the level's fluid is sized.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SizeOptions {
    /// About this many particles (the spacing follows); `None`: the level's.
    pub particles: Option<usize>,
}

/// The level's parameters and particles, with the size options applied and
/// nobody starting inside a collider.
pub fn level_fluid(
    level: &Level,
    scene: &Scene,
    size: SizeOptions,
) -> (FluidParams, Vec<Particle>) {
    let mut params = level.fluid_params();
    if let Some(n) = size.particles {
        params.particle_spacing = spacing_for_count(&level.fluid_blocks, n);
    }
    let mut particles: Vec<Particle> = level
        .fluid_blocks
        .iter()
        .flat_map(|b| onde_sph::setup::fill_box(*b, params.particle_spacing))
        .collect();
    remove_inside(
        &mut particles,
        &scene.colliders(),
        0.5 * params.particle_spacing,
    );
    (params, particles)
}

/// A fluid for the level on `device`, colliders set.
pub fn build_fluid(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    level: &Level,
    scene: &Scene,
    size: SizeOptions,
) -> Result<Fluid, FluidError> {
    let (params, particles) = level_fluid(level, scene, size);
    let mut fluid = Fluid::new(device, queue, params, &particles)?;
    fluid.set_colliders(&scene.colliders())?;
    Ok(fluid)
}
