//! The DFSPH path's pipelines (Bender & Koschier 2015, 2017): neighbour
//! lists, density and the factor α, the divergence-free and constant-density
//! solves with their GPU-side stopping rule, viscosity and integration. The
//! frame's passes are recorded by [`crate::Fluid`]; the CPU twin is
//! [`crate::cpu_dfsph`].

use crate::shaders::{self, compute_pipeline, compute_pipeline_with};

/// The passes of one DFSPH sub-step, in order; also the GPU timing labels.
/// `divergence` and `pressure` are whole solves (warm start and iterations).
pub const DFSPH_STAGES: [&str; 10] = [
    "hash",
    "sort",
    "ranges",
    "reorder",
    "neighbours",
    "density",
    "divergence",
    "viscosity",
    "pressure",
    "integrate",
];

pub(crate) struct DfsphPipelines {
    pub neighbours: wgpu::ComputePipeline,
    pub density: wgpu::ComputePipeline,
    /// Per solve: [divergence, density].
    pub warm_start: [wgpu::ComputePipeline; 2],
    pub error: [wgpu::ComputePipeline; 2],
    pub check: [wgpu::ComputePipeline; 2],
    pub pressure_solve: [wgpu::ComputePipeline; 2],
    pub viscosity: wgpu::ComputePipeline,
    pub integrate: wgpu::ComputePipeline,
}

impl DfsphPipelines {
    /// `main` binds the particle group; `ctl` adds the indirect arguments.
    pub fn new(
        device: &wgpu::Device,
        main: &wgpu::PipelineLayout,
        ctl: &wgpu::PipelineLayout,
    ) -> Self {
        let per_solve = |layout, kernel| {
            [0.0, 1.0].map(|s| compute_pipeline_with(device, layout, kernel, &[("SOLVER", s)]))
        };
        Self {
            neighbours: compute_pipeline(device, main, &shaders::NEIGHBOURS),
            density: compute_pipeline(device, main, &shaders::DF_DENSITY),
            warm_start: per_solve(ctl, &shaders::DF_WARM_START),
            error: [
                compute_pipeline(device, main, &shaders::DF_DIVERGENCE_ERROR),
                compute_pipeline(device, main, &shaders::DF_DENSITY_ERROR),
            ],
            check: per_solve(ctl, &shaders::DF_SOLVER_CHECK),
            pressure_solve: per_solve(main, &shaders::DF_PRESSURE_SOLVE),
            viscosity: compute_pipeline(device, main, &shaders::DF_VISCOSITY),
            integrate: compute_pipeline(device, main, &shaders::DF_INTEGRATE),
        }
    }
}
