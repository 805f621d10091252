//! A general GPU key–value radix sort: stable, any length, only the key
//! bits in use. Reduce-then-scan with 4-bit digits: per pass, `sort::count`
//! builds a histogram per tile of 1024, `sort::scan` turns the histograms into
//! output offsets, `sort::scatter` writes each pair to its slot. Nothing
//! depends on the subgroup size or on workgroups waiting for each other.
//! The length is read from a small buffer ([`RadixSort::dims`], or the
//! caller's, [`RadixSort::bind_with_dims`]) that [`RadixSort::prepare`] or
//! a GPU pass writes, so a GPU pass can sort fewer pairs without a
//! read-back; count and scatter dispatch indirectly from it.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use crate::gpu_types::SortParams;
use crate::shaders::{self, compute_pipeline};
use onde_gpu::bindings::{self, storage};

const TILE: u32 = 1024;
const RADIX: u32 = 16;
const DIGIT_BITS: u32 = 4;
const MAX_PASSES: u32 = 8;
const SLOT: u64 = 256; // uniform dynamic-offset alignment guaranteed everywhere
/// Bytes of `SortDims` (`shaders/sort/common.wgsl`); its dispatch at 16.
pub const DIMS_BYTES: u64 = 32;
const DIMS_GROUPS_AT: u64 = 16;

/// The most pairs one sort takes: one tile per workgroup, and the dispatch
/// limit of 65535 workgroups.
pub const MAX_LEN: u32 = TILE * 65535;

/// Sort pipelines and scratch space for up to `capacity` pairs.
pub struct RadixSort {
    capacity: u32,
    layout: wgpu::BindGroupLayout,
    count: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    scatter: wgpu::ComputePipeline,
    params: wgpu::Buffer,
    counts: wgpu::Buffer,
    dims: wgpu::Buffer,
    keys_alt: wgpu::Buffer,
    vals_alt: wgpu::Buffer,
    n: u32,
    passes: u32,
}

/// Bind groups sorting one pair of caller buffers in place.
pub struct SortBinding {
    keys: wgpu::Buffer,
    vals: wgpu::Buffer,
    dims: wgpu::Buffer,
    dims_at: u64,
    forward: wgpu::BindGroup,
    backward: wgpu::BindGroup,
}

impl RadixSort {
    /// `capacity` must be at most [`MAX_LEN`] and fit the device's buffers.
    pub fn new(device: &wgpu::Device, capacity: u32) -> Self {
        let capacity = capacity.clamp(1, MAX_LEN);
        let layout = bindings::layout(
            device,
            "sort",
            &[
                bindings::uniform(
                    0,
                    wgpu::ShaderStages::COMPUTE,
                    true,
                    size_of::<SortParams>() as u64,
                ),
                storage(1, true),
                storage(2, true),
                storage(3, false),
                storage(4, false),
                storage(5, false),
                storage(6, true),
            ],
        );
        let pipeline_layout = bindings::pipeline_layout(device, "sort", &[&layout]);
        let buffer = |label, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let tiles = capacity.div_ceil(TILE) as u64;
        Self {
            capacity,
            count: compute_pipeline(device, &pipeline_layout, &shaders::SORT_COUNT),
            scan: compute_pipeline(device, &pipeline_layout, &shaders::SORT_SCAN),
            scatter: compute_pipeline(device, &pipeline_layout, &shaders::SORT_SCATTER),
            layout,
            params: bindings::uniform_buffer(device, "sort::params", SLOT * MAX_PASSES as u64),
            counts: buffer("sort::counts", 4 * RADIX as u64 * tiles),
            dims: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sort::dims"),
                size: DIMS_BYTES,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::INDIRECT
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            keys_alt: buffer("sort::keys_alt", 4 * capacity as u64),
            vals_alt: buffer("sort::vals_alt", 4 * capacity as u64),
            n: 0,
            passes: 0,
        }
    }

    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// The length the next sorts of a [`RadixSort::bind`] binding take, as
    /// [`dims_words`]: a GPU pass may overwrite it after
    /// [`RadixSort::prepare`] with a length up to the prepared one.
    pub fn dims(&self) -> &wgpu::Buffer {
        &self.dims
    }

    /// Bind groups for sorting `keys`/`vals` (STORAGE | COPY_DST, at least
    /// `capacity` u32 each), the length from [`RadixSort::dims`].
    pub fn bind(
        &self,
        device: &wgpu::Device,
        keys: &wgpu::Buffer,
        vals: &wgpu::Buffer,
    ) -> SortBinding {
        self.bind_with_dims(device, keys, vals, &self.dims, 0)
    }

