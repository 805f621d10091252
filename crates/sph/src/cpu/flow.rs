//! The twins of the flow's GPU work: `dfsph::emit` (points kept where they
//! are free, appended after the living in the points' order) and
//! `sph::hash`'s retiring of the particles that left, with the population
//! `sph::ranges` keeps.

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use super::CpuFluid;
use super::grid::{Grid, cell_key, cell_of, v3};
use super::walls::collider_surface;
use crate::flow::{Candidate, EMIT_CLEARANCE, validate_flow};
use crate::gpu_types::{GpuCollider, SimParams};
use crate::{Aabb, Emitter, FluidError, Population};

/// `sph::hash` on a fluid that flows: particles outside the container or
/// inside one of the `sinks` (on the GPU, the boxes after the
/// `num_colliders` solids) take key `num_cells`.
pub fn hash_flowing(sp: &SimParams, sinks: &[GpuCollider], pos: &[Vec4]) -> Vec<u32> {
    let nc: u32 = sp.grid_dims.iter().product();
    pos.par_iter()
        .map(|p| {
            let p = p.truncate();
            let outside = p.cmplt(v3(sp.box_min)).any() || p.cmpgt(v3(sp.box_max)).any();
            let sunk = sinks
                .iter()
                .any(|s| (p - v3(s.center)).abs().cmple(v3(s.half_extents)).all());
            if outside || sunk {
                nc
            } else {
                cell_key(sp, cell_of(sp, p))
            }
        })
        .collect()
}

/// `dfsph::emit`'s test: inside the container, half a spacing clear of the
/// solids, no particle of the last sub-step's grid closer than
/// [`EMIT_CLEARANCE`] spacings.
pub fn is_free(grid: &Grid, colliders: &[GpuCollider], p: Vec3) -> bool {
    let sp = grid.sp;
    if p.cmplt(v3(sp.box_min)).any() || p.cmpgt(v3(sp.box_max)).any() {
        return false;
    }
    if colliders
        .iter()
        .any(|c| collider_surface(sp, c, p).0 < 0.5 * sp.spacing)
    {
        return false;
    }
    let clear = EMIT_CLEARANCE * sp.spacing;
    let mut free = true;
    grid.for_neighbours(p, |j| {
        if (grid.pos[j].truncate() - p).length_squared() < clear * clear {
            free = false;
        }
    });
    free
}

impl CpuFluid {
    /// As [`crate::Fluid::set_emitters`].
    pub fn set_emitters(&mut self, emitters: &[Emitter]) -> Result<(), FluidError> {
        validate_flow(emitters, &self.sinks, &self.params)?;
        self.runs.set(emitters, self.params.particle_spacing);
        self.flowing |= !emitters.is_empty();
        Ok(())
    }

    /// The emitters in use.
    pub fn emitters(&self) -> Vec<Emitter> {
        self.runs.emitters()
    }

    /// As [`crate::Fluid::set_sinks`].
    pub fn set_sinks(&mut self, sinks: &[Aabb]) -> Result<(), FluidError> {
        validate_flow(&self.runs.emitters(), sinks, &self.params)?;
        crate::validate::validate_collider_room(self.colliders.len(), sinks.len())?;
        self.sinks = sinks.to_vec();
        self.flowing |= !sinks.is_empty();
        Ok(())
    }

    /// As [`crate::Fluid::population`] (exact).
    pub fn population(&self) -> Population {
        self.population
    }

    /// As [`crate::Fluid::capacity`].
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// As [`crate::Fluid::flows`].
    pub fn flows(&self) -> bool {
        self.flowing
    }

    /// `dfsph::emit`'s twin: the points free in the last sub-step's grid
    /// join after the living, in order, as long as there is room.
    pub(super) fn emit(&mut self, sp: &SimParams, colliders: &[GpuCollider], points: &[Candidate]) {
        if points.is_empty() || self.stages.cell_start.is_empty() {
            return;
        }
        let grid = Grid {
            sp,
            start: &self.stages.cell_start,
            pos: &self.pos,
        };
        let free: Vec<bool> = points
            .par_iter()
            .map(|c| is_free(&grid, colliders, c.position))
            .collect();
        let room = self.capacity.saturating_sub(self.pos.len());
        let kept: Vec<&Candidate> = points
            .iter()
            .zip(free)
            .filter_map(|(c, f)| f.then_some(c))
            .take(room)
            .collect();
        for c in &kept {
            self.pos.push(c.position.extend(sp.rest_density));
            self.vel.push(c.velocity.extend(0.0));
            self.ext.push(Vec3::ZERO);
            self.warm.push([0.0; 2]);
        }
        self.population.emitted += kept.len() as u32;
        self.population.alive += kept.len() as u32;
    }

    /// After a flowing sub-step's sort: the particles that left are
    /// counted out (the arrays are rebuilt from the living, in order).
    pub(super) fn count_removed(&mut self, before: usize, alive: usize) {
        let gone = (before - alive) as u32;
        self.population.removed += gone;
        self.population.alive -= gone;
    }
}
