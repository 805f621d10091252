//! GPU time per stage from timestamp queries, read back without stalling:
//! the first sub-step of a frame is timed, its results arrive a frame or
//! two later.

use std::sync::{Arc, Mutex};

use crate::fluid::STAGES;

const QUERIES: u32 = 2 * STAGES.len() as u32;

pub(crate) struct StageTimer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
    /// Set while `readback` is mapped or being mapped.
    busy: Arc<Mutex<bool>>,
    latest: Arc<Mutex<Option<[f32; STAGES.len()]>>>,
    copied: bool,
}

impl StageTimer {
    pub(crate) fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Self> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let size = 8 * QUERIES as u64;
        Some(Self {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("sph::timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: QUERIES,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sph::timestamps_resolve"),
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sph::timestamps_readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            period_ns: queue.get_timestamp_period(),
            busy: Arc::new(Mutex::new(false)),
            latest: Arc::new(Mutex::new(None)),
            copied: false,
        })
    }

    /// Timestamp writes around stage `index`, when this frame is timed.
    pub(crate) fn writes(&self, index: usize) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(2 * index as u32),
            end_of_pass_write_index: Some(2 * index as u32 + 1),
        }
    }

    /// Whether the readback buffer is free for this frame's results.
    pub(crate) fn can_time(&self) -> bool {
        !*self.busy.lock().unwrap()
    }

    /// After the timed stages: resolve and copy for reading.
    pub(crate) fn finish(&mut self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..QUERIES, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, self.resolve.size());
        *self.busy.lock().unwrap() = true;
        self.copied = true;
    }

    /// Starts mapping the copied results; call after submitting the frame.
    pub(crate) fn fetch(&mut self) {
        if !self.copied {
            return;
        }
        self.copied = false;
        let (busy, latest, buffer, period) = (
            self.busy.clone(),
            self.latest.clone(),
            self.readback.clone(),
            self.period_ns,
        );
        self.readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                if result.is_ok() {
                    if let Ok(view) = buffer.slice(..).get_mapped_range() {
                        let ticks: &[u64] = bytemuck::cast_slice(&view);
                        let mut ms = [0.0f32; STAGES.len()];
                        for (i, m) in ms.iter_mut().enumerate() {
                            let d = ticks[2 * i + 1].saturating_sub(ticks[2 * i]);
                            *m = d as f32 * period * 1e-6;
                        }
                        *latest.lock().unwrap() = Some(ms);
                    }
                    buffer.unmap();
                }
                *busy.lock().unwrap() = false;
            });
    }

    pub(crate) fn latest(&self) -> Option<[f32; STAGES.len()]> {
        *self.latest.lock().unwrap()
    }
}
