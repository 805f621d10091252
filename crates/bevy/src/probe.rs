//! The particles' densities read back without a stall: a copy of the
//! positions (w: density) into a mappable buffer, mapped after the frame's
//! submission and read once the map lands, a frame or more later.

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

use bevy::math::Vec3;

const IDLE: u8 = 0;
const COPIED: u8 = 1;
const MAPPING: u8 = 2;
const READY: u8 = 3;
const FAILED: u8 = 4;

/// What one read-back found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DensityReport {
    /// Mean max(ρ − ρ0, 0)/ρ0 over the particles, as Onde's headless
    /// summary (`onde_sph::export::Summary`) counts it: a free surface's
    /// deficit is not negative compression.
    pub mean_compression: f32,
    /// Largest max(ρ − ρ0, 0)/ρ0 of one particle.
    pub max_compression: f32,
    /// Mean position (m).
    pub center_of_mass: Vec3,
}

#[derive(Default)]
pub struct DensityProbe {
    buffer: Option<wgpu::Buffer>,
    state: Arc<AtomicU8>,
    count: u32,
    pub latest: Option<DensityReport>,
}

impl DensityProbe {
    /// After the fluid's frame is recorded: copies its positions, unless a
    /// read-back is still under way.
    pub fn record(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        positions: &wgpu::Buffer,
        count: u32,
    ) {
        if self.state.load(Ordering::Acquire) != IDLE || count == 0 {
            return;
        }
        let bytes = count as u64 * 16;
        if self.buffer.as_ref().is_none_or(|b| b.size() != bytes) {
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("onde_bevy::density probe"),
                size: bytes,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }));
        }
        let Some(buffer) = &self.buffer else { return };
        encoder.copy_buffer_to_buffer(positions, 0, buffer, 0, bytes);
        self.count = count;
        self.state.store(COPIED, Ordering::Release);
    }

    /// After the submission that holds the copy: starts the map.
    pub fn after_submit(&mut self) {
        if self.state.load(Ordering::Acquire) != COPIED {
            return;
        }
        let Some(buffer) = &self.buffer else { return };
        self.state.store(MAPPING, Ordering::Release);
        let state = self.state.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            state.store(if r.is_ok() { READY } else { FAILED }, Ordering::Release);
        });
    }

    /// Reads a landed map, if one has.
    pub fn collect(&mut self, rest_density: f32) {
        match self.state.load(Ordering::Acquire) {
            READY => {}
            FAILED => {
                self.state.store(IDLE, Ordering::Release);
                return;
            }
            _ => return,
        }
        let Some(buffer) = &self.buffer else { return };
        if let Ok(view) = buffer.slice(..).get_mapped_range() {
            let p: &[[f32; 4]] = bytemuck::cast_slice(&view);
            self.latest = Some(report(p, rest_density));
        }
        buffer.unmap();
        self.state.store(IDLE, Ordering::Release);
    }

    /// Forgets the buffer (a new fluid, or none).
    pub fn reset(&mut self) {
        if let Some(b) = self.buffer.take()
            && self.state.load(Ordering::Acquire) == READY
        {
            b.unmap();
        }
        self.state = Arc::default();
        self.latest = None;
    }
}

/// Mean and largest compression (clamped at 0), and the centre of mass, of positions
/// with their density in w.
pub fn report(p: &[[f32; 4]], rest_density: f32) -> DensityReport {
    if p.is_empty() {
        return DensityReport::default();
    }
    let (mut sum, mut max, mut com) = (0.0f64, 0.0f32, [0.0f64; 3]);
    for q in p {
        let c = (q[3] / rest_density - 1.0).max(0.0);
        sum += c as f64;
        max = max.max(c);
        for k in 0..3 {
            com[k] += q[k] as f64;
        }
    }
    let n = p.len() as f64;
    DensityReport {
        mean_compression: (sum / n) as f32,
        max_compression: max,
        center_of_mass: Vec3::new(
            (com[0] / n) as f32,
            (com[1] / n) as f32,
            (com[2] / n) as f32,
        ),
    }
}