    /// As [`RadixSort::bind`], the length read from `dims` at byte `at` (a
    /// multiple of 256; [`DIMS_BYTES`], STORAGE | INDIRECT), which the
    /// caller writes ([`dims_words`]) before each sort: a GPU pass can
    /// then set it without a further binding.
    pub fn bind_with_dims(
        &self,
        device: &wgpu::Device,
        keys: &wgpu::Buffer,
        vals: &wgpu::Buffer,
        dims: &wgpu::Buffer,
        at: u64,
    ) -> SortBinding {
        let dims_binding = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: dims,
            offset: at,
            size: std::num::NonZeroU64::new(DIMS_BYTES),
        });
        let group =
            |label, ki: &wgpu::Buffer, vi: &wgpu::Buffer, ko: &wgpu::Buffer, vo: &wgpu::Buffer| {
                let resources = [
                    bindings::slot(&self.params, size_of::<SortParams>() as u64),
                    ki.as_entire_binding(),
                    vi.as_entire_binding(),
                    ko.as_entire_binding(),
                    vo.as_entire_binding(),
                    self.counts.as_entire_binding(),
                    dims_binding.clone(),
                ];
                bindings::group(device, label, &self.layout, resources)
            };
        SortBinding {
            forward: group("sort::forward", keys, vals, &self.keys_alt, &self.vals_alt),
            backward: group("sort::backward", &self.keys_alt, &self.vals_alt, keys, vals),
            keys: keys.clone(),
            vals: vals.clone(),
            dims: dims.clone(),
            dims_at: at,
        }
    }

    /// Sets how many pairs the next sorts take and how many low key bits
    /// they sort (1..=32; keys must be below 2^bits).
    pub fn prepare(&mut self, queue: &wgpu::Queue, n: u32, key_bits: u32) {
        let n = n.min(self.capacity);
        let passes = key_bits.clamp(1, 32).div_ceil(DIGIT_BITS);
        let mut bytes = vec![0u8; (SLOT * MAX_PASSES as u64) as usize];
        for p in 0..passes {
            let sp = SortParams {
                shift: p * DIGIT_BITS,
                _pad: [0; 3],
            };
            let at = (p as u64 * SLOT) as usize;
            bytes[at..at + size_of::<SortParams>()].copy_from_slice(bytemuck::bytes_of(&sp));
        }
        queue.write_buffer(&self.params, 0, &bytes);
        queue.write_buffer(&self.dims, 0, bytemuck::cast_slice(&dims_words(n)));
        self.n = n;
        self.passes = passes;
    }

    /// Records the sort; after it, the binding's buffers hold the pairs in
    /// key order, equal keys in their original order (the first `dims` n
    /// pairs; past them, up to the prepared length, the pairs may change).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        binding: &SortBinding,
        timestamps: Option<wgpu::ComputePassTimestampWrites>,
    ) {
        if self.n == 0 {
            return;
        }
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sort"),
                timestamp_writes: timestamps,
            });
            for p in 0..self.passes {
                let group = if p % 2 == 0 {
                    &binding.forward
                } else {
                    &binding.backward
                };
                pass.set_bind_group(0, group, &[(p as u64 * SLOT) as u32]);
                pass.set_pipeline(&self.count);
                pass.dispatch_workgroups_indirect(&binding.dims, binding.dims_at + DIMS_GROUPS_AT);
                pass.set_pipeline(&self.scan);
                pass.dispatch_workgroups(1, 1, 1);
                pass.set_pipeline(&self.scatter);
                pass.dispatch_workgroups_indirect(&binding.dims, binding.dims_at + DIMS_GROUPS_AT);
            }
        }
        if self.passes % 2 == 1 {
            // the prepared length: the GPU's may be shorter, never longer
            let bytes = 4 * self.n as u64;
            encoder.copy_buffer_to_buffer(&self.keys_alt, 0, &binding.keys, 0, bytes);
            encoder.copy_buffer_to_buffer(&self.vals_alt, 0, &binding.vals, 0, bytes);
        }
    }
}

/// `SortDims` for a sort of `n` pairs: the length, its tiles, and the
/// count and scatter passes' dispatch (twin of `dfsph::sort_args`).
pub fn dims_words(n: u32) -> [u32; 8] {
    let tiles = n.min(MAX_LEN).div_ceil(TILE);
    [n.min(MAX_LEN), tiles, 0, 0, tiles, 1, 1, 0]
}
