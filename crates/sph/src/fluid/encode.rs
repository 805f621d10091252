//! Recording a sub-step's passes: one compute pass per [`Stage`], each
//! solve a compute pass of its own with indirect dispatches.

use super::Fluid;
use super::buffers::WG;
use super::gather::Writes;
use crate::Stage;
use crate::dfsph::Dfsph;
use crate::layout;

/// The dispatch limit per dimension: longer dispatches wrap into y.
const MAX_GROUPS_X: u32 = 65535;
/// Byte offset of the particle passes' indirect arguments in `args`.
const PARTICLE_ARGS: u64 = 32;
/// Byte offset of a flowing grid's hash and reorder arguments in `args`
/// (`dfsph::sort_args`: one thread a slot that may be alive).
const GRID_ARGS: u64 = 48;

impl Fluid {
    pub(super) fn groups(threads: u32) -> (u32, u32) {
        let groups = threads.div_ceil(WG);
        let x = groups.min(MAX_GROUPS_X);
        (x, groups.div_ceil(x))
    }

    /// The timer's writes for `stage` (its slot is its place in the running
    /// solver's sub-step), when this sub-step is timed.
    fn timestamps(
        &self,
        timed: bool,
        stage: Stage,
    ) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let slot = self.stage_order().iter().position(|s| *s == stage)?;
        self.timer
            .as_ref()
            .filter(|_| timed)
            .map(|t| t.compute_writes(slot))
    }

    fn pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        stage: Stage,
        pipeline: &wgpu::ComputePipeline,
        offset: u32,
        timed: bool,
    ) {
        self.pass_with(encoder, stage, pipeline, None, None, offset, timed);
    }

    /// A pass of one dispatch; `gather`: DFSPH's textures as group 1.
    /// `args`: the byte in `args` where a GPU pass set its size, for a
    /// DFSPH particle pass as many threads as particles alive
    /// (`PARTICLE_ARGS`, from `dfsph::dispatch_args`), for a flowing grid's
    /// hash or reorder as many as the slots that may be alive (`GRID_ARGS`,
    /// from `dfsph::sort_args`); else one thread a slot (a cell and one
    /// past for the ranges).
    #[allow(clippy::too_many_arguments)]
    fn pass_with(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        stage: Stage,
        pipeline: &wgpu::ComputePipeline,
        gather: Option<&wgpu::BindGroup>,
        args: Option<u64>,
        offset: u32,
        timed: bool,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(stage.label()),
            timestamp_writes: self.timestamps(timed, stage),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &layout::sim_params_offsets(offset));
        if let Some(group) = gather {
            pass.set_bind_group(1, group, &[]);
        }
        if let Some(at) = args {
            pass.dispatch_workgroups_indirect(&self.buffers.args, at);
            return;
        }
        let threads = if stage.over_cells() {
            self.derived.num_cells() + 1
        } else {
            self.n
        };
        let (x, y) = Self::groups(threads);
        pass.dispatch_workgroups(x, y, 1);
    }

    /// `dfsph::emit` where the sub-step has points (`emits`), else, when
    /// timed, an empty pass so the stage's timestamps are written.
    pub(super) fn encode_emit(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        emits: bool,
        offset: u32,
        timed: bool,
    ) {
        if !emits && !timed {
            return;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(Stage::Emit.label()),
            timestamp_writes: self.timestamps(timed, Stage::Emit),
        });
        if let Some(e) = self.emit.as_ref().filter(|_| emits) {
            pass.set_pipeline(&e.pipeline);
            pass.set_bind_group(0, &self.bind_group, &layout::sim_params_offsets(offset));
            pass.set_bind_group(1, &e.group, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
    }

    /// Both solvers' grid: hash → sort → ranges → reorder, after which
    /// particles sit in cell order and each cell's range is known. A
    /// flowing fluid's (`d` given) takes only the slots that may be alive:
    /// `dfsph::sort_args` sets the hash's and reorder's dispatch and the
    /// sort's length from the living count and what was just emitted.
    fn encode_grid(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: Option<&Dfsph>,
        offset: u32,
        timed: bool,
    ) {
        let p = &self.pipelines;
        // a flowing fluid's hash reads sort_args' bound: never without it
        debug_assert!(!self.flowing || d.is_some(), "a flowing fluid is DFSPH");
        let Some(d) = d.filter(|_| self.flowing) else {
            self.pass(encoder, Stage::Hash, &p.hash, offset, timed);
            let sort_timer = self.timestamps(timed, Stage::Sort);
            self.sort.encode(encoder, &self.sort_binding, sort_timer);
            self.pass(encoder, Stage::Ranges, &p.ranges, offset, timed);
            self.pass(encoder, Stage::Reorder, &p.reorder, offset, timed);
            return;
        };
        // untimed: one thread, folded into the hash's stage
        let sort_args = &d.pipelines.sort_args;
        self.control_pass(encoder, d, "dfsph::sort_args", sort_args, offset);
        let grid = |encoder: &mut wgpu::CommandEncoder, stage, pipeline| {
            let at = Some(GRID_ARGS);
            self.pass_with(encoder, stage, pipeline, None, at, offset, timed);
        };
        grid(encoder, Stage::Hash, &p.hash);
        let sort_timer = self.timestamps(timed, Stage::Sort);
        self.sort.encode(encoder, &self.sort_binding, sort_timer);
        self.pass(encoder, Stage::Ranges, &p.ranges, offset, timed);
        grid(encoder, Stage::Reorder, &p.reorder);
    }

    /// A one-thread pass that writes indirect dispatches (`args`, group 2).
    fn control_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Dfsph,
        label: &str,
        pipeline: &wgpu::ComputePipeline,
        offset: u32,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &layout::sim_params_offsets(offset));
        pass.set_bind_group(1, d.gather.group(Writes::Nothing), &[]);
        pass.set_bind_group(2, &d.ctl_group, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }

    /// hash → sort → ranges → reorder → neighbours → density (ρ, α) →
    /// divergence solve → viscosity (non-pressure forces) → surface tension
    /// (`surface`: σ or adhesion > 0) → density solve → integrate. Each
    /// solve is one compute pass: its warm start, then the
    /// recorded number of (error, check, update), the error and update
    /// dispatched indirectly with counts the check sets to zero once the
    /// error is met, and a last error and check.
    pub(super) fn encode_dfsph_substep(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Dfsph,
        offset: u32,
        timed: bool,
        surface: bool,
    ) {
        let dp = &d.pipelines;
        self.encode_grid(encoder, Some(d), offset, timed);
        let b = &self.buffers;
        d.gather
            .publish(encoder, self.n, &b.sorted_pos, &b.sorted_vel);
        // untimed: one thread, folded into the neighbours' stage
        self.control_pass(
            encoder,
            d,
            "dfsph::dispatch_args",
            &dp.dispatch_args,
            offset,
        );
        let pass = |encoder: &mut wgpu::CommandEncoder, stage, pipeline, w| {
            let (gather, at) = (Some(d.gather.group(w)), Some(PARTICLE_ARGS));
            self.pass_with(encoder, stage, pipeline, gather, at, offset, timed);
        };
        pass(
            encoder,
            Stage::Neighbours,
            &dp.neighbours,
            Writes::Neighbours,
        );
        pass(encoder, Stage::Density, &dp.density, Writes::Warm);
        self.encode_solve(encoder, d, 0, Stage::Divergence, offset, timed);
        pass(encoder, Stage::Viscosity, &dp.viscosity, Writes::Nothing);
        if surface {
            self.encode_surface_tension(encoder, d, offset, timed);
        } else if timed {
            // an empty pass, so the stage's timestamps are written (0 ms)
            // rather than read unwritten
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(Stage::SurfaceTension.label()),
                timestamp_writes: self.timestamps(timed, Stage::SurfaceTension),
            });
        }
        self.encode_solve(encoder, d, 1, Stage::Pressure, offset, timed);
        pass(encoder, Stage::Integrate, &dp.integrate, Writes::Nothing);
    }

    /// Akinci's normals into their texture, then the surface tension and
    /// adhesion added to the accelerations: one compute pass, one timer.
    fn encode_surface_tension(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Dfsph,
        offset: u32,
        timed: bool,
    ) {
        let dp = &d.pipelines;
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(Stage::SurfaceTension.label()),
            timestamp_writes: self.timestamps(timed, Stage::SurfaceTension),
        });
        pass.set_bind_group(0, &self.bind_group, &layout::sim_params_offsets(offset));
        pass.set_bind_group(1, d.gather.group(Writes::Normal), &[]);
        pass.set_pipeline(&dp.normals);
        pass.dispatch_workgroups_indirect(&self.buffers.args, PARTICLE_ARGS);
        pass.set_bind_group(1, d.gather.group(Writes::Nothing), &[]);
        pass.set_pipeline(&dp.surface_tension);
        pass.dispatch_workgroups_indirect(&self.buffers.args, PARTICLE_ARGS);
    }

    fn encode_solve(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Dfsph,
        solve: usize,
        stage: Stage,
        offset: u32,
        timed: bool,
    ) {
        let dp = &d.pipelines;
        let (x, y) = Self::groups(self.n);
        let args = 16 * solve as u64;
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(stage.label()),
            timestamp_writes: self.timestamps(timed, stage),
        });
        // group 2, the arguments, only in the layouts of the passes that
        // set them: an indirect dispatch must not also bind them as storage
        let gather = |w| d.gather.group(w);
        pass.set_bind_group(0, &self.bind_group, &layout::sim_params_offsets(offset));
        pass.set_bind_group(2, &d.ctl_group, &[]);
        pass.set_bind_group(1, gather(Writes::Velocity), &[]);
        pass.set_pipeline(&dp.warm_start[solve]);
        pass.dispatch_workgroups(x, y, 1);
        let iterations = d.recorded[solve];
        for it in 0..=iterations {
            pass.set_bind_group(1, gather(Writes::Kappa), &[]);
            pass.set_pipeline(&dp.error[solve]);
            pass.dispatch_workgroups_indirect(&self.buffers.args, args);
            pass.set_bind_group(1, gather(Writes::Nothing), &[]);
            pass.set_pipeline(&dp.check[solve]);
            pass.dispatch_workgroups(1, 1, 1);
            if it < iterations {
                pass.set_bind_group(1, gather(Writes::Velocity), &[]);
                pass.set_pipeline(&dp.pressure_solve[solve]);
                pass.dispatch_workgroups_indirect(&self.buffers.args, args);
            }
        }
    }

    /// hash → sort → ranges → reorder → density → forces → integrate.
    pub(super) fn encode_substep(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        offset: u32,
        timed: bool,
    ) {
        let p = &self.pipelines;
        self.encode_grid(encoder, None, offset, timed);
        self.pass(encoder, Stage::Density, &p.density, offset, timed);
        self.pass(encoder, Stage::Forces, &p.forces, offset, timed);
        self.pass(encoder, Stage::Integrate, &p.integrate, offset, timed);
    }
}
