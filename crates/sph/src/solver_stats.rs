//! The DFSPH solver's statistics (iterations, errors, the largest speed),
//! read back from the GPU without stalling, as the stage timers are: a
//! frame's head of the solver buffer is copied when the read-back buffer is
//! free, and arrives a frame or two later.

use std::sync::{Arc, Mutex};

use crate::gpu_types::GpuSolverHead;

/// What the solves of one frame did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolverStats {
    /// Largest particle speed at the end of a sub-step (m/s).
    pub max_speed: f32,
    /// Sub-steps the frame took.
    pub substeps: u32,
    /// Iterations summed over the frame: [divergence, density].
    pub iterations: [u32; 2],
    /// Most iterations one sub-step took: [divergence, density].
    pub max_iterations: [u32; 2],
    /// Largest error a solve stopped at (fraction): [divergence, density].
    pub max_error: [f32; 2],
    /// The particles alive at the frame's end, and the totals.
    pub population: crate::Population,
}

impl SolverStats {
    pub(crate) fn from_head(head: &GpuSolverHead) -> Self {
        let f = head.frame;
        Self {
            max_speed: f32::from_bits(f.vmax),
            substeps: f.substeps,
            iterations: f.iterations,
            max_iterations: f.max_iterations,
            max_error: f.max_error,
            population: crate::Population {
                alive: head.population[0],
                emitted: head.population[2],
                removed: head.population[3],
            },
        }
    }
    /// Mean iterations per sub-step: [divergence, density].
    pub fn mean_iterations(&self) -> [f32; 2] {
        let n = self.substeps.max(1) as f32;
        self.iterations.map(|i| i as f32 / n)
    }
}

pub(crate) struct StatsReadback {
    readback: wgpu::Buffer,
    busy: Arc<Mutex<bool>>,
    latest: Arc<Mutex<Option<SolverStats>>>,
    copied: bool,
}

pub(crate) const HEAD_BYTES: u64 = size_of::<GpuSolverHead>() as u64;

impl StatsReadback {
    pub fn new(device: &wgpu::Device) -> Self {
        Self {
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("dfsph::stats readback"),
                size: HEAD_BYTES,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            busy: Arc::new(Mutex::new(false)),
            latest: Arc::new(Mutex::new(None)),
            copied: false,
        }
    }

    /// At the end of a frame: copies the head of `solver` if the read-back
    /// buffer is free.
    pub fn copy(&mut self, encoder: &mut wgpu::CommandEncoder, solver: &wgpu::Buffer) {
        if *self.busy.lock().unwrap() || self.copied {
            return;
        }
        encoder.copy_buffer_to_buffer(solver, 0, &self.readback, 0, HEAD_BYTES);
        *self.busy.lock().unwrap() = true;
        self.copied = true;
    }

    /// After submitting: starts mapping what was copied.
    pub fn fetch(&mut self) {
        if !self.copied {
            return;
        }
        self.copied = false;
        let (busy, latest, buffer) = (
            self.busy.clone(),
            self.latest.clone(),
            self.readback.clone(),
        );
        self.readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                if result.is_ok() {
                    if let Ok(view) = buffer.slice(..).get_mapped_range() {
                        let head: GpuSolverHead = bytemuck::pod_read_unaligned(&view);
                        *latest.lock().unwrap() = Some(SolverStats::from_head(&head));
                    }
                    buffer.unmap();
                }
                *busy.lock().unwrap() = false;
            });
    }

    pub fn latest(&self) -> Option<SolverStats> {
        *self.latest.lock().unwrap()
    }
}
