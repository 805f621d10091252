//! A [`Fluid`] whose sub-steps run on the CPU backend ([`Sim::Cpu`]): the
//! [`CpuFluid`] steps, and what the renderers read (positions, velocities,
//! the diffuse particles) is written into the same GPU buffers once a
//! frame, so drawing, picking and read-backs see one fluid either way.

use glam::Vec4;

use super::{DebugState, Fluid};
use crate::cpu::CpuFluid;
use crate::gpu_types::GpuSolverHead;

impl Fluid {
    /// Uploads the CPU backend's particles (and foam ring) into the
    /// buffers the renderers draw from.
    pub(super) fn upload_cpu(&self) {
        let Some(cpu) = &self.cpu else { return };
        let (pos, vel) = cpu.raw();
        let q = &self.queue;
        q.write_buffer(&self.buffers.positions, 0, bytes(pos));
        q.write_buffer(&self.buffers.velocities, 0, bytes(vel));
        // the living count where the renderers' indirect draws read it
        let pop = cpu.population();
        let (cells, at) = self.buffers.count_at(&self.derived);
        q.write_buffer(
            cells,
            at,
            bytemuck::cast_slice(&[pop.alive, 0, pop.emitted, pop.removed]),
        );
        if let (Some(gpu), Some((pos, vel, head))) = (&self.foam, cpu.foam_slots()) {
            q.write_buffer(&gpu.positions, 0, bytes(pos));
            q.write_buffer(&gpu.velocities, 0, bytes(vel));
            q.write_buffer(&gpu.head, 0, bytemuck::bytes_of(&head));
        }
    }
}

fn bytes(v: &[Vec4]) -> &[u8] {
    bytemuck::cast_slice(v)
}

/// The CPU backend's last sub-step in the read-back's shape.
pub(super) fn debug_state(cpu: &CpuFluid) -> DebugState {
    let s = &cpu.stages;
    let v4 = |v: glam::Vec3| v.extend(0.0).to_array();
    let mut head = GpuSolverHead::default();
    for (ctl, r) in head.ctl.iter_mut().zip(&s.solves) {
        ctl.iterations = r.iterations;
        ctl.error = r.error;
    }
    DebugState {
        keys: s.keys.clone(),
        order: s.order.clone(),
        cell_start: s.cell_start.clone(),
        sorted_state: s.sorted_state.clone(),
        sorted_accel: s.sorted_accel.iter().map(|&a| v4(a)).collect(),
        neighbours: s.neighbours(),
        sorted_solver: s.sorted_solver.clone(),
        sorted_pos: s.sorted_pos.iter().map(|p| p.to_array()).collect(),
        sorted_vel: s.sorted_vel.iter().map(|&v| v4(v)).collect(),
        solver_head: head,
        sort_dims: crate::sort::dims_words(s.slots),
    }
}
