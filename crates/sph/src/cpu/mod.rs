//! The CPU backend and twin: the same sub-step as the WGSL kernels,
//! function by function, from the same `SimParams`, in f32, with rayon.
//! Tests check every GPU stage against it; [`crate::Fluid`] runs it
//! instead of the GPU passes where the adapter is a software rasterizer
//! ([`crate::Sim`]).

use glam::{Vec3, Vec4};

use self::dfsph::{Lists, SolveReport};
use self::frame::CpuFoam;
use crate::flow::EmitterRuns;
use crate::gpu_types::SimParams;
use crate::validate::{validate_colliders, validate_forces, validate_particles, validate_pointer};
use crate::{
    Aabb, BodyForces, Collider, DerivedParams, FluidError, FluidParams, Particle, ParticleState,
    Pointer, Population, SolverStats,
};

/// The internal arrays of the last sub-step, as [`crate::DebugState`] has them.
#[derive(Clone, Debug, Default)]
pub struct CpuStages {
    /// Cell keys in sorted order.
    pub keys: Vec<u32>,
    /// The particle (input index) in each sorted slot.
    pub order: Vec<u32>,
    /// First sorted slot with key >= c, for every cell c and one past.
    pub cell_start: Vec<u32>,
    /// The slots the grid took: every particle, or, where the fluid flows,
    /// the living and the just emitted (the leavers among them are gone).
    pub slots: u32,
    /// (density (kg/m³), pressure (Pa)) per sorted slot.
    pub sorted_state: Vec<[f32; 2]>,
    /// Positions per sorted slot (w: the density they last had), as the
    /// sub-step's passes saw them.
    pub sorted_pos: Vec<Vec4>,
    /// External forces per sorted slot (N).
    pub sorted_ext: Vec<Vec3>,
    /// Acceleration per sorted slot (m/s²; DFSPH: the non-pressure part).
    pub sorted_accel: Vec<Vec3>,
    /// DFSPH: the neighbour lists and their kernel gradients.
    pub lists: Lists,
    /// DFSPH: (α, source, κ divergence, κ density) per sorted slot.
    pub sorted_solver: Vec<[f32; 4]>,
    /// Velocities per sorted slot (m/s): DFSPH's after the density solve,
    /// WCSPH's at the sub-step's start.
    pub sorted_vel: Vec<Vec3>,
    /// DFSPH: what the divergence and density solves did.
    pub solves: [SolveReport; 2],
    /// Wall-clock milliseconds of each stage ([`crate::Stage::DFSPH`] or
    /// [`crate::Stage::WCSPH`] order).
    pub ms: Vec<f32>,
}

impl CpuStages {
    /// DFSPH: the neighbour lists in the GPU's layout (counts, then the
    /// k-th neighbour of slot i at N (1 + k) + i); empty for WCSPH.
    pub fn neighbours(&self) -> Vec<u32> {
        if self.lists.is_empty() {
            return Vec::new();
        }
        self.lists.gpu_layout()
    }
}

/// The CPU twin of [`crate::Fluid`]: the same parameters, checks and
/// sub-steps, run on the CPU (rayon), no device needed.
///
/// ```
/// use onde_sph::cpu::CpuFluid;
/// let (params, particles) = onde_sph::setup::dam_break(500);
/// let mut fluid = CpuFluid::new(params, &particles).unwrap();
/// let substeps = fluid.step(1.0 / 60.0);
/// assert!(substeps >= 1 && fluid.time() > 0.0);
/// assert!(fluid.particles().iter().all(|p| p.position.is_finite()));
/// ```
pub struct CpuFluid {
    params: FluidParams,
    derived: DerivedParams,
    pos: Vec<Vec4>,
    vel: Vec<Vec4>,
    ext: Vec<Vec3>,
    colliders: Vec<Collider>,
    pointer: Option<Pointer>,
    time: f64,
    /// DFSPH: κ of both solves per particle, for the warm start.
    warm: Vec<[f32; 2]>,
    /// DFSPH: the largest speed the next frame's dt is chosen from.
    v_max: f32,
    /// DFSPH: what the last frame's solves did.
    stats: Option<SolverStats>,
    /// What the coupled colliders received in the last frame.
    body_forces: Option<BodyForces>,
    /// Diffuse particles, when turned on.
    foam: Option<CpuFoam>,
    /// Mean wall-clock milliseconds per stage over the last frame.
    timings: Option<Vec<f32>>,
    /// DFSPH: the iteration caps of the last frame.
    recorded: [u32; 2],
    /// The last sub-step's parameters (the foam reads the fluid it left).
    last_sp: Option<SimParams>,
    /// Arrays of the last sub-step.
    pub stages: CpuStages,
    /// The most particles it holds.
    capacity: usize,
    /// Particles may come and go (see [`crate::Fluid::flows`]).
    flowing: bool,
    runs: EmitterRuns,
    sinks: Vec<Aabb>,
    /// Whether a sub-step has built the grid the emitters test against.
    grid_ready: bool,
    population: Population,
}

