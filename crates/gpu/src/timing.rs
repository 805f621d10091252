//! GPU time per pass from timestamp queries, read back without stalling:
//! a frame's passes are timed when the read-back buffer is free, and their
//! times arrive a frame or two later. The fluid times its stages with it,
//! the water renderer its prepasses, the engine its main render pass.

use std::sync::{Arc, Mutex};

/// Timestamp queries around up to `passes` passes, resolved and read back
/// without blocking.
pub struct PassTimer {
    passes: u32,
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
    /// Set while `readback` is mapped or being mapped.
    busy: Arc<Mutex<bool>>,
    latest: Arc<Mutex<Option<Vec<f32>>>>,
    copied: bool,
}

impl PassTimer {
    /// `None` where the device has no timestamp queries.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        passes: usize,
        label: &str,
    ) -> Option<Self> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) || passes == 0 {
            return None;
        }
        let passes = passes as u32;
        let size = 16 * passes as u64;
        let buffer = |suffix: &str, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("{label} {suffix}")),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Self {
            passes,
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some(label),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * passes,
            }),
            resolve: buffer(
                "resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            period_ns: queue.get_timestamp_period(),
            busy: Arc::new(Mutex::new(false)),
            latest: Arc::new(Mutex::new(None)),
            copied: false,
        })
    }

    /// Timestamp writes around compute pass `index`.
    pub fn compute_writes(&self, index: usize) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(2 * index as u32),
            end_of_pass_write_index: Some(2 * index as u32 + 1),
        }
    }

    /// Timestamp writes around render pass `index`.
    pub fn render_writes(&self, index: usize) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(2 * index as u32),
            end_of_pass_write_index: Some(2 * index as u32 + 1),
        }
    }

    /// Whether this frame can be timed (the read-back buffer is free).
    pub fn can_time(&self) -> bool {
        !*self.busy.lock().unwrap()
    }

    /// After the timed passes: resolve and copy for reading.
    pub fn finish(&mut self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..2 * self.passes, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, self.resolve.size());
        *self.busy.lock().unwrap() = true;
        self.copied = true;
    }

    /// Starts mapping the copied results; call after submitting the frame.
    pub fn fetch(&mut self) {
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
                        let ms = ticks
                            .chunks_exact(2)
                            .map(|t| t[1].saturating_sub(t[0]) as f32 * period * 1e-6)
                            .collect();
                        *latest.lock().unwrap() = Some(ms);
                    }
                    buffer.unmap();
                }
                *busy.lock().unwrap() = false;
            });
    }

    /// Milliseconds per pass of a recent timed frame.
    pub fn latest(&self) -> Option<Vec<f32>> {
        self.latest.lock().unwrap().clone()
    }
}
