//! [`Fluid::relax`]: the starting lattice relaxed on the GPU (or the CPU
//! backend) before the first frame, on `crate::relaxation`'s schedule.

use super::Fluid;
use crate::relaxation::{relax_schedule, relax_setup};

impl Fluid {
    /// Moves the particles, at rest, to where they read ρ0: sub-steps of
    /// the running solver with no gravity, viscosity or pointer
    /// (`relax_setup`), the velocities and warm-start pressures cleared
    /// after each (WCSPH: every [`crate::WCSPH_COAST`]; `relax_schedule`), so
    /// only the position change remains. DFSPH's density solve is then a
    /// projection onto ρ ≤ ρ0, WCSPH's pressure force a damped descent on
    /// its elastic energy; free surfaces (ρ < ρ0) do not move. The time
    /// stays at zero and the next `step` starts from rest. The external
    /// forces are cleared (set them again after). Call it after
    /// `set_colliders`, so water beside a collider relaxes too.
    ///
    /// Unlike [`Fluid::step`], it records and submits its own command
    /// buffers (a few hundred sub-steps, in submissions of at most
    /// [`crate::MAX_SUBSTEPS`]): call it once after building, outside a
    /// frame's encoder.
    pub fn relax(&mut self) {
        if let Some(cpu) = &mut self.cpu {
            cpu.relax();
            self.upload_cpu();
            return;
        }
        let (count, coast) = relax_schedule(self.params.solver);
        if count == 0 || self.n == 0 {
            return;
        }
        let (mut sp, still) = relax_setup(&self.params, &self.derived, self.n, &self.colliders);
        // the unused slots stay out of the grid; no sink, no emitter yet
        sp.compact = self.flowing as u32;
        if !still.is_empty() {
            self.queue
                .write_buffer(&self.buffers.colliders, 0, bytemuck::cast_slice(&still));
        }
        self.queue
            .write_buffer(&self.buffers.params, 0, bytemuck::bytes_of(&sp));
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("sph::relax"),
            });
        encoder.clear_buffer(&self.buffers.ext_forces, 0, None);
        for s in 0..count {
            match &self.dfsph {
                // relaxed with no surface tension (relax_setup)
                Some(d) => self.encode_dfsph_substep(&mut encoder, d, 0, false, false),
                None => self.encode_substep(&mut encoder, 0, false),
            }
            if (s + 1) % coast == 0 || s + 1 == count {
                encoder.clear_buffer(&self.buffers.velocities, 0, None);
                if self.dfsph.is_some() {
                    encoder.clear_buffer(&self.buffers.warm, 0, None);
                }
            }
        }
        self.queue.submit([encoder.finish()]);
        // every sub-step read slot 0; the next frame's go after it
        self.slot_cursor = 1;
        self.last_offset = 0;
        self.grid_ready = true;
    }
}
