//! The WGSL sources, one kernel per file, each composed with the shared
//! file it needs. File name = pipeline label: `sph::density` lives in
//! `shaders/sph/density.wgsl`.

/// The text of a file under the workspace's `shaders/` folder, for any of
/// its crates (each lies two folders below the workspace root).
#[macro_export]
macro_rules! wgsl {
    ($path:literal) => {
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shaders/",
            $path
        ))
    };
}

/// A [`Kernel`]: the shader file `$file` under `shaders/`, labelled `$label`,
/// compiled after `$prelude`.
#[macro_export]
macro_rules! shader_file {
    ($label:literal, $file:literal, $prelude:expr) => {
        $crate::shaders::Kernel {
            label: $label,
            file: $file,
            prelude: $prelude,
            source: $crate::wgsl!($file),
        }
    };
}

use crate::{shader_file as kernel, wgsl as shader};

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

/// A shader file: its pipeline label, its file under `shaders/`, the shared
/// prelude it is compiled with, and its own source. The compute kernels are
/// below; the engine's render shaders use the same type
/// (`onde_engine::render::shaders`).
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub label: &'static str,
    pub file: &'static str,
    pub prelude: &'static str,
    pub source: &'static str,
}

impl Kernel {
    pub fn composed(&self) -> String {
        format!("{}\n{}", self.prelude, self.source)
    }

    /// The composed source as a shader module labelled like its pipeline.
    pub fn module(&self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(self.label),
            source: wgpu::ShaderSource::Wgsl(self.composed().into()),
        })
    }
}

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
pub const DF_DIVERGENCE_ERROR: Kernel = kernel!(
    "dfsph::divergence_error",
    "dfsph/divergence_error.wgsl",
    DFSPH_COMMON
);
pub const DF_DENSITY_ERROR: Kernel = kernel!(
    "dfsph::density_error",
    "dfsph/density_error.wgsl",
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
    DF_DIVERGENCE_ERROR,
    DF_DENSITY_ERROR,
    DF_SOLVER_CHECK,
    DF_PRESSURE_SOLVE,
    DF_VISCOSITY,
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
