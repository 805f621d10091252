//! A frame on the CPU: planned as the GPU plans it ([`crate::StepPlan`]),
//! its sub-steps run one after the other, then what the GPU path gathers
//! over a frame: the bodies' impulses, the solver's statistics, the stage
//! timings (wall clock) and one frame of diffuse particles.

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use super::bodies::{BodyInputs, body_impulses};
use super::foam::{FoamFluid, advect, spawn};
use super::{CpuFluid, CpuStages};
use crate::dfsph::recorded_iterations;
use crate::foam::{FoamParams, FoamSettings};
use crate::gpu_types::{GpuCollider, SimParams};
use crate::validate::num_bodies;
use crate::{
    BodyForces, BodyImpulse, DiffuseParticle, FluidError, MAX_SUBSTEPS, Solver, SolverStats,
    StepPlan, StepReport,
};

/// The diffuse particles' ring on the CPU, slot for slot as the GPU's.
pub(crate) struct CpuFoam {
    pub settings: FoamSettings,
    pub pos: Vec<Vec4>,
    pub vel: Vec<Vec4>,
    /// Particles ever born; the next one takes slot `head % capacity`.
    pub head: u32,
    /// Frames run: each frame's random seed, as the GPU's.
    frame: u32,
}

impl CpuFoam {
    fn new(settings: FoamSettings) -> Self {
        let n = settings.capacity as usize;
        Self {
            settings,
            pos: vec![Vec4::ZERO; n],
            vel: vec![Vec4::ZERO; n],
            head: 0,
            frame: 0,
        }
    }
}

impl CpuFluid {
    /// The longest sub-step a frame of `dt` may take now (s), as
    /// [`crate::Fluid::substep_bound`] gives it.
    pub fn substep_bound(&self, dt: f32) -> f32 {
        let push = self.pointer.map_or(0.0, |p| p.strength);
        // new water leaves the nozzles at their speed
        let v_max = self.v_max.max(self.runs.max_speed());
        self.derived.substep_bound(v_max, push, dt)
    }

    /// Sub-steps and their length for a frame of `dt`, as
    /// [`crate::Fluid::substeps_for`] chooses them.
    pub fn substeps_for(&self, dt: f32) -> (u32, f32) {
        let plan = self.plan(dt);
        (plan.count, plan.dt)
    }

    /// As [`crate::Fluid::plan`].
    pub fn plan(&self, dt: f32) -> StepPlan {
        StepPlan::for_frame(dt, self.substep_bound(dt), self.params.max_substeps, None)
    }

    /// As [`crate::Fluid::plan_within`].
    pub fn plan_within(&self, dt: f32, budget: u32) -> StepPlan {
        let bound = self.substep_bound(dt);
        StepPlan::for_frame(dt, bound, self.params.max_substeps, Some(budget))
    }

    /// One frame of `dt` seconds, split into sub-steps exactly as
    /// [`crate::Fluid::step`] splits it; returns the sub-step count.
    pub fn step(&mut self, dt: f32) -> u32 {
        let plan = self.plan(dt);
        self.step_planned(plan).substeps
    }

