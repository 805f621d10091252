//! The GPU fluid: its state, its parameters, and the frame of passes it
//! records. Buffers and their bind group are in [`buffers`], the passes'
//! recording in [`encode`], blocking read-backs in [`debug`].

mod buffers;
mod debug;
mod encode;
mod flow;
pub(crate) mod gather;
mod on_cpu;
mod relax;
mod step;

use glam::Vec3;

use crate::bodies::{BodyCoupling, BodyForces, Inputs};
use crate::cpu::CpuFluid;
use crate::dfsph::Dfsph;
use crate::flow::EmitterRuns;
use crate::foam::{self, Foam, FoamParams, FoamSettings};
use crate::shaders::{self, compute_pipeline};
use crate::sort::{self, RadixSort, SortBinding};
use crate::stage::{DFSPH_STAGES, STAGES, Stage};
use crate::validate::{
    check_device, validate_colliders, validate_forces, validate_particles, validate_pointer,
};
use crate::{
    Aabb, Collider, DerivedParams, FluidError, FluidParams, Particle, Pointer, Population, Sim,
    Solver, SolverStats,
};
pub(crate) use buffers::POPULATION_WORDS;
use buffers::{Buffers, vec4s};
pub use debug::DebugState;
use flow::EmitPass;
use onde_gpu::PassTimer;
use onde_gpu::bindings;

struct Pipelines {
    hash: wgpu::ComputePipeline,
    ranges: wgpu::ComputePipeline,
    reorder: wgpu::ComputePipeline,
    density: wgpu::ComputePipeline,
    forces: wgpu::ComputePipeline,
    integrate: wgpu::ComputePipeline,
}

/// An SPH fluid whose state lives in GPU buffers, stepped by the GPU's
/// compute passes or by the CPU backend ([`Fluid::with_sim`], [`Sim`]).
///
/// ```no_run
/// # fn run(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), onde_sph::FluidError> {
/// let (params, particles) = onde_sph::setup::dam_break(8_000);
/// let mut fluid = onde_sph::Fluid::new(device, queue, params, &particles)?;
/// fluid.relax(); // once, before the first frame: submits on its own
/// loop {
///     let mut encoder = device.create_command_encoder(&Default::default());
///     fluid.step(&mut encoder, 1.0 / 60.0); // records, blocks on nothing
///     queue.submit([encoder.finish()]);
///     fluid.fetch_timings(); // after every submission
/// #   break;
/// }
/// # Ok(()) }
/// ```
pub struct Fluid {
    device: wgpu::Device,
    queue: wgpu::Queue,
    params: FluidParams,
    derived: DerivedParams,
    /// The capacity: every buffer's particle count and every dispatch's
    /// thread count (the passes stop at the living count on the GPU).
    n: u32,
    /// Particles may come and go ([`Fluid::flows`]).
    flowing: bool,
    /// The emitters' schedule (the CPU backend keeps its own).
    runs: EmitterRuns,
    sinks: Vec<Aabb>,
    /// Whether a sub-step has built the grid `dfsph::emit` tests against.
    grid_ready: bool,
    initial_population: Population,
    /// DFSPH: `dfsph::emit` and the frame's points.
    emit: Option<EmitPass>,
    buffers: Buffers,
    pipelines: Pipelines,
    bind_group: wgpu::BindGroup,
    sort: RadixSort,
    sort_binding: SortBinding,
    colliders: Vec<Collider>,
    pointer: Option<Pointer>,
    slot_cursor: u32,
    time: f64,
    timer: Option<PassTimer>,
    dfsph: Option<Dfsph>,
    bodies: BodyCoupling,
    /// Diffuse particles (foam, spray, bubbles), when turned on.
    foam: Option<Foam>,
    /// Dynamic offset of the last sub-step's parameters.
    last_offset: u32,
    /// The CPU backend, where the sub-steps run on the CPU ([`Sim::Cpu`]);
    /// the GPU passes are then never recorded.
    cpu: Option<Box<CpuFluid>>,
}

