//! The CPU twin: the same sub-step as the WGSL kernels, function by
//! function, from the same `SimParams`, in f32, with rayon. Tests check
//! every GPU stage against it; the benchmark uses it as the baseline.

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use self::dfsph::{Lists, Pass, SolveReport};
use crate::dfsph::recorded_iterations;
use crate::gpu_types::MAX_NEIGHBOURS;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::params::substeps;
use crate::validate::{validate_colliders, validate_forces, validate_particles, validate_pointer};
use crate::{
    Collider, DerivedParams, FluidError, FluidParams, Particle, ParticleState, Pointer, Solver,
    SolverStats,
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
    /// (density (kg/m³), pressure (Pa)) per sorted slot.
    pub sorted_state: Vec<[f32; 2]>,
    /// Acceleration per sorted slot (m/s²; DFSPH: the non-pressure part).
    pub sorted_accel: Vec<Vec3>,
    /// DFSPH: the lists, (α, source, κ divergence, κ density) per slot, the
    /// velocities after the density solve, and what each solve did.
    pub neighbours: Vec<u32>,
    /// DFSPH: (α, source, κ divergence, κ density) per sorted slot.
    pub sorted_solver: Vec<[f32; 4]>,
    /// DFSPH: velocities per sorted slot after the density solve (m/s).
    pub sorted_vel: Vec<Vec3>,
    /// DFSPH: what the divergence and density solves did.
    pub solves: [SolveReport; 2],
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
    /// Arrays of the last sub-step.
    pub stages: CpuStages,
}

impl CpuFluid {
    /// A fluid of `particles` with `params`, checked as
    /// [`crate::Fluid::new`] checks them (less the device's limits).
    pub fn new(params: FluidParams, particles: &[Particle]) -> Result<Self, FluidError> {
        let derived = params.derive()?;
        validate_particles(&params, particles)?;
        Ok(Self {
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
            stages: CpuStages::default(),
        })
    }