impl CpuFluid {
    /// A fluid of `particles` with `params`, checked as
    /// [`crate::Fluid::new`] checks them (less the device's limits).
    pub fn new(params: FluidParams, particles: &[Particle]) -> Result<Self, FluidError> {
        let derived = params.derive()?;
        validate_particles(&params, particles)?;
        let capacity = crate::validate::capacity(&params, particles.len())?;
        Ok(Self {
            capacity,
            flowing: crate::validate::flows(&params, particles.len()),
            runs: EmitterRuns::default(),
            sinks: Vec::new(),
            grid_ready: false,
            population: Population {
                alive: particles.len() as u32,
                ..Population::default()
            },
            params,
            derived,
            pos: particles.iter().map(|p| p.position.extend(0.0)).collect(),
            vel: particles.iter().map(|p| p.velocity.extend(0.0)).collect(),
            ext: vec![Vec3::ZERO; particles.len()],
            colliders: Vec::new(),
            pointer: None,
            time: 0.0,
            warm: vec![[0.0; 2]; particles.len()],
            v_max: particles
                .iter()
                .map(|p| p.velocity.length())
                .fold(0.0, f32::max),
            stats: None,
            body_forces: None,
            foam: None,
            timings: None,
            last_sp: None,
            recorded: crate::dfsph::recorded_iterations(None, &params),
            stages: CpuStages::default(),
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// Whether the fluid has no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// The parameters in use.
    pub fn params(&self) -> &FluidParams {
        &self.params
    }
    /// The quantities derived from the parameters.
    pub fn derived(&self) -> &DerivedParams {
        &self.derived
    }
    /// Changes the parameters [`crate::Fluid::set_params`] may change live.
    pub fn set_params(&mut self, params: FluidParams) -> Result<(), FluidError> {
        self.derived = crate::params::live_change(&self.params, &params)?;
        self.params = params;
        Ok(())
    }
    /// Simulated seconds since creation.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// DFSPH: what the last frame's solves did (exact, no read-back lag);
    /// `None` before the first frame and for WCSPH.
    pub fn solver_stats(&self) -> Option<SolverStats> {
        self.stats
    }

    /// Replaces the solid colliders, checked as [`crate::Fluid::set_colliders`]
    /// checks them.
    pub fn set_colliders(&mut self, colliders: &[Collider]) -> Result<(), FluidError> {
        validate_colliders(colliders)?;
        crate::validate::validate_collider_room(colliders.len(), self.sinks.len())?;
        self.colliders = colliders.to_vec();
        Ok(())
    }

    /// Sets or clears (`None`) the interaction force.
    pub fn set_pointer(&mut self, pointer: Option<Pointer>) -> Result<(), FluidError> {
        validate_pointer(&pointer)?;
        self.pointer = pointer;
        Ok(())
    }

    /// One force per particle (N), in input order, kept until replaced;
    /// an empty slice clears them.
    pub fn set_external_forces(&mut self, forces: &[Vec3]) -> Result<(), FluidError> {
        crate::validate::validate_forces_still(self.flowing, forces)?;
        validate_forces(forces, self.pos.len())?;
        if forces.is_empty() {
            self.ext.fill(Vec3::ZERO);
        } else {
            self.ext.copy_from_slice(forces);
        }
        Ok(())
    }

    /// Positions (xyz, w = density) and velocities (xyz, w = pressure) in
    /// input order, as [`crate::Fluid::positions_buffer`] holds them.
    pub fn raw(&self) -> (&[Vec4], &[Vec4]) {
        (&self.pos, &self.vel)
    }

    /// Every particle's state, in input order.
    pub fn particles(&self) -> Vec<ParticleState> {
        self.pos
            .iter()
            .zip(&self.vel)
            .map(|(p, v)| ParticleState {
                position: p.truncate(),
                velocity: v.truncate(),
                density: p.w,
                pressure: v.w,
            })
            .collect()
    }
}

#[cfg_attr(not(feature = "internals"), allow(dead_code))]
mod bodies;
mod flow;
mod frame;
mod substep;
internal! { mod dfsph; }
internal! { mod surface; }
internal! { mod foam; }
#[cfg_attr(not(feature = "internals"), allow(dead_code))]
mod grid;
#[cfg_attr(not(feature = "internals"), allow(dead_code))]
mod passes;
#[cfg_attr(not(feature = "internals"), allow(dead_code))]
mod walls;

// the twin's passes, one function per kernel: public with the `internals`
// feature, for the tests that compare them with the GPU's
#[cfg(feature = "internals")]
#[doc(hidden)]
pub use bodies::{BodyInputs, body_impulses};
#[cfg(not(feature = "internals"))]
#[allow(unused_imports)]
pub(crate) use {
    bodies::{BodyInputs, body_impulses},
    grid::*,
    passes::*,
    walls::*,
};
#[cfg(feature = "internals")]
#[doc(hidden)]
pub use {grid::*, passes::*, walls::*};
