//! The WGSL sources, one kernel per file, each composed with the shared
//! file it needs. File name = pipeline label: `sph::density` lives in
//! `crates/sph/shaders/sph/density.wgsl`.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use onde_gpu::{shader_file as kernel, wgsl as shader};

pub use onde_gpu::Kernel;

pub const SPH_COMMON: &str = shader!("sph/common.wgsl");
pub const SORT_COMMON: &str = shader!("sort/common.wgsl");
/// The DFSPH kernels' prelude: sph's, then the neighbour lists and solver.
pub const DFSPH_COMMON: &str = concat!(
    shader!("sph/common.wgsl"),
    "\n",
    shader!("dfsph/common.wgsl")
);
/// The diffuse particles' prelude: sph's, then their parameters and buffers.
pub const FOAM_COMMON: &str = concat!(
    shader!("sph/common.wgsl"),
    "\n",
    shader!("sph/foam_common.wgsl")
);
/// Shared files and what each must be composed as to stand alone.
pub const PRELUDES: &[(&str, &str)] = &[
    ("sph/common.wgsl", SPH_COMMON),
    ("sph/foam_common.wgsl", FOAM_COMMON),
    ("sort/common.wgsl", SORT_COMMON),
    ("dfsph/common.wgsl", DFSPH_COMMON),
];

pub const HASH: Kernel = kernel!("sph::hash", "sph/hash.wgsl", SPH_COMMON);
pub const RANGES: Kernel = kernel!("sph::ranges", "sph/ranges.wgsl", SPH_COMMON);
pub const REORDER: Kernel = kernel!("sph::reorder", "sph/reorder.wgsl", SPH_COMMON);
pub const DENSITY: Kernel = kernel!("sph::density", "sph/density.wgsl", SPH_COMMON);
pub const FORCES: Kernel = kernel!("sph::forces", "sph/forces.wgsl", SPH_COMMON);
pub const INTEGRATE: Kernel = kernel!("sph::integrate", "sph/integrate.wgsl", SPH_COMMON);
pub const NEIGHBOURS: Kernel = kernel!("sph::neighbours", "sph/neighbours.wgsl", DFSPH_COMMON);
pub const DF_DENSITY: Kernel = kernel!("dfsph::density", "dfsph/density.wgsl", DFSPH_COMMON);
pub const DF_WARM_START: Kernel =
    kernel!("dfsph::warm_start", "dfsph/warm_start.wgsl", DFSPH_COMMON);
/// Both solves' error pass, `override SOLVER` 0 (divergence) or 1 (density).
pub const DF_SOLVER_ERROR: Kernel = kernel!(
    "dfsph::solver_error",
    "dfsph/solver_error.wgsl",
    DFSPH_COMMON
);
pub const DF_SOLVER_CHECK: Kernel = kernel!(
    "dfsph::solver_check",
    "dfsph/solver_check.wgsl",
    DFSPH_COMMON
);
pub const DF_PRESSURE_SOLVE: Kernel = kernel!(
    "dfsph::pressure_solve",
    "dfsph/pressure_solve.wgsl",
    DFSPH_COMMON
);
pub const DF_VISCOSITY: Kernel = kernel!("dfsph::viscosity", "dfsph/viscosity.wgsl", DFSPH_COMMON);
pub const DF_NORMALS: Kernel = kernel!("dfsph::normals", "dfsph/normals.wgsl", DFSPH_COMMON);
pub const DF_SURFACE_TENSION: Kernel = kernel!(
    "dfsph::surface_tension",
    "dfsph/surface_tension.wgsl",
    DFSPH_COMMON
);
pub const DF_DISPATCH_ARGS: Kernel = kernel!(
    "dfsph::dispatch_args",
    "dfsph/dispatch_args.wgsl",
    DFSPH_COMMON
);
pub const DF_SORT_ARGS: Kernel =
    kernel!("dfsph::sort_args", "dfsph/sort_args.wgsl", DFSPH_COMMON);
pub const DF_EMIT: Kernel = kernel!("dfsph::emit", "dfsph/emit.wgsl", DFSPH_COMMON);
pub const DF_INTEGRATE: Kernel = kernel!("dfsph::integrate", "dfsph/integrate.wgsl", DFSPH_COMMON);
pub const BODY_FORCES: Kernel = kernel!("sph::body_forces", "sph/body_forces.wgsl", SPH_COMMON);
pub const BODY_SUM: Kernel = kernel!("sph::body_sum", "sph/body_sum.wgsl", SPH_COMMON);
pub const FOAM_SPAWN: Kernel = kernel!("sph::foam_spawn", "sph/foam_spawn.wgsl", FOAM_COMMON);
pub const FOAM_ADVECT: Kernel = kernel!("sph::foam_advect", "sph/foam_advect.wgsl", FOAM_COMMON);
pub const SORT_COUNT: Kernel = kernel!("sort::count", "sort/count.wgsl", SORT_COMMON);
pub const SORT_SCAN: Kernel = kernel!("sort::scan", "sort/scan.wgsl", SORT_COMMON);
pub const SORT_SCATTER: Kernel = kernel!("sort::scatter", "sort/scatter.wgsl", SORT_COMMON);

/// Every compute kernel of the crate.
pub const ALL: &[Kernel] = &[
    HASH,
    RANGES,
    REORDER,
    DENSITY,
    FORCES,
    INTEGRATE,
    NEIGHBOURS,
    DF_DENSITY,
    DF_WARM_START,
    DF_SOLVER_ERROR,
    DF_SOLVER_CHECK,
    DF_PRESSURE_SOLVE,
    DF_VISCOSITY,
    DF_NORMALS,
    DF_SURFACE_TENSION,
    DF_EMIT,
    DF_DISPATCH_ARGS,
    DF_SORT_ARGS,
    DF_INTEGRATE,
    BODY_FORCES,
    BODY_SUM,
    FOAM_SPAWN,
    FOAM_ADVECT,
    SORT_COUNT,
    SORT_SCAN,
    SORT_SCATTER,
];

pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    kernel: &Kernel,
) -> wgpu::ComputePipeline {
    compute_pipeline_with(device, layout, kernel, &[])
}

/// A pipeline with values for the kernel's `override` constants.
pub(crate) fn compute_pipeline_with(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    kernel: &Kernel,
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    let module = kernel.module(device);
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(kernel.label),
        layout: Some(layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            ..Default::default()
        },
        cache: None,
    })
}
