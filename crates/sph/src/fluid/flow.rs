//! Water that comes and goes, on the GPU: the emitters' points of a frame
//! in one buffer, `dfsph::emit`'s pipeline, the sinks after the colliders,
//! and the living count that `sph::ranges` keeps at the tail of
//! `cell_start` (read by every pass, by the renderers' indirect draws and
//! by the statistics' read-back).

use glam::Vec4;

use super::Fluid;
use crate::flow::{Candidate, validate_flow};
use crate::shaders::{self, compute_pipeline};
use crate::{Aabb, Emitter, FluidError, Population};
use onde_gpu::bindings;

/// Binding of the candidates in `dfsph::emit`'s group 1.
const CANDIDATES: u32 = 16;
use crate::flow::FRAME_POINTS;

/// `dfsph::emit` and the frame's points.
pub(crate) struct EmitPass {
    pub pipeline: wgpu::ComputePipeline,
    pub group: wgpu::BindGroup,
    pub candidates: wgpu::Buffer,
}

impl EmitPass {
    pub fn new(device: &wgpu::Device, main: &wgpu::BindGroupLayout) -> Self {
        let entry = bindings::storage(CANDIDATES, true);
        let layout = bindings::layout(device, "dfsph::emit", &[entry]);
        let candidates = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("dfsph::candidates"),
            size: (FRAME_POINTS * 32) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("dfsph::emit"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: CANDIDATES,
                resource: candidates.as_entire_binding(),
            }],
        });
        let pipeline_layout = bindings::pipeline_layout(device, "dfsph::emit", &[main, &layout]);
        Self {
            pipeline: compute_pipeline(device, &pipeline_layout, &shaders::DF_EMIT),
            group,
            candidates,
        }
    }
}

/// The frame's points as the candidate buffer holds them: pairs of
/// (position, velocity).
pub(crate) fn candidate_words(points: &[Candidate]) -> Vec<Vec4> {
    points
        .iter()
        .flat_map(|c| [c.position.extend(0.0), c.velocity.extend(0.0)])
        .collect()
}

impl Fluid {
    /// The most particles the fluid holds ([`crate::FluidParams::max_particles`],
    /// or as many as it started with).
    pub fn capacity(&self) -> usize {
        self.n as usize
    }

    /// Whether the fluid flows: particles may come and go (emitters, sinks,
    /// open faces, or room to grow). Its particles are then kept in the
    /// grid's order, the living first, and move between slots every
    /// sub-step; a fluid that does not flow keeps each in its input slot.
    pub fn flows(&self) -> bool {
        self.flowing
    }

    /// Replaces the emitters ([`Emitter`]); one already running keeps its
    /// schedule. Checked against the parameters (position inside the
    /// container, radius, direction, speed, times), nothing changed on an
    /// error. DFSPH only.
    pub fn set_emitters(&mut self, emitters: &[Emitter]) -> Result<(), FluidError> {
        validate_flow(emitters, &self.sinks, &self.params)?;
        if let Some(cpu) = &mut self.cpu {
            cpu.set_emitters(emitters)?;
        }
        self.runs.set(emitters, self.params.particle_spacing);
        self.start_flowing();
        Ok(())
    }

    /// The emitters in use.
    pub fn emitters(&self) -> Vec<Emitter> {
        self.runs.emitters()
    }

    /// Replaces the sinks: boxes that remove every particle entering them.
    /// At most [`crate::MAX_SINKS`], and with the colliders at most
    /// [`crate::MAX_COLLIDERS`].
    pub fn set_sinks(&mut self, sinks: &[Aabb]) -> Result<(), FluidError> {
        validate_flow(&self.runs.emitters(), sinks, &self.params)?;
        crate::validate::validate_collider_room(self.colliders.len(), sinks.len())?;
        if let Some(cpu) = &mut self.cpu {
            cpu.set_sinks(sinks)?;
        }
        self.sinks = sinks.to_vec();
        self.start_flowing();
        Ok(())
    }

    /// The sinks in use.
    pub fn sinks(&self) -> &[Aabb] {
        &self.sinks
    }

    /// From the first emitter or sink on, the fluid flows for good
    /// ([`Fluid::flows`]).
    fn start_flowing(&mut self) {
        if self.flowing || (self.runs.is_empty() && self.sinks.is_empty()) {
            return;
        }
        self.flowing = true;
        self.sort
            .prepare(&self.queue, self.n, self.derived.key_bits(true));
    }

    /// The living count and the totals, as of a recent frame (read back
    /// without stalling on the GPU, exact on the CPU backend); before the
    /// first read-back, the count the fluid was made with.
    pub fn population(&self) -> Population {
        if let Some(cpu) = &self.cpu {
            return cpu.population();
        }
        self.dfsph
            .as_ref()
            .and_then(|d| d.stats.latest())
            .map_or(self.initial_population, |s| s.population)
    }

    /// Blocking read-back of the population after the last submitted frame
    /// (tests; frames use [`Fluid::population`]).
    pub fn read_population(&self) -> Result<Population, FluidError> {
        if let Some(cpu) = &self.cpu {
            return Ok(cpu.population());
        }
        let words: Vec<u32> = self.read(&self.buffers.cell_start)?;
        let nc = self.derived.num_cells() as usize;
        Ok(Population {
            alive: words[nc],
            emitted: words[nc + 2],
            removed: words[nc + 3],
        })
    }

    /// Where the living count lies: a `u32` at this byte offset of this
    /// buffer, valid for the particle buffers after the frame's last
    /// sub-step. A renderer copies it into its indirect draw's instance
    /// count (`DrawIndirectArgs::instance_count`, 4 bytes in) so it draws
    /// the living particles only, with no read-back.
    pub fn count_buffer(&self) -> (&wgpu::Buffer, u64) {
        self.buffers.count_at(&self.derived)
    }
}
