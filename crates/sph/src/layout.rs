//! The layout every sph and dfsph pass shares (group 0: `shaders/sph/common.wgsl`,
//! extended by `shaders/dfsph/common.wgsl`): where the sub-step's parameter
//! block, the buffers and the colliders are bound, and the entries that say so.

use onde_gpu::bindings::{slot, uniform};

use crate::MAX_COLLIDERS;
use crate::gpu_types::{GpuCollider, SimParams};

/// Buffers bound at 1..=14 by the sph and dfsph passes
/// (`shaders/sph/common.wgsl`, `shaders/dfsph/common.wgsl`): storage but for
/// the colliders, a uniform array.
pub(crate) const BUFFER_BINDINGS: u32 = 14;
/// The colliders' binding: a uniform, which keeps the storage buffers of the
/// solver's control passes (the buffers, `steer` and their own) at 15,
/// within OpenGL's 16.
pub(crate) const COLLIDERS_BINDING: u32 = 11;
/// Where every kernel also finds its sub-step's parameter block, as
/// read-only storage (`steer` in `shaders/sph/common.wgsl`).
pub(crate) const STEER_BINDING: u32 = BUFFER_BINDINGS + 1;
/// Storage buffers a solver control pass sees: the buffers but the
/// colliders, `steer`, and its indirect arguments.
pub(crate) const STORAGE_PER_STAGE: u64 = BUFFER_BINDINGS as u64 - 1 + 1 + 1;

/// The colliders' uniform array (`MAX_COLLIDERS` in `shaders/sph/common.wgsl`).
pub(crate) const COLLIDERS_BYTES: u64 = (size_of::<GpuCollider>() * MAX_COLLIDERS) as u64;

/// The colliders' layout entry, shared by every pass that reads them.
pub(crate) fn colliders_entry() -> wgpu::BindGroupLayoutEntry {
    uniform(
        COLLIDERS_BINDING,
        wgpu::ShaderStages::COMPUTE,
        false,
        COLLIDERS_BYTES,
    )
}

/// The sub-step's parameter block bound again as read-only storage at a
/// dynamic offset (`steer` in `shaders/sph/common.wgsl`): kernels read the
/// values that steer their control flow from it, not from the uniform.
pub(crate) fn steer(binding: u32, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: true,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

/// The sub-step's parameter block, bound twice at the same slot of
/// `buffer`: the uniform at binding 0 and `steer` at `STEER_BINDING` (see
/// [`steer`]). Layout entries, in that order.
pub(crate) fn sim_params_entries() -> [wgpu::BindGroupLayoutEntry; 2] {
    let size = size_of::<SimParams>() as u64;
    [
        uniform(0, wgpu::ShaderStages::COMPUTE, true, size),
        steer(STEER_BINDING, size),
    ]
}

/// The bind group entries of [`sim_params_entries`], both on `buffer`.
pub(crate) fn sim_params_resources(buffer: &wgpu::Buffer) -> [wgpu::BindGroupEntry<'_>; 2] {
    let size = size_of::<SimParams>() as u64;
    let [a, b] = sim_params_entries().map(|e| e.binding);
    [
        wgpu::BindGroupEntry {
            binding: a,
            resource: slot(buffer, size),
        },
        wgpu::BindGroupEntry {
            binding: b,
            resource: slot(buffer, size),
        },
    ]
}

/// The dynamic offsets of a group with [`sim_params_entries`] (its only
/// dynamic bindings): one sub-step's slot, for both.
pub(crate) fn sim_params_offsets(offset: u32) -> [u32; 2] {
    [offset, offset]
}

/// The simulation's parameter blocks: bound as a uniform and, for
/// [`steer`], as read-only storage.
pub(crate) fn params_buffer(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}
