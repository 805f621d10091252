//! A frame's sub-steps: planned once ([`StepPlan`]), then recorded, each
//! the full pass sequence of the running solver.

use glam::Vec3;

use super::Fluid;
use super::buffers::SLOT;
use crate::dfsph::recorded_iterations;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::validate::num_bodies;
use crate::{MAX_SUBSTEPS, StepPlan, StepReport};

/// Byte offset of the population in the solver's head.
const POPULATION_AT: u64 = std::mem::offset_of!(crate::gpu_types::GpuSolverHead, population) as u64;

impl Fluid {
    /// The sub-step's flow fields: whether dead slots sort last, the sinks.
    pub(super) fn flow_params(&self, sp: &mut SimParams) {
        sp.compact = self.flowing as u32;
        sp.num_sinks = self.sinks.len() as u32;
    }

    /// Sub-steps `step(dt)` would take, and their length: WCSPH's acoustic
    /// bound, or DFSPH's λ s / v_max from the last read-back largest speed,
    /// raised by what gravity and the pointer can add in the frame.
    pub fn substeps_for(&self, dt: f32) -> (u32, f32) {
        let plan = self.plan(dt);
        (plan.count, plan.dt)
    }

    /// The sub-steps of a frame of `dt` seconds, from the newest read-back
    /// (see [`Fluid::substeps_for`]).
    pub fn plan(&self, dt: f32) -> StepPlan {
        StepPlan::for_frame(dt, self.substep_bound(dt), self.params.max_substeps, None)
    }

    /// As [`Fluid::plan`], with at most `budget` sub-steps: a frame longer
    /// than they can cover is simulated short (the fluid runs slower than
    /// real time rather than stall a slow machine).
    pub fn plan_within(&self, dt: f32, budget: u32) -> StepPlan {
        let bound = self.substep_bound(dt);
        StepPlan::for_frame(dt, bound, self.params.max_substeps, Some(budget))
    }

    /// The longest sub-step a frame of `dt` may take now (s).
    pub fn substep_bound(&self, dt: f32) -> f32 {
        if let Some(cpu) = &self.cpu {
            return cpu.substep_bound(dt);
        }
        // the newest read-back, as `step` will use it: what this promises
        // is what the next `step` does
        let v_max = self
            .dfsph
            .as_ref()
            .map_or(0.0, |d| d.stats.latest().map_or(d.v_max, |s| s.max_speed));
        let push = self.pointer.map_or(0.0, |p| p.strength);
        // new water leaves the nozzles at their speed
        let v_max = v_max.max(self.runs.max_speed());
        self.derived.substep_bound(v_max, push, dt)
    }

    /// Records one frame of `dt` seconds into `encoder`: as many sub-steps
    /// as the stability bound asks ([`Fluid::plan`]), each the full pass
    /// sequence of [`Fluid::stage_order`]. Blocks on nothing (the CPU backend runs
    /// its sub-steps inside this call).
    ///
    /// Rules: submit the encoder before the next `step` (its parameter
    /// blocks live in one ring of [`crate::MAX_SUBSTEPS`] = 64 slots, so one
    /// submission holds at most 64 sub-steps), then call
    /// [`Fluid::fetch_timings`], which starts the read-backs the next
    /// frame's time step is chosen from.
    pub fn step(&mut self, encoder: &mut wgpu::CommandEncoder, dt: f32) -> StepReport {
        let plan = self.plan(dt);
        self.step_planned(encoder, plan)
    }

