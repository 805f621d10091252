//! The DFSPH path's pipelines (Bender & Koschier 2015, 2017): neighbour
//! lists, density and the factor α, the divergence-free and constant-density
//! solves with their GPU-side stopping rule, viscosity and integration. The
//! frame's passes are recorded by [`crate::Fluid`]; the CPU twin is
//! [`crate::cpu::dfsph`].

use crate::fluid::gather::{Gather, Writes};
use crate::gpu_types::MAX_NEIGHBOURS;
use crate::shaders::{self, compute_pipeline, compute_pipeline_with};
use crate::solver_stats::{SolverStats, StatsReadback};
use crate::{FluidParams, Particle};
use onde_gpu::bindings;

pub(crate) struct DfsphPipelines {
    pub neighbours: wgpu::ComputePipeline,
    pub density: wgpu::ComputePipeline,
    /// Per solve: [divergence, density].
    pub warm_start: [wgpu::ComputePipeline; 2],
    pub error: [wgpu::ComputePipeline; 2],
    pub check: [wgpu::ComputePipeline; 2],
    pub pressure_solve: [wgpu::ComputePipeline; 2],
    pub viscosity: wgpu::ComputePipeline,
    /// Surface tension: the normals, then the forces (recorded only where
    /// it or adhesion is on).
    pub normals: wgpu::ComputePipeline,
    pub surface_tension: wgpu::ComputePipeline,
    pub integrate: wgpu::ComputePipeline,
    /// The particle passes' indirect dispatch from the living count.
    pub dispatch_args: wgpu::ComputePipeline,
    /// A flowing fluid's grid length (the slots that may be alive): the
    /// hash's and reorder's dispatch, the sort's length (all in `args`).
    pub sort_args: wgpu::ComputePipeline,
}

impl DfsphPipelines {
    /// `main` is the particle group's layout, `gather` the textures' (group
    /// 1, one layout per texture a kernel writes), `ctl` the indirect
    /// arguments' (group 2 of the passes that set them).
    pub fn new(
        device: &wgpu::Device,
        main: &wgpu::BindGroupLayout,
        gather: &Gather,
        ctl: &wgpu::BindGroupLayout,
    ) -> Self {
        let layout = |w: Writes, with_ctl: bool| {
            let mut groups = vec![main, gather.layout(w)];
            if with_ctl {
                groups.push(ctl);
            }
            bindings::pipeline_layout(device, "dfsph", &groups)
        };
        let plain = |w, kernel| compute_pipeline(device, &layout(w, false), kernel);
        let per_solve = |w, with_ctl, kernel| {
            let l = layout(w, with_ctl);
            [0.0, 1.0].map(|s| compute_pipeline_with(device, &l, kernel, &[("SOLVER", s)]))
        };
        Self {
            neighbours: plain(Writes::Neighbours, &shaders::NEIGHBOURS),
            density: plain(Writes::Warm, &shaders::DF_DENSITY),
            warm_start: per_solve(Writes::Velocity, true, &shaders::DF_WARM_START),
            error: per_solve(Writes::Kappa, false, &shaders::DF_SOLVER_ERROR),
            check: per_solve(Writes::Nothing, true, &shaders::DF_SOLVER_CHECK),
            pressure_solve: per_solve(Writes::Velocity, false, &shaders::DF_PRESSURE_SOLVE),
            viscosity: plain(Writes::Nothing, &shaders::DF_VISCOSITY),
            normals: plain(Writes::Normal, &shaders::DF_NORMALS),
            surface_tension: plain(Writes::Nothing, &shaders::DF_SURFACE_TENSION),
            integrate: plain(Writes::Nothing, &shaders::DF_INTEGRATE),
            dispatch_args: compute_pipeline(
                device,
                &layout(Writes::Nothing, true),
                &shaders::DF_DISPATCH_ARGS,
            ),
            sort_args: compute_pipeline(
                device,
                &layout(Writes::Nothing, true),
                &shaders::DF_SORT_ARGS,
            ),
        }
    }
}

/// The DFSPH path's pipelines, control bind group and statistics.
pub(crate) struct Dfsph {
    pub pipelines: DfsphPipelines,
    /// Group 2 of the control passes: the indirect dispatch arguments.
    pub ctl_group: wgpu::BindGroup,
    /// Group 1 of every DFSPH kernel: the neighbour loops' textures.
    pub gather: Gather,
    pub stats: StatsReadback,
    /// Largest speed the time step is chosen from: the last read-back one.
    pub v_max: f32,
    /// Iterations recorded per solve this frame: [divergence, density].
    pub recorded: [u32; 2],
}

impl Dfsph {
    /// `main` is the particle group's layout; `args` the indirect arguments.
    pub fn new(
        device: &wgpu::Device,
        main: &wgpu::BindGroupLayout,
        args: &wgpu::Buffer,
        params: &FluidParams,
        particles: &[Particle],
        capacity: u32,
    ) -> Self {
        let ctl_layout = bindings::layout(device, "dfsph::ctl", &[bindings::storage(0, false)]);
        let ctl_group = bindings::group(
            device,
            "dfsph::ctl",
            &ctl_layout,
            [args.as_entire_binding()],
        );
        let gather = Gather::new(device, capacity, MAX_NEIGHBOURS);
        Self {
            pipelines: DfsphPipelines::new(device, main, &gather, &ctl_layout),
            ctl_group,
            gather,
            stats: StatsReadback::new(device),
            v_max: particles
                .iter()
                .map(|p| p.velocity.length())
                .fold(0.0, f32::max),
            recorded: recorded_iterations(None, params),
        }
    }
}

/// Iterations to record per solve, [divergence, density], after a frame
/// whose solves did `recent` (`None`: no read-back yet, then 16): twice the
/// most a sub-step needed, at least 4 more, within `min + 1 ..= max`. A
/// solve that used them all doubles the next frame's. On lavapipe an empty
/// indirect dispatch still costs ~0.14 ms, so recording `max_iterations`
/// every sub-step would cost more than the solve; and on OpenGL a
/// submission holds the context while it runs, and the 600 dispatches of a
/// first frame at `max` held it past wgpu's 6 s.
pub(crate) fn recorded_iterations(recent: Option<&SolverStats>, p: &FluidParams) -> [u32; 2] {
    let (min, max) = (p.min_iterations, p.max_iterations);
    [0, 1].map(|k| {
        let wanted = recent.map_or(FIRST_RECORDED, |s| {
            let n = s.max_iterations[k];
            (2 * n).max(n + 4)
        });
        wanted.clamp((min + 1).min(max), max)
    })
}

const FIRST_RECORDED: u32 = 16;