    /// As [`crate::Fluid::step_planned`]: exactly the planned sub-steps
    /// (at most [`MAX_SUBSTEPS`]), then the frame's bodies, statistics,
    /// timings and foam.
    pub fn step_planned(&mut self, plan: StepPlan) -> StepReport {
        let (count, sub_dt) = (plan.count.min(MAX_SUBSTEPS), plan.dt);
        if count == 0 || !(sub_dt > 0.0 && sub_dt.is_finite()) {
            return StepReport::default();
        }
        let gpu: Vec<GpuCollider> = self.colliders.iter().map(GpuCollider::from).collect();
        let sinks: Vec<GpuCollider> = self.sinks.iter().map(GpuCollider::sink).collect();
        let frame = self
            .runs
            .plan_frame(self.time, count, sub_dt, &mut self.grid_ready);
        let bodies = num_bodies(&self.colliders);
        let mut impulses = vec![BodyImpulse::default(); bodies];
        let mut stats = SolverStats::default();
        let mut ms: Vec<f32> = Vec::new();
        let recorded = recorded_iterations(self.stats.as_ref(), &self.params);
        self.recorded = recorded;
        for s in 0..count {
            let mut sp = SimParams::new(
                &self.params,
                &self.derived,
                self.capacity as u32,
                self.colliders.len() as u32,
                bodies as u32,
                self.pointer,
            );
            sp.compact = self.flowing as u32;
            sp.num_sinks = self.sinks.len() as u32;
            let (first, n) = frame.spans[s as usize];
            (sp.emit_first, sp.emit_count) = (first, n);
            let points = &frame.points[first as usize..(first + n) as usize];
            sp.dt = sub_dt;
            sp.max_speed = self.derived.speed_cap(sub_dt);
            sp.substep_alpha = (s + 1) as f32 / count as f32;
            sp.max_iterations = recorded[0];
            sp.max_iterations_density = recorded[1];
            match self.params.solver {
                Solver::Wcsph => self.substep(&sp, &gpu),
                Solver::Dfsph => {
                    self.dfsph_substep(&sp, &gpu, &sinks, points);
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
            if bodies > 0 {
                add_impulses(&mut impulses, &sp, &gpu, &self.stages, self.params.solver);
            }
            ms.resize(self.stages.ms.len(), 0.0);
            ms.iter_mut()
                .zip(&self.stages.ms)
                .for_each(|(a, b)| *a += b / count as f32);
            self.last_sp = Some(sp);
        }
        if self.params.solver == Solver::Dfsph {
            self.v_max = stats.max_speed;
            stats.population = self.population;
            self.stats = Some(stats);
        }
        for c in &mut self.colliders {
            c.prev_center = c.center;
            c.velocity = Vec3::ZERO;
        }
        let simulated = count as f32 * sub_dt;
        self.time += simulated as f64;
        self.timings = Some(ms);
        self.body_forces = (bodies > 0).then_some(BodyForces {
            bodies: impulses,
            simulated,
            time: self.time,
        });
        self.foam_frame(simulated);
        StepReport {
            substeps: count,
            substep_dt: sub_dt,
            simulated,
        }
    }

    /// [`crate::Fluid::relax`]'s twin: the same sub-steps from the same
    /// parameters, the external forces cleared (as the GPU's are), the
    /// velocities and warm starts cleared on the same schedule.
    pub fn relax(&mut self) {
        let (count, coast) = crate::relaxation::relax_schedule(self.params.solver);
        if count == 0 || self.pos.is_empty() {
            return;
        }
        let (mut sp, still) = crate::relaxation::relax_setup(
            &self.params,
            &self.derived,
            self.capacity as u32,
            &self.colliders,
        );
        sp.compact = self.flowing as u32;
        self.ext.fill(Vec3::ZERO);
        for s in 0..count {
            match self.params.solver {
                Solver::Wcsph => self.substep(&sp, &still),
                Solver::Dfsph => self.dfsph_substep(&sp, &still, &[], &[]),
            }
            if (s + 1) % coast == 0 || s + 1 == count {
                self.vel.fill(Vec4::ZERO);
                self.warm.fill([0.0; 2]);
            }
        }
        self.grid_ready = true;
    }

    /// What the coupled colliders received over the last frame (exact: the
    /// CPU has no read-back to wait for).
    pub fn body_forces(&self) -> Option<BodyForces> {
        self.body_forces.clone()
    }

    /// DFSPH: the iteration caps the last frame's solves ran under,
    /// [divergence, density] (as [`crate::Fluid::recorded_iterations`]).
    pub fn recorded_iterations(&self) -> Option<[u32; 2]> {
        (self.params.solver == Solver::Dfsph).then_some(self.recorded)
    }

    /// Mean wall-clock milliseconds per stage of the last frame's sub-steps.
    pub fn stage_timings(&self) -> Option<Vec<f32>> {
        self.timings.clone()
    }

    /// As [`crate::Fluid::set_foam`].
    pub fn set_foam(&mut self, settings: Option<FoamSettings>) -> Result<(), FluidError> {
        let Some(settings) = settings else {
            self.foam = None;
            return Ok(());
        };
        settings.validate()?;
        if self.foam.as_ref().is_none_or(|f| f.settings != settings) {
            self.foam = Some(CpuFoam::new(settings));
        }
        Ok(())
    }

    /// The diffuse particles' ring, slot by slot (xyz, w = life left; xyz,
    /// w = kind), and how many were ever born; `None` with foam off.
    pub fn foam_slots(&self) -> Option<(&[Vec4], &[Vec4], u32)> {
        let f = self.foam.as_ref()?;
        Some((&f.pos, &f.vel, f.head))
    }

    /// As [`crate::Fluid::read_foam`].
    pub fn foam(&self) -> Option<(Vec<DiffuseParticle>, u32)> {
        let (pos, vel, head) = self.foam_slots()?;
        let slots = pos
            .iter()
            .zip(vel)
            .map(|(p, v)| DiffuseParticle::from_gpu(p.to_array(), v.to_array()))
            .collect();
        Some((slots, head))
    }

    /// One frame of `dt` seconds of the diffuse particles, against the
    /// fluid the last sub-step left: the twin's `foam_frame`, in parallel.
    fn foam_frame(&mut self, dt: f32) {
        let (Some(foam), Some(sp)) = (&mut self.foam, &self.last_sp) else {
            return;
        };
        foam.frame = foam.frame.wrapping_add(1);
        let fp = FoamParams::new(&foam.settings, self.params.gravity, dt, foam.frame);
        let st = &self.stages;
        let vel: Vec<Vec4> = st.sorted_vel.iter().map(|v| v.extend(0.0)).collect();
        let fluid = FoamFluid {
            sp,
            cell_start: &st.cell_start,
            sorted_pos: &st.sorted_pos,
            sorted_vel: &vel,
        };
        // foam_frame's result, the advection and the births in parallel
        foam.pos
            .par_iter_mut()
            .zip(foam.vel.par_iter_mut())
            .for_each(|(p, v)| (*p, *v) = advect(&fluid, &fp, *p, *v));
        let born: Vec<Vec<(Vec4, Vec4)>> = (0..st.sorted_pos.len())
            .into_par_iter()
            .map(|i| spawn(&fluid, &fp, i))
            .collect();
        for (p, v) in born.into_iter().flatten() {
            let slot = (foam.head % fp.capacity) as usize;
            foam.pos[slot] = p;
            foam.vel[slot] = v;
            foam.head = foam.head.wrapping_add(1);
        }
    }
}

/// Adds what the sub-step just run gave each coupled collider.
fn add_impulses(
    sums: &mut [BodyImpulse],
    sp: &SimParams,
    colliders: &[GpuCollider],
    st: &CpuStages,
    solver: Solver,
) {
    let pos: Vec<Vec3> = st.sorted_pos.iter().map(|p| p.truncate()).collect();
    let input = BodyInputs {
        pos: &pos,
        vel: &st.sorted_vel,
        state: &st.sorted_state,
        accel: &st.sorted_accel,
        ext: &st.sorted_ext,
        pre_integrated: solver == Solver::Dfsph,
    };
    for (sum, b) in sums.iter_mut().zip(body_impulses(sp, colliders, &input)) {
        sum.impulse += b.impulse;
        sum.angular_impulse += b.angular_impulse;
    }
}
