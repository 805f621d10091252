//! Instanced draws whose instance count lives on the GPU: a particle
//! renderer copies the fluid's living count (`onde_sph::Fluid::count_buffer`)
//! into its own indirect arguments each frame and draws that many, so it
//! never reads a slot past the living and never waits for a read-back.

use wgpu::util::DeviceExt;

/// `DrawIndirectArgs` for `vertices` per instance, the instance count
/// copied in each frame.
pub struct IndirectInstances {
    args: wgpu::Buffer,
}

impl IndirectInstances {
    /// Arguments for `vertices` vertices an instance, 0 instances until
    /// the first [`IndirectInstances::copy_count`].
    pub fn new(device: &wgpu::Device, label: &str, vertices: u32) -> Self {
        Self {
            args: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&[vertices, 0u32, 0, 0]),
                usage: wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
            }),
        }
    }

    /// Copies the `u32` count at byte `offset` of `count` into the
    /// instance count (record before the pass that draws).
    pub fn copy_count(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        count: &wgpu::Buffer,
        offset: u64,
    ) {
        encoder.copy_buffer_to_buffer(count, offset, &self.args, 4, 4);
    }

    /// Sets the instance count from the CPU instead.
    pub fn write_count(&self, queue: &wgpu::Queue, count: u32) {
        queue.write_buffer(&self.args, 4, bytemuck::bytes_of(&count));
    }

    /// Draws the instances.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.draw_indirect(&self.args, 0);
    }
}
