//! Blocking read-back of a GPU buffer, for tests, exports and headless runs
//! (a frame's own statistics are read back without blocking).

/// Why a read-back failed: the device was lost, or mapping failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadBackError(pub String);

impl std::fmt::Display for ReadBackError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "GPU read-back failed: {}", self.0)
    }
}

impl std::error::Error for ReadBackError {}

fn failed(e: impl std::fmt::Display) -> ReadBackError {
    ReadBackError(e.to_string())
}

/// Copies `buffer` (COPY_SRC) to the CPU, waiting for the GPU.
pub fn read_buffer<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
) -> Result<Vec<T>, ReadBackError> {
    let size = buffer.size();
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("read-back"),
    });
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(failed)?;
    rx.recv().map_err(failed)?.map_err(failed)?;
    let data = {
        let view = staging.slice(..).get_mapped_range().map_err(failed)?;
        bytemuck::cast_slice(&view).to_vec()
    };
    staging.unmap();
    Ok(data)
}

/// Maps `buffer` (a copy submitted, rows `padded_row` bytes apart), waits,
/// and returns the first `row_bytes` of each row.
pub fn read_rows(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    padded_row: u32,
    row_bytes: u32,
) -> Result<Vec<u8>, ReadBackError> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(failed)?;
    rx.recv().map_err(failed)?.map_err(failed)?;
    let mut out = Vec::new();
    {
        let data = slice.get_mapped_range().map_err(failed)?;
        for row in data.chunks_exact(padded_row as usize) {
            out.extend_from_slice(&row[..row_bytes as usize]);
        }
    }
    buffer.unmap();
    Ok(out)
}

/// Copies `texture` (COPY_SRC; mip 0, one layer, `texel` bytes per texel)
/// out and returns its bytes row by row, without padding; waits for the GPU.
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    texel: u32,
) -> Result<Vec<u8>, ReadBackError> {
    let (w, h) = (texture.width(), texture.height());
    let row = (w * texel).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("texture read-back"),
        size: row as u64 * h as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    read_rows(device, &buffer, row, w * texel)
}