    /// As [`Fluid::step`], for sub-steps planned beforehand ([`Fluid::plan`],
    /// [`Fluid::plan_within`]): what the bodies were advanced by is what is
    /// simulated. A `count` over [`crate::MAX_SUBSTEPS`] is capped.
    pub fn step_planned(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        plan: StepPlan,
    ) -> StepReport {
        if let Some(cpu) = &mut self.cpu {
            // the CPU's sub-steps run now; the frame's encoder carries only
            // what the renderers read
            let report = cpu.step_planned(plan);
            self.upload_cpu();
            return report;
        }
        if let Some(d) = &mut self.dfsph {
            let stats = d.stats.latest();
            if let Some(stats) = stats {
                d.v_max = stats.max_speed;
            }
            d.recorded = recorded_iterations(stats.as_ref(), &self.params);
        }
        let (count, sub_dt) = (plan.count.min(MAX_SUBSTEPS), plan.dt);
        if count == 0 || !(sub_dt > 0.0 && sub_dt.is_finite()) {
            return StepReport::default();
        }
        if self.slot_cursor + count > MAX_SUBSTEPS {
            self.slot_cursor = 0;
        }
        let first = self.slot_cursor;
        self.slot_cursor += count;

        let mut gpu: Vec<GpuCollider> = self.colliders.iter().map(GpuCollider::from).collect();
        gpu.extend(self.sinks.iter().map(GpuCollider::sink));
        if !gpu.is_empty() {
            self.queue
                .write_buffer(&self.buffers.colliders, 0, bytemuck::cast_slice(&gpu));
        }
        let (time, mut ready) = (self.time, self.grid_ready);
        let frame = self.runs.plan_frame(time, count, sub_dt, &mut ready);
        self.grid_ready = ready;
        if let Some(e) = self.emit.as_ref().filter(|_| !frame.points.is_empty()) {
            let words = crate::fluid::flow::candidate_words(&frame.points);
            self.queue
                .write_buffer(&e.candidates, 0, bytemuck::cast_slice(&words));
        }
        let mut bytes = vec![0u8; (SLOT * count as u64) as usize];
        let mut surface = false;
        for s in 0..count {
            let mut sp = SimParams::new(
                &self.params,
                &self.derived,
                self.n,
                self.colliders.len() as u32,
                num_bodies(&self.colliders) as u32,
                self.pointer,
            );
            sp.dt = sub_dt;
            sp.max_speed = self.derived.speed_cap(sub_dt);
            sp.substep_alpha = (s + 1) as f32 / count as f32;
            if let Some(d) = &self.dfsph {
                sp.max_iterations = d.recorded[0];
                sp.max_iterations_density = d.recorded[1];
            }
            surface = sp.surface_forces();
            self.flow_params(&mut sp);
            (sp.emit_first, sp.emit_count) = frame.spans[s as usize];
            let at = (s as u64 * SLOT) as usize;
            bytes[at..at + size_of::<SimParams>()].copy_from_slice(bytemuck::bytes_of(&sp));
        }
        self.queue
            .write_buffer(&self.buffers.params, first as u64 * SLOT, &bytes);
        let timed = self.timer.as_ref().is_some_and(|t| t.can_time());
        if self.dfsph.is_some() {
            // the frame's statistics restart; the control blocks are reset
            // by each solve's warm start
            let frame_stats = size_of::<crate::gpu_types::GpuFrameStats>() as u64;
            encoder.clear_buffer(&self.buffers.solver, 0, Some(frame_stats));
        }
        let bodies = num_bodies(&self.colliders);
        if bodies > 0 {
            self.bodies.clear(encoder);
        }
        for s in 0..count {
            let offset = ((first + s) as u64 * SLOT) as u32;
            match &self.dfsph {
                Some(d) => {
                    let emits = frame.spans[s as usize].1 > 0;
                    self.encode_emit(encoder, emits, offset, timed && s == 0);
                    self.encode_dfsph_substep(encoder, d, offset, timed && s == 0, surface)
                }
                None => self.encode_substep(encoder, offset, timed && s == 0),
            }
            if bodies > 0 {
                self.bodies.encode(encoder, offset, bodies as u32, None);
            }
        }
        if timed && let Some(timer) = &mut self.timer {
            timer.finish(encoder);
        }
        if let Some(d) = &mut self.dfsph {
            // the population beside the solver's statistics, read back with them
            let (cells, at) = self.buffers.count_at(&self.derived);
            encoder.copy_buffer_to_buffer(cells, at, &self.buffers.solver, POPULATION_AT, 16);
            d.stats.copy(encoder, &self.buffers.solver);
        }
        // colliders rest from now on unless moved again
        for c in &mut self.colliders {
            c.prev_center = c.center;
            c.velocity = Vec3::ZERO;
        }
        let simulated = count as f32 * sub_dt;
        self.time += simulated as f64;
        self.last_offset = ((first + count - 1) as u64 * SLOT) as u32;
        self.encode_foam(encoder, simulated);
        if bodies > 0 {
            self.bodies.copy(encoder, bodies, simulated, self.time);
        }
        StepReport {
            substeps: count,
            substep_dt: sub_dt,
            simulated,
        }
    }
}