    /// The quantities derived from the parameters.
    pub fn derived(&self) -> &DerivedParams {
        &self.derived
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

    /// Sub-steps and their length for a frame of `dt`, as
    /// [`crate::Fluid::substeps_for`] chooses them.
    pub fn substeps_for(&self, dt: f32) -> (u32, f32) {
        let push = self.pointer.map_or(0.0, |p| p.strength);
        let bound = self.derived.substep_bound(self.v_max, push, dt);
        substeps(dt, bound, self.params.max_substeps)
    }

    /// Replaces the solid colliders, checked as [`crate::Fluid::set_colliders`]
    /// checks them.
    pub fn set_colliders(&mut self, colliders: &[Collider]) -> Result<(), FluidError> {
        validate_colliders(colliders)?;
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
        validate_forces(forces, self.pos.len())?;
        if forces.is_empty() {
            self.ext.fill(Vec3::ZERO);
        } else {
            self.ext.copy_from_slice(forces);
        }
        Ok(())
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

    /// One frame of `dt` seconds, split into sub-steps exactly as
    /// [`crate::Fluid::step`] splits it.
    pub fn step(&mut self, dt: f32) -> u32 {
        let (count, sub_dt) = self.substeps_for(dt);
        let gpu: Vec<GpuCollider> = self.colliders.iter().map(GpuCollider::from).collect();
        let mut stats = SolverStats::default();
        let recorded = recorded_iterations(self.stats.as_ref(), &self.params);
        for s in 0..count {
            let mut sp = SimParams::new(
                &self.params,
                &self.derived,
                self.pos.len() as u32,
                gpu.len() as u32,
                crate::validate::num_bodies(&self.colliders) as u32,
                self.pointer,
            );
            sp.dt = sub_dt;
            sp.max_speed = self.derived.speed_cap(sub_dt);
            sp.substep_alpha = (s + 1) as f32 / count as f32;
            sp.max_iterations = recorded[0];
            sp.max_iterations_density = recorded[1];
            match self.params.solver {
                Solver::Wcsph => self.substep(&sp, &gpu),
                Solver::Dfsph => {
                    self.dfsph_substep(&sp, &gpu);
                    stats.substeps += 1;
                    for (k, r) in self.stages.solves.iter().enumerate() {
                        stats.iterations[k] += r.iterations;
                        stats.max_iterations[k] = stats.max_iterations[k].max(r.iterations);
                        stats.max_error[k] = stats.max_error[k].max(r.error);
                    }
                    let fastest = self.vel.iter().map(|v| v.truncate().length());
                    stats.max_speed = stats.max_speed.max(fastest.fold(0.0, f32::max));
                }
            }
        }
        if self.params.solver == Solver::Dfsph && count > 0 {
            self.v_max = stats.max_speed;
            self.stats = Some(stats);
        }
        for c in &mut self.colliders {
            c.prev_center = c.center;
            c.velocity = Vec3::ZERO;
        }
        self.time += (count as f32 * sub_dt) as f64;
        count
    }

    /// [`crate::Fluid::relax`]'s twin: the same sub-steps from the same
    /// parameters, the external forces cleared (as the GPU's are), the
    /// velocities and warm starts cleared on the same schedule.
    pub fn relax(&mut self) {
        let (count, coast) = crate::fluid::relax_schedule(self.params.solver);
        if count == 0 || self.pos.is_empty() {
            return;
        }
        let (sp, still) = crate::fluid::relax_setup(
            &self.params,
            &self.derived,
            self.pos.len() as u32,
            &self.colliders,
        );
        self.ext.fill(Vec3::ZERO);
        for s in 0..count {
            match self.params.solver {
                Solver::Wcsph => self.substep(&sp, &still),
                Solver::Dfsph => self.dfsph_substep(&sp, &still),
            }
            if (s + 1) % coast == 0 || s + 1 == count {
                self.vel.fill(Vec4::ZERO);
                self.warm.fill([0.0; 2]);
            }
        }
    }

    /// The DFSPH sub-step in the GPU's order: hash → sort → ranges →
    /// reorder → neighbours → density (ρ, α) → divergence solve → viscosity
    /// → density solve → integrate.
    pub fn dfsph_substep(&mut self, sp: &SimParams, colliders: &[GpuCollider]) {
        let (keys, order, start) = cell_order(sp, &self.pos);
        let pos = gather(&order, &self.pos);
        let mut vel: Vec<Vec3> = gather(&order, &self.vel)
            .iter()
            .map(|v| v.truncate())
            .collect();
        let warm = gather(&order, &self.warm);
        let ext = gather(&order, &self.ext);
        let grid = Grid {
            sp,
            start: &start,
            pos: &pos,
        };
        let data = dfsph::neighbours(&grid, MAX_NEIGHBOURS);
        let pass = Pass {
            sp,
            pos: &pos,
            lists: Lists {
                n: pos.len(),
                data: &data,
            },
            colliders,
        };
        let (mut state, alpha) = pass.density();
        let (kappa_div, div) = pass.solve(0, &mut vel, &[], &state, &alpha, &warm);
        let accel = pass.viscosity(&vel, &state, &ext);
        let (kappa_dens, dens) = pass.solve(1, &mut vel, &accel, &state, &alpha, &warm);
        for (i, &id) in order.iter().enumerate() {
            let id = id as usize;
            let rho = state[i][0];
            let pressure = (kappa_div[i] + kappa_dens[i]) * rho * rho;
            state[i][1] = pressure;
            let (p, v) = dfsph::integrate(sp, colliders, pos[i].truncate(), vel[i]);
            self.pos[id] = p.extend(rho);
            self.vel[id] = v.extend(pressure);
            self.warm[id] = [kappa_div[i], kappa_dens[i]];
        }
        self.stages = CpuStages {
            keys,
            order,
            cell_start: start,
            sorted_state: state,
            sorted_accel: accel,
            sorted_solver: (0..pos.len())
                .map(|i| [alpha[i], 0.0, kappa_div[i], kappa_dens[i]])
                .collect(),
            neighbours: data,
            sorted_vel: vel,
            solves: [div, dens],
        };
    }

    /// hash → sort → ranges → reorder → density → forces → integrate.
    pub fn substep(&mut self, sp: &SimParams, colliders: &[GpuCollider]) {
        let (keys, order, start) = cell_order(sp, &self.pos);
        let sorted_pos = gather(&order, &self.pos);
        let sorted_vel = gather(&order, &self.vel);
        let grid = Grid {
            sp,
            start: &start,
            pos: &sorted_pos,
        };
        let state = density(&grid, colliders);
        let accel = forces(&grid, &sorted_vel, &state, colliders);
        let updated: Vec<(Vec4, Vec4)> = (0..sorted_pos.len())
            .into_par_iter()
            .map(|i| {
                let id = order[i] as usize;
                let (p, v) = integrate(
                    sp,
                    colliders,
                    sorted_pos[i].truncate(),
                    sorted_vel[i].truncate(),
                    accel[i] + self.ext[id] / sp.mass,
                );
                (p.extend(state[i][0]), v.extend(state[i][1]))
            })
            .collect();
        for (i, (p, v)) in updated.into_iter().enumerate() {
            let id = order[i] as usize;
            self.pos[id] = p;
            self.vel[id] = v;
        }
        self.stages = CpuStages {
            keys,
            order,
            cell_start: start,
            sorted_state: state,
            sorted_accel: accel,
            ..Default::default()
        };
    }
}

#[cfg_attr(not(feature = "internals"), allow(dead_code))]
mod bodies;
internal! { mod dfsph; }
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
