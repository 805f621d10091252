//! One sub-step on the CPU, pass by pass in the GPU's order, each pass
//! timed by the wall clock ([`CpuStages::ms`]).

use std::time::Instant;

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use super::dfsph::{self, Pass};
use super::flow::hash_flowing;
use super::grid::{Grid, counting_sort, gather, hash};
use super::passes::{density, forces, integrate};
use super::{CpuFluid, CpuStages};
use crate::Stage;
use crate::flow::Candidate;
use crate::gpu_types::{GpuCollider, MAX_NEIGHBOURS, SimParams};

/// Wall-clock milliseconds per stage, lap by lap.
struct Clock {
    last: Instant,
    ms: Vec<f32>,
}

impl Clock {
    fn new(stages: usize) -> Self {
        Self {
            last: Instant::now(),
            ms: vec![0.0; stages],
        }
    }

    /// Charges the time since the last lap to `stage` of `order`.
    fn lap(&mut self, order: &[Stage], stage: Stage) {
        let now = Instant::now();
        if let Some(k) = order.iter().position(|s| *s == stage) {
            self.ms[k] += (now - self.last).as_secs_f32() * 1e3;
        }
        self.last = now;
    }
}

impl CpuFluid {
    /// The DFSPH sub-step in the GPU's order: emit (`points`, where free) →
    /// hash (`sinks` remove) → sort → ranges →
    /// reorder → neighbours → density (ρ, α) → divergence solve → viscosity
    /// → surface tension (where σ > 0) → density solve → integrate.
    pub(crate) fn dfsph_substep(
        &mut self,
        sp: &SimParams,
        colliders: &[GpuCollider],
        sinks: &[GpuCollider],
        points: &[Candidate],
    ) {
        let order_of = &Stage::DFSPH;
        let mut clock = Clock::new(order_of.len());
        self.emit(sp, colliders, points);
        clock.lap(order_of, Stage::Emit);
        let flowing = sp.compact != 0;
        let keys = if flowing {
            hash_flowing(sp, sinks, &self.pos)
        } else {
            hash(sp, &self.pos)
        };
        clock.lap(order_of, Stage::Hash);
        // the ranges come with the counting sort: its time is the sort's;
        // where the fluid flows, the leavers' key num_cells sorts last
        let nc: u32 = sp.grid_dims.iter().product();
        let (mut keys, mut order, mut start) = counting_sort(&keys, nc + flowing as u32);
        let slots = self.pos.len() as u32;
        if flowing {
            let (before, alive) = (self.pos.len(), start[nc as usize] as usize);
            keys.truncate(alive);
            order.truncate(alive);
            start.truncate(nc as usize + 1);
            self.count_removed(before, alive);
        }
        clock.lap(order_of, Stage::Sort);
        let pos = gather(&order, &self.pos);
        let mut vel: Vec<Vec3> = order
            .iter()
            .map(|&i| self.vel[i as usize].truncate())
            .collect();
        let warm = gather(&order, &self.warm);
        let ext = gather(&order, &self.ext);
        clock.lap(order_of, Stage::Reorder);
        let grid = Grid {
            sp,
            start: &start,
            pos: &pos,
        };
        // last sub-step's rows, refilled
        let mut lists = std::mem::take(&mut self.stages.lists);
        dfsph::neighbours_into(&grid, MAX_NEIGHBOURS, &mut lists);
        clock.lap(order_of, Stage::Neighbours);
        let pass = Pass::new(sp, &pos, &lists, colliders);
        let (mut state, alpha) = pass.density();
        clock.lap(order_of, Stage::Density);
        let (kappa_div, div) = pass.solve(0, &mut vel, &[], &state, &alpha, &warm);
        clock.lap(order_of, Stage::Divergence);
        let mut accel = pass.viscosity(&vel, &state, &ext);
        clock.lap(order_of, Stage::Viscosity);
        if sp.surface_forces() {
            let normals = pass.normals(&state);
            pass.surface_tension(&state, &normals, &mut accel);
        }
        clock.lap(order_of, Stage::SurfaceTension);
        let (kappa_dens, dens) = pass.solve(1, &mut vel, &accel, &state, &alpha, &warm);
        clock.lap(order_of, Stage::Pressure);
        // the constraints in parallel, then each slot back to its particle
        // (where the fluid flows, to its sorted slot: the living first)
        let moved: Vec<(Vec3, Vec3)> = (0..pos.len())
            .into_par_iter()
            .map(|i| dfsph::integrate(sp, colliders, pos[i].truncate(), vel[i]))
            .collect();
        if flowing {
            let alive = order.len();
            self.pos.truncate(alive);
            self.vel.truncate(alive);
            self.warm.truncate(alive);
            self.ext.clear();
            self.ext.resize(alive, Vec3::ZERO);
        }
        for (i, (&id, (p, v))) in order.iter().zip(moved).enumerate() {
            let id = if flowing { i } else { id as usize };
            let rho = state[i][0];
            let pressure = (kappa_div[i] + kappa_dens[i]) * rho * rho;
            state[i][1] = pressure;
            self.pos[id] = p.extend(rho);
            self.vel[id] = v.extend(pressure);
            self.warm[id] = [kappa_div[i], kappa_dens[i]];
        }
        clock.lap(order_of, Stage::Integrate);
        self.stages = CpuStages {
            keys,
            order,
            cell_start: start,
            slots,
            sorted_pos: pos,
            sorted_ext: ext,
            sorted_state: state,
            sorted_accel: accel,
            sorted_solver: (0..kappa_div.len())
                .map(|i| [alpha[i], 0.0, kappa_div[i], kappa_dens[i]])
                .collect(),
            lists,
            sorted_vel: vel,
            solves: [div, dens],
            ms: clock.ms,
        };
    }

