//! Checks on what a caller hands the fluid (GPU and CPU twin alike) and on
//! what the device can hold: a bad value is named and refused before any
//! buffer changes.

use glam::Vec3;

use crate::fluid::gather::{GATHER_WIDTH, max_rows};
use crate::gpu_types::MAX_NEIGHBOURS;
use crate::{
    Collider, DerivedParams, FluidError, FluidParams, MAX_COLLIDERS, Particle, Pointer, Solver,
    sort,
};

/// Checks the input particles: finite and inside the container.
pub(crate) fn validate_particles(
    params: &FluidParams,
    particles: &[Particle],
) -> Result<(), FluidError> {
    if particles.is_empty() {
        return Err(FluidError::NoParticles);
    }
    for (index, p) in particles.iter().enumerate() {
        if !(p.position.is_finite() && p.velocity.is_finite()) {
            return Err(FluidError::InvalidParticle {
                index,
                reason: "position and velocity must be finite".into(),
            });
        }
        if !params.container.contains(p.position) {
            return Err(FluidError::InvalidParticle {
                index,
                reason: format!("position {} is outside the container", p.position),
            });
        }
    }
    Ok(())
}

pub(crate) fn validate_colliders(colliders: &[Collider]) -> Result<(), FluidError> {
    if colliders.len() > MAX_COLLIDERS {
        return Err(FluidError::TooManyColliders {
            count: colliders.len(),
            max: MAX_COLLIDERS,
        });
    }
    colliders
        .iter()
        .enumerate()
        .try_for_each(|(i, c)| c.validate(i))?;
    let bodies = num_bodies(colliders);
    if let Some(i) = colliders[bodies..].iter().position(|c| c.coupled) {
        return Err(FluidError::InvalidCollider {
            index: bodies + i,
            reason: "coupled colliders (dynamic bodies) must come before the others".into(),
        });
    }
    Ok(())
}

/// The coupled colliders at the head of the list: the dynamic bodies.
pub(crate) fn num_bodies(colliders: &[Collider]) -> usize {
    colliders.iter().take_while(|c| c.coupled).count()
}

pub(crate) fn validate_pointer(pointer: &Option<Pointer>) -> Result<(), FluidError> {
    if let Some(p) = pointer {
        let ok = p.origin.is_finite()
            && p.direction.is_finite()
            && p.direction.length() > 1e-6
            && p.radius.is_finite()
            && p.radius >= 0.0
            && p.strength.is_finite()
            && p.strength.abs() <= 1e4;
        if !ok {
            return Err(FluidError::InvalidParameter {
                name: "pointer",
                value: format!("{p:?}"),
                allowed: "finite origin, non-zero direction, radius >= 0, |strength| <= 10000 m/s²",
            });
        }
    }
    Ok(())
}

/// External forces: none (cleared), or one finite force per particle.
pub(crate) fn validate_forces(forces: &[Vec3], expected: usize) -> Result<(), FluidError> {
    if forces.is_empty() {
        return Ok(());
    }
    if forces.len() != expected {
        return Err(FluidError::ForceCountMismatch {
            count: forces.len(),
            expected,
        });
    }
    match forces.iter().position(|f| !f.is_finite()) {
        Some(index) => Err(FluidError::InvalidParticle {
            index,
            reason: "external force must be finite".into(),
        }),
        None => Ok(()),
    }
}

/// The fluid's capacity: `max_particles`, or the particles given.
pub(crate) fn capacity(params: &FluidParams, count: usize) -> Result<usize, FluidError> {
    let max = params.max_particles as usize;
    if max == 0 {
        return Ok(count);
    }
    if max < count {
        return Err(FluidError::InvalidParameter {
            name: "max_particles",
            value: format!("{max} (the fluid starts with {count})"),
            allowed: "0 (as many as it starts with) or at least the starting count",
        });
    }
    if params.solver != Solver::Dfsph && max > count {
        return Err(FluidError::InvalidParameter {
            name: "max_particles",
            value: max.to_string(),
            allowed: "0 or the starting count with solver Wcsph (particles come and go in the DFSPH solver)",
        });
    }
    Ok(max)
}

/// Whether a fluid of `count` particles with `params` flows from the start
/// (room to grow, or an open face).
pub(crate) fn flows(params: &FluidParams, count: usize) -> bool {
    params.solver == Solver::Dfsph
        && (params.max_particles as usize > count || !params.open.is_empty())
}

/// Colliders and sinks share one uniform array.
pub(crate) fn validate_collider_room(colliders: usize, sinks: usize) -> Result<(), FluidError> {
    if colliders + sinks > MAX_COLLIDERS {
        return Err(FluidError::TooManyColliders {
            count: colliders + sinks,
            max: MAX_COLLIDERS,
        });
    }
    Ok(())
}

/// External forces address particles by slot, which a flowing fluid
/// reorders every sub-step: only clearing them is allowed there.
pub(crate) fn validate_forces_still(flowing: bool, forces: &[Vec3]) -> Result<(), FluidError> {
    if flowing && !forces.is_empty() {
        return Err(FluidError::InvalidParameter {
            name: "external_forces",
            value: format!("{} forces", forces.len()),
            allowed: "none on a fluid that flows (its particles change slots every sub-step)",
        });
    }
    Ok(())
}

/// The most particles this device can hold.
pub fn max_particles(limits: &wgpu::Limits) -> usize {
    max_particles_for(limits, Solver::Wcsph)
}

/// The most particles this device can hold with `solver` (DFSPH's
/// neighbour lists take 1 + 64 texels a particle in a texture
/// `GATHER_WIDTH` wide).
pub fn max_particles_for(limits: &wgpu::Limits, solver: Solver) -> usize {
    let per_buffer = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
        / 16;
    let max = (per_buffer as usize).min(sort::MAX_LEN as usize);
    match solver {
        Solver::Wcsph => max,
        // a device without textures that wide is refused by check_device
        Solver::Dfsph if limits.max_texture_dimension_2d >= GATHER_WIDTH => {
            let texels = GATHER_WIDTH as u64 * limits.max_texture_dimension_2d as u64;
            max.min((texels / (1 + MAX_NEIGHBOURS as u64)) as usize)
        }
        Solver::Dfsph => max,
    }
}

fn check_limit(limit: &'static str, needed: u64, available: u64) -> Result<(), FluidError> {
    if available < needed {
        return Err(FluidError::DeviceLimit {
            limit,
            needed,
            available,
        });
    }
    Ok(())
}

/// Whether a fluid of `count` particles with `params` fits the device.
pub(crate) fn check_device(
    limits: &wgpu::Limits,
    params: &FluidParams,
    derived: &DerivedParams,
    count: usize,
) -> Result<(), FluidError> {
    let max = max_particles_for(limits, params.solver);
    if count > max {
        return Err(FluidError::TooManyParticles { count, max });
    }
    // the fixed limits (storage buffers, workgroup size, the neighbour
    // textures' counts); then those that grow with the fluid
    crate::contract::check_minimum(limits, params.solver)?;
    check_limit(
        "max_storage_buffer_binding_size",
        4 * (derived.num_cells() as u64 + crate::fluid::POPULATION_WORDS as u64),
        limits.max_storage_buffer_binding_size,
    )?;
    if params.solver == Solver::Dfsph {
        // the gather textures' rows (crates/sph/src/fluid/gather.rs; their
        // width is in the minimum)
        check_limit(
            "max_texture_dimension_2d",
            max_rows(count as u32, MAX_NEIGHBOURS) as u64,
            limits.max_texture_dimension_2d as u64,
        )?;
    }
    Ok(())
}
