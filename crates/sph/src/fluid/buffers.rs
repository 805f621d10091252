//! The fluid's GPU buffers and the one bind group every pass uses (its
//! layout is `shaders/sph/common.wgsl`'s, extended by
//! `shaders/dfsph/common.wgsl`).

use glam::Vec3;
use wgpu::util::DeviceExt;

use onde_gpu::bindings;

use crate::layout::{self, Binding, COLLIDERS_BYTES};
use crate::solver_stats::HEAD_BYTES;
use crate::{DerivedParams, MAX_SUBSTEPS, Particle};

/// Bytes between the sub-steps' uniform blocks (the dynamic-offset
/// alignment every adapter guarantees).
pub(crate) const SLOT: u64 = 256;
/// Words of `cell_start` past its `num_cells` ranges' starts: the
/// population (`sph::ranges`), then the slots a flowing fluid's grid takes
/// this sub-step (`dfsph::sort_args`).
pub(crate) const POPULATION_WORDS: usize = 5;
/// Byte offset of the sort's length in `args` (a storage binding's offset:
/// the alignment every adapter allows), which `dfsph::sort_args` writes.
pub(crate) const SORT_DIMS_AT: u64 = 256;
/// Threads per workgroup of the particle passes.
pub(crate) const WG: u32 = 64;

pub(crate) struct Buffers {
    pub params: wgpu::Buffer,
    pub positions: wgpu::Buffer,
    pub velocities: wgpu::Buffer,
    pub ext_forces: wgpu::Buffer,
    pub keys: wgpu::Buffer,
    pub order: wgpu::Buffer,
    pub sorted_pos: wgpu::Buffer,
    pub sorted_vel: wgpu::Buffer,
    pub sorted_state: wgpu::Buffer,
    pub sorted_accel: wgpu::Buffer,
    pub cell_start: wgpu::Buffer,
    pub colliders: wgpu::Buffer,
    /// DFSPH (16-byte stand-ins for WCSPH): per-particle warm start,
    /// per-slot solver state, the solver's control block and its indirect
    /// dispatch arguments. The neighbour lists live in a texture
    /// ([`super::gather`]).
    pub warm: wgpu::Buffer,
    pub sorted_solver: wgpu::Buffer,
    pub solver: wgpu::Buffer,
    pub args: wgpu::Buffer,
}

/// `[x, y, z, w]` per particle, as the shaders' `vec4<f32>` buffers.
pub(crate) fn vec4s(v: impl Iterator<Item = (Vec3, f32)>) -> Vec<[f32; 4]> {
    v.map(|(a, w)| [a.x, a.y, a.z, w]).collect()
}

impl Buffers {
    /// Buffers for `capacity` particles, the first holding `particles`;
    /// `dfsph`: with the solver's full-size state.
    pub fn new(
        device: &wgpu::Device,
        derived: &DerivedParams,
        particles: &[Particle],
        capacity: u32,
        dfsph: bool,
    ) -> Self {
        let storage_usage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        // vertex usage lets a renderer draw straight from the particle buffers
        let init = |label: &str, data: &[[f32; 4]]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(data),
                usage: storage_usage | wgpu::BufferUsages::VERTEX,
            })
        };
        let empty = |label: &str, size: u64, extra: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: storage_usage | extra,
                mapped_at_creation: false,
            })
        };
        let plain = wgpu::BufferUsages::empty();
        let n = capacity as u64;
        let padded = |v: Vec<[f32; 4]>| {
            let mut v = v;
            v.resize(capacity as usize, [0.0; 4]);
            v
        };
        // WCSPH binds 16-byte stand-ins for DFSPH's per-particle state
        let per_particle = |bytes: u64| if dfsph { bytes * n } else { 16 };
        let cells = derived.num_cells() as u64;
        Self {
            params: layout::params_buffer(device, "sph::params", SLOT * MAX_SUBSTEPS as u64),
            positions: init(
                "sph::positions",
                &padded(vec4s(particles.iter().map(|p| (p.position, 0.0)))),
            ),
            velocities: init(
                "sph::velocities",
                &padded(vec4s(particles.iter().map(|p| (p.velocity, 0.0)))),
            ),
            ext_forces: empty("sph::ext_forces", 16 * n, plain),
            keys: empty("sph::keys", 4 * n, plain),
            order: empty("sph::order", 4 * n, plain),
            sorted_pos: empty("sph::sorted_pos", 16 * n, plain),
            sorted_vel: empty("sph::sorted_vel", 16 * n, plain),
            sorted_state: empty("sph::sorted_state", 8 * n, plain),
            sorted_accel: empty("sph::sorted_accel", 16 * n, plain),
            // the ranges, then the population (sph::ranges): the living
            // count, what sph::emit added since, the emitted and removed
            // totals; then the grid's slots (dfsph::sort_args)
            cell_start: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("sph::cell_start"),
                contents: bytemuck::cast_slice(&{
                    let mut v = vec![0u32; cells as usize + POPULATION_WORDS];
                    v[cells as usize] = particles.len() as u32;
                    v
                }),
                usage: storage_usage,
            }),
            colliders: bindings::uniform_buffer(device, "sph::colliders", COLLIDERS_BYTES),
            warm: empty("dfsph::warm", per_particle(16), plain),
            sorted_solver: empty("dfsph::sorted_solver", per_particle(16), plain),
            solver: empty(
                "dfsph::solver",
                HEAD_BYTES + 8 * n.div_ceil(WG as u64),
                plain,
            ),
            // per solve (x, y, z, pad), then the particle passes' (x, y, z,
            // pad), then a flowing grid's hash and reorder (x, y, z, pad);
            // at SORT_DIMS_AT the sort's length (sort::dims_words)
            args: empty(
                "dfsph::args",
                SORT_DIMS_AT + crate::sort::DIMS_BYTES,
                wgpu::BufferUsages::INDIRECT,
            ),
        }
    }

    /// The living count: `cell_start` and its byte offset.
    pub fn count_at(&self, derived: &DerivedParams) -> (&wgpu::Buffer, u64) {
        (&self.cell_start, 4 * derived.num_cells() as u64)
    }

    /// The layout and bind group of every pass: the sub-step's uniform block
    /// at binding 0 (dynamic offset), then the storage buffers in the order
    /// of `shaders/sph/common.wgsl`.
    pub fn bind(&self, device: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
        let buffers = [
            (Binding::Positions, &self.positions),
            (Binding::Velocities, &self.velocities),
            (Binding::ExtForces, &self.ext_forces),
            (Binding::Keys, &self.keys),
            (Binding::Order, &self.order),
            (Binding::SortedPos, &self.sorted_pos),
            (Binding::SortedVel, &self.sorted_vel),
            (Binding::SortedState, &self.sorted_state),
            (Binding::SortedAccel, &self.sorted_accel),
            (Binding::CellStart, &self.cell_start),
            (Binding::Colliders, &self.colliders),
            (Binding::Warm, &self.warm),
            (Binding::SortedSolver, &self.sorted_solver),
            (Binding::Solver, &self.solver),
        ];
        let (entries, resources) = layout::buffer_group(&self.params, &buffers);
        let layout = bindings::layout(device, "sph", &entries);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sph"),
            layout: &layout,
            entries: &resources,
        });
        (layout, group)
    }
}
