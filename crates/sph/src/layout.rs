//! The layout every sph and dfsph pass shares (group 0: `shaders/sph/common.wgsl`,
//! extended by `shaders/dfsph/common.wgsl`): where the sub-step's parameter
//! block, the buffers and the colliders are bound, and the entries that say so.

use onde_gpu::bindings::{slot, storage, uniform};

use crate::MAX_COLLIDERS;
use crate::gpu_types::FoamParams;
use crate::gpu_types::{GpuCollider, SimParams};

/// Where each of the fluid's buffers is bound in group 0: 1..=11 as in
/// `shaders/sph/common.wgsl`, 12..=14 as in `shaders/dfsph/common.wgsl`,
/// 17 and 18 the bodies' own (`shaders/sph/body_forces.wgsl`,
/// `body_sum.wgsl`), 20..=23 the diffuse particles' (`foam_common.wgsl`);
/// 0 and [`STEER_BINDING`] are the parameter block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub(crate) enum Binding {
    Positions = 1,
    Velocities = 2,
    ExtForces = 3,
    Keys = 4,
    Order = 5,
    SortedPos = 6,
    SortedVel = 7,
    SortedState = 8,
    SortedAccel = 9,
    CellStart = 10,
    /// A uniform, which keeps the storage buffers of the solver's control
    /// passes (the buffers, `steer` and their own) at 15, within OpenGL's 16.
    Colliders = 11,
    Warm = 12,
    SortedSolver = 13,
    Solver = 14,
    BodyPartials = 17,
    BodyImpulses = 18,
    /// The diffuse particles' uniform (`shaders/sph/foam_common.wgsl`).
    FoamParams = 20,
    FoamPos = 21,
    FoamVel = 22,
    FoamHead = 23,
}

impl Binding {
    /// The binding's number.
    pub(crate) const fn at(self) -> u32 {
        self as u32
    }
}

/// Buffers bound at 1..=14 by the sph and dfsph passes: storage but for the
/// colliders, a uniform array.
pub(crate) const BUFFER_BINDINGS: u32 = Binding::Solver.at();
/// Where every kernel also finds its sub-step's parameter block, as
/// read-only storage (`steer` in `shaders/sph/common.wgsl`).
pub(crate) const STEER_BINDING: u32 = BUFFER_BINDINGS + 1;
/// Storage buffers a solver control pass sees: the buffers but the
/// colliders, `steer`, and its indirect arguments.
pub(crate) const STORAGE_PER_STAGE: u64 = BUFFER_BINDINGS as u64 - 1 + 1 + 1;

/// The colliders' uniform array (`MAX_COLLIDERS` in `shaders/sph/common.wgsl`).
pub(crate) const COLLIDERS_BYTES: u64 = (size_of::<GpuCollider>() * MAX_COLLIDERS) as u64;

/// The layout entry of `binding`: a uniform (the colliders' array, the
/// diffuse particles' parameters), or a storage buffer.
pub(crate) fn entry(binding: Binding) -> wgpu::BindGroupLayoutEntry {
    let compute = wgpu::ShaderStages::COMPUTE;
    match binding {
        Binding::Colliders => uniform(binding.at(), compute, false, COLLIDERS_BYTES),
        Binding::FoamParams => {
            uniform(binding.at(), compute, false, size_of::<FoamParams>() as u64)
        }
        b => storage(b.at(), false),
    }
}

/// A group's layout entries and resources for `buffers` bound at their
/// [`Binding`]s, after the sub-step's parameter block on `params`.
pub(crate) fn buffer_group<'a>(
    params: &'a wgpu::Buffer,
    buffers: &[(Binding, &'a wgpu::Buffer)],
) -> (
    Vec<wgpu::BindGroupLayoutEntry>,
    Vec<wgpu::BindGroupEntry<'a>>,
) {
    let mut entries: Vec<_> = sim_params_entries().into();
    entries.extend(buffers.iter().map(|(b, _)| entry(*b)));
    let mut resources: Vec<_> = sim_params_resources(params).into();
    resources.extend(buffers.iter().map(|(b, buf)| wgpu::BindGroupEntry {
        binding: b.at(),
        resource: buf.as_entire_binding(),
    }));
    (entries, resources)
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

#[cfg(test)]
mod tests {
    use super::Binding::{self, *};

    /// Each [`Binding`] is where the WGSL declares its buffer.
    #[test]
    fn bindings_match_the_shaders() {
        let wgsl = [
            crate::shaders::SPH_COMMON,
            crate::shaders::DFSPH_COMMON,
            crate::shaders::BODY_SUM.source,
            crate::shaders::FOAM_COMMON,
        ]
        .concat();
        let named: [(Binding, &str); 20] = [
            (Positions, "positions"),
            (Velocities, "velocities"),
            (ExtForces, "ext_forces"),
            (Keys, "keys"),
            (Order, "order"),
            (SortedPos, "sorted_pos"),
            (SortedVel, "sorted_vel"),
            (SortedState, "sorted_state"),
            (SortedAccel, "sorted_accel"),
            (CellStart, "cell_start"),
            (Colliders, "colliders"),
            (Warm, "warm"),
            (SortedSolver, "sorted_solver"),
            (Solver, "solver"),
            (BodyPartials, "body_partials"),
            (BodyImpulses, "body_impulses"),
            (FoamParams, "foam"),
            (FoamPos, "foam_pos"),
            (FoamVel, "foam_vel"),
            (FoamHead, "foam_head"),
        ];
        for (binding, name) in named {
            let declared = wgsl.lines().any(|l| {
                l.starts_with(&format!("@group(0) @binding({}) ", binding.at()))
                    && l.contains(&format!("> {name}:"))
            });
            assert!(declared, "{name} is not at binding {}", binding.at());
        }
        assert!(wgsl.contains(&format!(
            "@binding({}) var<storage, read> steer",
            super::STEER_BINDING
        )));
    }
}