impl Fluid {
    /// A fluid of `particles` with `params` on `device`, stepped by the
    /// GPU's compute passes ([`Sim::Gpu`]): checks the parameters, the
    /// particles and the device's limits, then builds the buffers and
    /// pipelines.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: FluidParams,
        particles: &[Particle],
    ) -> Result<Self, FluidError> {
        Self::with_sim(device, queue, params, particles, Sim::Gpu)
    }

    /// As [`Fluid::new`], stepped where `sim` says: [`Sim::Auto`] is the
    /// CPU backend on a software rasterizer and the GPU elsewhere
    /// ([`Fluid::sim`] tells which). The API is the same either way; on the
    /// CPU the renderers' buffers are written once a frame.
    pub fn with_sim(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: FluidParams,
        particles: &[Particle],
        sim: Sim,
    ) -> Result<Self, FluidError> {
        let cpu = match sim.resolve(&device.adapter_info()) {
            Sim::Cpu => Some(Box::new(CpuFluid::new(params, particles)?)),
            _ => None,
        };
        let derived = params.derive()?;
        validate_particles(&params, particles)?;
        let capacity = crate::validate::capacity(&params, particles.len())?;
        check_device(&device.limits(), &params, &derived, capacity)?;
        let n = capacity as u32;
        let df = params.solver == Solver::Dfsph;
        let flowing = crate::validate::flows(&params, particles.len());
        let buffers = Buffers::new(device, &derived, particles, n, df);
        let (layout, bind_group) = buffers.bind(device);
        let pipeline_layout = bindings::pipeline_layout(device, "sph", &[&layout]);
        let pipe = |k| compute_pipeline(device, &pipeline_layout, k);
        let pipelines = Pipelines {
            hash: pipe(&shaders::HASH),
            ranges: pipe(&shaders::RANGES),
            reorder: pipe(&shaders::REORDER),
            density: pipe(&shaders::DENSITY),
            forces: pipe(&shaders::FORCES),
            integrate: pipe(&shaders::INTEGRATE),
        };
        let mut sort = RadixSort::new(device, n);
        sort.prepare(queue, n, derived.key_bits(flowing));
        // the sort's length in `args`, where dfsph::sort_args sets it for a
        // fluid that flows; until then, and for one that does not, all slots
        let sort_binding = {
            let (b, at) = (&buffers, buffers::SORT_DIMS_AT);
            queue.write_buffer(&b.args, at, bytemuck::cast_slice(&sort::dims_words(n)));
            sort.bind_with_dims(device, &b.keys, &b.order, &b.args, at)
        };
        let dfsph = df.then(|| Dfsph::new(device, &layout, &buffers.args, &params, particles, n));
        let emit = df.then(|| EmitPass::new(device, &layout));
        let bodies = BodyCoupling::new(
            device,
            params.solver,
            Inputs {
                params: &buffers.params,
                ext_forces: &buffers.ext_forces,
                order: &buffers.order,
                sorted_pos: &buffers.sorted_pos,
                sorted_vel: &buffers.sorted_vel,
                sorted_state: &buffers.sorted_state,
                sorted_accel: &buffers.sorted_accel,
                cell_start: &buffers.cell_start,
                colliders: &buffers.colliders,
            },
        );
        Ok(Self {
            device: device.clone(),
            queue: queue.clone(),
            params,
            derived,
            n,
            flowing,
            runs: EmitterRuns::default(),
            sinks: Vec::new(),
            grid_ready: false,
            initial_population: Population {
                alive: particles.len() as u32,
                ..Population::default()
            },
            emit,
            buffers,
            pipelines,
            bind_group,
            sort,
            sort_binding,
            colliders: Vec::new(),
            pointer: None,
            slot_cursor: 0,
            time: 0.0,
            timer: PassTimer::new(
                device,
                queue,
                STAGES.len().max(DFSPH_STAGES.len()),
                "sph::timestamps",
            ),
            dfsph,
            bodies,
            foam: None,
            last_offset: 0,
            cpu,
        })
    }

    /// Where the sub-steps run: [`Sim::Gpu`] or [`Sim::Cpu`].
    pub fn sim(&self) -> Sim {
        if self.cpu.is_some() {
            Sim::Cpu
        } else {
            Sim::Gpu
        }
    }

    /// Number of particles alive, as of a recent frame
    /// ([`Fluid::population`]; exactly the count it was made with for a
    /// fluid that does not flow).
    pub fn len(&self) -> usize {
        self.population().alive as usize
    }
    /// Whether no particle is alive.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The parameters in use.
    pub fn params(&self) -> &FluidParams {
        &self.params
    }
    /// The quantities derived from the parameters.
    pub fn derived(&self) -> &DerivedParams {
        &self.derived
    }
    /// Simulated seconds since creation.
    pub fn time(&self) -> f64 {
        self.cpu.as_ref().map_or(self.time, |c| c.time())
    }
    /// Positions, `vec4<f32>` per particle: xyz (m), w = density (kg/m³).
    /// STORAGE | VERTEX, so a renderer can draw from it directly.
    pub fn positions_buffer(&self) -> &wgpu::Buffer {
        &self.buffers.positions
    }
    /// Velocities, `vec4<f32>`: xyz (m/s), w = pressure (Pa).
    pub fn velocities_buffer(&self) -> &wgpu::Buffer {
        &self.buffers.velocities
    }

    /// Changes the parameters that do not shape the particles or the grid
    /// (stiffness, viscosity, gravity, walls, sub-steps...). Spacing,
    /// smoothing ratio, density and container need a new `Fluid`.
    pub fn set_params(&mut self, params: FluidParams) -> Result<(), FluidError> {
        let derived = crate::params::live_change(&self.params, &params)?;
        if let Some(cpu) = &mut self.cpu {
            cpu.set_params(params)?;
        }
        self.params = params;
        self.derived = derived;
        Ok(())
    }

    /// Replaces the solid colliders; they are used from the next `step` on.
    pub fn set_colliders(&mut self, colliders: &[Collider]) -> Result<(), FluidError> {
        validate_colliders(colliders)?;
        crate::validate::validate_collider_room(colliders.len(), self.sinks.len())?;
        if let Some(cpu) = &mut self.cpu {
            cpu.set_colliders(colliders)?;
        }
        self.colliders = colliders.to_vec();
        Ok(())
    }

    /// Sets or clears the interaction pointer.
    pub fn set_pointer(&mut self, pointer: Option<Pointer>) -> Result<(), FluidError> {
        validate_pointer(&pointer)?;
        if let Some(cpu) = &mut self.cpu {
            cpu.set_pointer(pointer)?;
        }
        self.pointer = pointer;
        Ok(())
    }

    /// Per-particle external forces (N), in input order; they stay until
    /// replaced. An empty slice clears them.
    pub fn set_external_forces(&mut self, forces: &[Vec3]) -> Result<(), FluidError> {
        crate::validate::validate_forces_still(self.flowing, forces)?;
        validate_forces(forces, self.n as usize)?;
        if let Some(cpu) = &mut self.cpu {
            return cpu.set_external_forces(forces);
        }
        let data = if forces.is_empty() {
            vec![[0.0f32; 4]; self.n as usize]
        } else {
            vec4s(forces.iter().map(|f| (*f, 0.0)))
        };
        self.queue
            .write_buffer(&self.buffers.ext_forces, 0, bytemuck::cast_slice(&data));
        Ok(())
    }

    /// The pass names of a sub-step of the running solver, in order.
    pub fn stages(&self) -> &'static [&'static str] {
        match self.dfsph {
            Some(_) => &DFSPH_STAGES,
            None => &STAGES,
        }
    }

    /// The passes of a sub-step of the running solver, in order.
    pub fn stage_order(&self) -> &'static [Stage] {
        match self.dfsph {
            Some(_) => &Stage::DFSPH,
            None => &Stage::WCSPH,
        }
    }

    /// What the solves of a recent frame did (DFSPH only), read back
    /// without stalling; `None` until the first read-back arrives.
    pub fn solver_stats(&self) -> Option<SolverStats> {
        if let Some(cpu) = &self.cpu {
            return cpu.solver_stats();
        }
        self.dfsph.as_ref()?.stats.latest()
    }

    /// DFSPH: iterations recorded per solve in the last frame, [divergence,
    /// density]: the cap the solves ran under (at most `max_iterations`).
    pub fn recorded_iterations(&self) -> Option<[u32; 2]> {
        if let Some(cpu) = &self.cpu {
            return cpu.recorded_iterations();
        }
        Some(self.dfsph.as_ref()?.recorded)
    }

    /// Turns the diffuse particles (foam, spray, bubbles) on with
    /// `settings`, or off with `None`. New settings start an empty ring.
    pub fn set_foam(&mut self, settings: Option<FoamSettings>) -> Result<(), FluidError> {
        let Some(settings) = settings else {
            self.foam = None;
            if let Some(cpu) = &mut self.cpu {
                cpu.set_foam(None)?;
            }
            return Ok(());
        };
        settings.validate()?;
        if let Some(cpu) = &mut self.cpu {
            cpu.set_foam(Some(settings))?;
        }
        if self.foam.as_ref().is_some_and(|f| f.settings == settings) {
            return Ok(());
        }
        let b = &self.buffers;
        self.foam = Some(Foam::new(
            &self.device,
            settings,
            foam::Inputs {
                params: &b.params,
                sorted_pos: &b.sorted_pos,
                sorted_vel: &b.sorted_vel,
                cell_start: &b.cell_start,
            },
        ));
        Ok(())
    }

    /// One frame of the diffuse particles, `dt` seconds, against the fluid
    /// as its last sub-step left it ([`Fluid::step`] runs it; tests run it
    /// alone). Returns the parameters used, if foam is on and on the GPU
    /// (the CPU backend runs its foam inside its step).
    pub fn encode_foam(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        dt: f32,
    ) -> Option<FoamParams> {
        if self.cpu.is_some() {
            return None;
        }
        let foam = self.foam.as_mut()?;
        let fp = foam.next_params(self.params.gravity, dt);
        foam.encode(
            &self.queue,
            encoder,
            self.last_offset,
            &fp,
            self.n,
            Self::groups,
        );
        Some(fp)
    }

    /// The diffuse particles' buffers for drawing (positions with life
    /// left in w, velocities with the kind in w) and their slot count.
    pub fn foam_buffers(&self) -> Option<(&wgpu::Buffer, &wgpu::Buffer, u32)> {
        let f = self.foam.as_ref()?;
        Some((&f.positions, &f.velocities, f.settings.capacity))
    }

    /// Call after submitting a frame: starts reading its stage timings and
    /// solver statistics (DFSPH takes its next time step from them).
    pub fn fetch_timings(&mut self) {
        if let Some(t) = &mut self.timer {
            t.fetch();
        }
        if let Some(d) = &mut self.dfsph {
            d.stats.fetch();
        }
        self.bodies.fetch();
    }

    /// What the fluid gave the coupled colliders (the dynamic bodies, the
    /// head of the list) in the newest frame read back since the last call:
    /// always the previous frame's, waiting for its read-back if the GPU is
    /// still on it (so a caller that runs ahead gets the same physics).
    pub fn body_forces(&self) -> Option<BodyForces> {
        if let Some(cpu) = &self.cpu {
            return cpu.body_forces();
        }
        self.bodies.take()
    }

    /// Milliseconds per stage ([`Fluid::stages`] order): on the GPU, of one
    /// sub-step of a recent frame (`None` where the adapter has no
    /// timestamp queries); on the CPU, the wall clock's mean over the last
    /// frame's sub-steps.
    pub fn stage_timings(&self) -> Option<Vec<f32>> {
        if let Some(cpu) = &self.cpu {
            return cpu.stage_timings();
        }
        let mut ms = self.timer.as_ref()?.latest()?;
        ms.truncate(self.stages().len());
        Some(ms)
    }
}