    /// hash → sort → ranges → reorder → density → forces → integrate.
    pub fn substep(&mut self, sp: &SimParams, colliders: &[GpuCollider]) {
        let order_of = &Stage::WCSPH;
        let mut clock = Clock::new(order_of.len());
        let keys = hash(sp, &self.pos);
        clock.lap(order_of, Stage::Hash);
        let (keys, order, start) = counting_sort(&keys, sp.grid_dims.iter().product());
        clock.lap(order_of, Stage::Sort);
        let sorted_pos = gather(&order, &self.pos);
        let sorted_vel = gather(&order, &self.vel);
        let sorted_ext = gather(&order, &self.ext);
        clock.lap(order_of, Stage::Reorder);
        let grid = Grid {
            sp,
            start: &start,
            pos: &sorted_pos,
        };
        let state = density(&grid, colliders);
        clock.lap(order_of, Stage::Density);
        let accel = forces(&grid, &sorted_vel, &state, colliders);
        clock.lap(order_of, Stage::Forces);
        let updated: Vec<(Vec4, Vec4)> = (0..sorted_pos.len())
            .into_par_iter()
            .map(|i| {
                let (p, v) = integrate(
                    sp,
                    colliders,
                    sorted_pos[i].truncate(),
                    sorted_vel[i].truncate(),
                    accel[i] + sorted_ext[i] / sp.mass,
                );
                (p.extend(state[i][0]), v.extend(state[i][1]))
            })
            .collect();
        for (i, (p, v)) in updated.into_iter().enumerate() {
            let id = order[i] as usize;
            self.pos[id] = p;
            self.vel[id] = v;
        }
        clock.lap(order_of, Stage::Integrate);
        self.stages = CpuStages {
            slots: keys.len() as u32,
            keys,
            order,
            cell_start: start,
            sorted_pos,
            sorted_vel: sorted_vel.iter().map(|v| v.truncate()).collect(),
            sorted_ext,
            sorted_state: state,
            sorted_accel: accel,
            ms: clock.ms,
            ..Default::default()
        };
    }
}
