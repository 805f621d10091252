//! Blocking read-back of a GPU buffer, for tests, exports and headless runs
//! (the frame's own statistics are read back without blocking: see
//! [`crate::solver_stats`]).

use crate::FluidError;

/// Copies `buffer` (COPY_SRC) to the CPU, waiting for the GPU.
pub fn read_buffer<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
) -> Result<Vec<T>, FluidError> {
    onde_gpu::read_buffer(device, queue, buffer).map_err(|e| FluidError::ReadBack(e.0))
}
