//! What the fluid needs of a device, for a host that opens its own: the
//! features ([`required_features`]; none are required, timestamps are used
//! where present) and the limits ([`minimum_limits`], [`required_limits`]).
//! [`crate::Fluid::new`] checks the device it is given against them and
//! names what is missing.

use crate::fluid::gather::{GATHER_WIDTH, SAMPLED, WRITTEN};
use crate::layout::STORAGE_PER_STAGE;
use crate::{FluidError, Solver};

/// Features the fluid cannot run without: none. (It times its stages with
/// `TIMESTAMP_QUERY` where the device has it: see [`optional_features`].)
///
/// ```
/// assert!(onde_sph::required_features().is_empty());
/// ```
pub fn required_features() -> wgpu::Features {
    wgpu::Features::empty()
}

/// Features the fluid uses when `adapter` has them: GPU timestamps for the
/// stage timings ([`crate::Fluid::stage_timings`]).
pub fn optional_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    adapter.features() & wgpu::Features::TIMESTAMP_QUERY
}

/// The least a device must allow: wgpu's downlevel defaults, raised where
/// the fluid's passes need more (15 storage buffers in a solver's control
/// pass, 8 192-texel-wide neighbour textures, 256 threads a workgroup).
/// Particle counts are bounded by the buffer and texture sizes on top of
/// this ([`crate::max_particles_for`]).
///
/// ```
/// let min = onde_sph::minimum_limits();
/// assert_eq!(min.max_storage_buffers_per_shader_stage, 15);
/// // wgpu's defaults allow 8 storage buffers: too few
/// assert!(wgpu::Limits::default().max_storage_buffers_per_shader_stage < 15);
/// ```
pub fn minimum_limits() -> wgpu::Limits {
    let base = wgpu::Limits::downlevel_defaults();
    wgpu::Limits {
        max_storage_buffers_per_shader_stage: STORAGE_PER_STAGE as u32,
        max_texture_dimension_2d: GATHER_WIDTH.max(base.max_texture_dimension_2d),
        max_sampled_textures_per_shader_stage: SAMPLED
            .max(base.max_sampled_textures_per_shader_stage),
        max_storage_textures_per_shader_stage: WRITTEN
            .max(base.max_storage_textures_per_shader_stage),
        max_compute_invocations_per_workgroup: 256,
        max_compute_workgroup_size_x: 256,
        ..base
    }
}

/// The limits to open a device on `adapter` with: [`minimum_limits`], and
/// the adapter's own buffer and texture sizes where they are larger, so the
/// fluid may hold as many particles as the hardware does. A host merges
/// these with its own needs (`Limits::or_better_values_from`).
///
/// ```no_run
/// # let adapter: wgpu::Adapter = unimplemented!();
/// let desc = wgpu::DeviceDescriptor {
///     required_features: onde_sph::required_features() | onde_sph::optional_features(&adapter),
///     required_limits: onde_sph::required_limits(&adapter),
///     ..Default::default()
/// };
/// let (device, queue) = pollster::block_on(adapter.request_device(&desc)).unwrap();
/// ```
pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    let have = adapter.limits();
    let min = minimum_limits();
    wgpu::Limits {
        max_buffer_size: min.max_buffer_size.max(have.max_buffer_size),
        max_storage_buffer_binding_size: min
            .max_storage_buffer_binding_size
            .max(have.max_storage_buffer_binding_size),
        max_texture_dimension_2d: min
            .max_texture_dimension_2d
            .max(have.max_texture_dimension_2d),
        ..min
    }
}

/// The first limit of `limits` below [`minimum_limits`], named, with the
/// value asked for and the value present. Buffer sizes are left to the
/// particle count's own check (`TooManyParticles` says more); WCSPH reads
/// no neighbour textures, so their limits are DFSPH's alone.
pub(crate) fn check_minimum(limits: &wgpu::Limits, solver: Solver) -> Result<(), FluidError> {
    let mut missing = None;
    let mut minimum = wgpu::Limits {
        max_buffer_size: limits.max_buffer_size,
        max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
        ..minimum_limits()
    };
    if solver == Solver::Wcsph {
        let base = wgpu::Limits::downlevel_defaults();
        minimum.max_texture_dimension_2d = base.max_texture_dimension_2d;
        minimum.max_sampled_textures_per_shader_stage = base.max_sampled_textures_per_shader_stage;
        minimum.max_storage_textures_per_shader_stage = base.max_storage_textures_per_shader_stage;
    }
    minimum.check_limits_with_fail_fn(limits, true, |limit, needed, available| {
        missing = Some(FluidError::DeviceLimit {
            limit,
            needed,
            available,
        });
    });
    missing.map_or(Ok(()), Err)
}
