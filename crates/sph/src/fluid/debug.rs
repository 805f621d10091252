//! Blocking read-backs of the fluid's state: the particles, and the
//! internal buffers the tests compare with the CPU twin stage by stage.

use glam::Vec3;

use super::Fluid;
use crate::gpu_types::{GpuSolverHead, MAX_NEIGHBOURS};
use crate::readback::read_buffer;
use crate::solver_stats::HEAD_BYTES;
use crate::{BodyForces, DiffuseParticle, FluidError, ParticleState};

/// Internal buffers of the last sub-step, read back for tests.
#[derive(Clone, Debug, Default)]
pub struct DebugState {
    /// Cell keys in sorted order.
    pub keys: Vec<u32>,
    /// The particle (input index) in each sorted slot.
    pub order: Vec<u32>,
    /// First sorted slot with key >= c, for every cell c and one past.
    pub cell_start: Vec<u32>,
    /// (density, pressure) per sorted slot.
    pub sorted_state: Vec<[f32; 2]>,
    /// Acceleration per sorted slot (DFSPH: the non-pressure part).
    pub sorted_accel: Vec<[f32; 4]>,
    /// DFSPH: neighbour counts then lists (see `shaders/dfsph/common.wgsl`).
    pub neighbours: Vec<u32>,
    /// DFSPH: alpha, source, kappa sums (divergence, density) per sorted slot.
    pub sorted_solver: Vec<[f32; 4]>,
    /// Positions per sorted slot, as the sub-step's passes saw them.
    pub sorted_pos: Vec<[f32; 4]>,
    /// Velocities per sorted slot: DFSPH's after the last solve, WCSPH's at
    /// the sub-step's start.
    pub sorted_vel: Vec<[f32; 4]>,
    /// DFSPH: the solver's frame statistics and control blocks.
    pub solver_head: GpuSolverHead,
    /// The slots the last grid took and the sort's length, as
    /// `sort::dims_words`: the capacity for a fluid that does not
    /// flow, the living and the just emitted for one that does (the CPU
    /// backend's arrays hold those only).
    pub sort_dims: [u32; 8],
}

impl Fluid {
    /// Blocking read-back of every living particle: in input order, or,
    /// for a fluid that flows ([`Fluid::flows`]), in the grid's order.
    pub fn read_particles(&self) -> Result<Vec<ParticleState>, FluidError> {
        if let Some(cpu) = &self.cpu {
            return Ok(cpu.particles());
        }
        let alive = self.read_population()?.alive as usize;
        let mut pos: Vec<[f32; 4]> = self.read(&self.buffers.positions)?;
        let mut vel: Vec<[f32; 4]> = self.read(&self.buffers.velocities)?;
        pos.truncate(alive);
        vel.truncate(alive);
        Ok(pos
            .iter()
            .zip(&vel)
            .map(|(p, v)| ParticleState {
                position: Vec3::new(p[0], p[1], p[2]),
                velocity: Vec3::new(v[0], v[1], v[2]),
                density: p[3],
                pressure: v[3],
            })
            .collect())
    }

    /// Blocking read-back of the internal buffers (tests compare them with
    /// the CPU twin stage by stage).
    pub fn read_debug(&self) -> Result<DebugState, FluidError> {
        if let Some(cpu) = &self.cpu {
            return Ok(super::on_cpu::debug_state(cpu));
        }
        let b = &self.buffers;
        let head: Vec<u8> = self.read(&b.solver)?;
        // a flowing fluid's grid took only its living and just emitted
        // slots: past the living, its keys and order are stale (the CPU
        // backend's arrays end there)
        let alive = match self.flowing {
            true => self.read_population()?.alive as usize,
            false => usize::MAX,
        };
        let living = |mut v: Vec<u32>| {
            v.truncate(alive);
            v
        };
        Ok(DebugState {
            keys: living(self.read(&b.keys)?),
            order: living(self.read(&b.order)?),
            cell_start: {
                let mut v: Vec<u32> = self.read(&b.cell_start)?;
                v.truncate(self.derived.num_cells() as usize + 1);
                v
            },
            sorted_state: self.read(&b.sorted_state)?,
            sorted_accel: self.read(&b.sorted_accel)?,
            neighbours: self.read_lists()?,
            sorted_solver: self.read(&b.sorted_solver)?,
            sorted_pos: self.read(&b.sorted_pos)?,
            sorted_vel: self.read(&b.sorted_vel)?,
            solver_head: bytemuck::pod_read_unaligned(&head[..HEAD_BYTES as usize]),
            sort_dims: {
                let words: Vec<u32> = self.read(&b.args)?;
                let at = (super::buffers::SORT_DIMS_AT / 4) as usize;
                std::array::from_fn(|k| words[at + k])
            },
        })
    }

    /// Blocking read-back of the impulses the last frame gave the bodies
    /// (tests; the frame's own come through [`Fluid::body_forces`]).
    pub fn read_body_forces(&self) -> Result<BodyForces, FluidError> {
        if let Some(cpu) = &self.cpu {
            return Ok(cpu.body_forces().unwrap_or_default());
        }
        let pairs: Vec<[f32; 4]> = self.read(&self.bodies.impulses)?;
        let n = crate::validate::num_bodies(&self.colliders);
        Ok(BodyForces::from_gpu(&pairs[..2 * n], 0.0, self.time))
    }

    /// Blocking read-back of the diffuse particles' ring, slot by slot, and
    /// how many were ever born; `None` with foam off.
    pub fn read_foam(&self) -> Result<Option<(Vec<DiffuseParticle>, u32)>, FluidError> {
        if let Some(cpu) = &self.cpu {
            return Ok(cpu.foam());
        }
        let Some(f) = &self.foam else {
            return Ok(None);
        };
        let pos: Vec<[f32; 4]> = self.read(&f.positions)?;
        let vel: Vec<[f32; 4]> = self.read(&f.velocities)?;
        let head: Vec<u32> = self.read(&f.head)?;
        let slots = pos
            .iter()
            .zip(&vel)
            .map(|(p, v)| DiffuseParticle::from_gpu(*p, *v))
            .collect();
        Ok(Some((slots, head[0])))
    }

    /// DFSPH's neighbour lists, from their texture (none for WCSPH).
    fn read_lists(&self) -> Result<Vec<u32>, FluidError> {
        let Some(d) = &self.dfsph else {
            return Ok(Vec::new());
        };
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dfsph::lists readback"),
            size: d.gather.lists_bytes(),
            usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&Default::default());
        d.gather.copy_lists(&mut encoder, &buffer);
        self.queue.submit([encoder.finish()]);
        let mut lists: Vec<u32> = self.read(&buffer)?;
        lists.truncate(self.n as usize * (1 + MAX_NEIGHBOURS as usize));
        Ok(lists)
    }

    pub(super) fn read<T: bytemuck::Pod>(
        &self,
        buffer: &wgpu::Buffer,
    ) -> Result<Vec<T>, FluidError> {
        read_buffer(&self.device, &self.queue, buffer)
    }
}
