//! The GPU fluid: buffers, pipelines and the frame of passes.

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::dfsph::{DFSPH_STAGES, DfsphPipelines};
use crate::gpu_types::{GpuCollider, GpuSolverHead, MAX_NEIGHBOURS, SimParams};
use crate::params::substeps;
use crate::shaders::{self, compute_pipeline};
use crate::solver_stats::{HEAD_BYTES, SolverStats, StatsReadback};
use crate::sort::{self, RadixSort, SortBinding};
use crate::timing::PassTimer;
use crate::{
    Collider, DerivedParams, FluidError, FluidParams, MAX_COLLIDERS, MAX_SUBSTEPS, Particle,
    ParticleState, Pointer, Solver,
};

/// The passes of one WCSPH sub-step, in order; also the GPU timing labels.
/// DFSPH's are [`DFSPH_STAGES`]; [`Fluid::stages`] gives the running one's.
pub const STAGES: [&str; 7] = [
    "hash",
    "sort",
    "ranges",
    "reorder",
    "density",
    "forces",
    "integrate",
];

const WG: u32 = 64;
const SLOT: u64 = 256;
const MAX_GROUPS_X: u32 = 65535;
/// Storage buffers bound by the sph and dfsph passes (`shaders/sph/common.wgsl`,
/// `shaders/dfsph/common.wgsl`); the solver's control passes bind one more.
const STORAGE_BINDINGS: u32 = 15;

/// Internal buffers of the last sub-step, read back for tests.
#[derive(Clone, Debug, Default)]
pub struct DebugState {
    pub keys: Vec<u32>,
    pub order: Vec<u32>,
    /// First sorted slot with key >= c, for every cell c and one past.
    pub cell_start: Vec<u32>,
    /// (density, pressure) per sorted slot.
    pub sorted_state: Vec<[f32; 2]>,
    /// Acceleration per sorted slot (DFSPH: the non-pressure part).
    pub sorted_accel: Vec<[f32; 4]>,
    /// DFSPH: neighbour counts then lists (see `shaders/dfsph/common.wgsl`).
    pub neighbours: Vec<u32>,
    /// DFSPH: alpha, source, kappa sums (divergence, density) per sorted slot.
    pub sorted_solver: Vec<[f32; 4]>,
    /// DFSPH: velocities per sorted slot after the last solve.
    pub sorted_vel: Vec<[f32; 4]>,
    /// DFSPH: the solver's frame statistics and control blocks.
    pub solver_head: GpuSolverHead,
}

/// What one [`Fluid::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepReport {
    pub substeps: u32,
    pub substep_dt: f32,
    /// Simulated seconds: `substeps * substep_dt`, less than the requested
    /// dt when the sub-step cap bites.
    pub simulated: f32,
}

struct Buffers {
    params: wgpu::Buffer,
    positions: wgpu::Buffer,
    velocities: wgpu::Buffer,
    ext_forces: wgpu::Buffer,
    keys: wgpu::Buffer,
    order: wgpu::Buffer,
    sorted_pos: wgpu::Buffer,
    sorted_vel: wgpu::Buffer,
    sorted_state: wgpu::Buffer,
    sorted_accel: wgpu::Buffer,
    cell_start: wgpu::Buffer,
    colliders: wgpu::Buffer,
    /// DFSPH (16-byte stand-ins for WCSPH): per-particle warm start, the
    /// neighbour lists, per-slot solver state, the solver's control block
    /// and its indirect dispatch arguments.
    warm: wgpu::Buffer,
    neighbours: wgpu::Buffer,
    sorted_solver: wgpu::Buffer,
    solver: wgpu::Buffer,
    args: wgpu::Buffer,
}

struct Pipelines {
    hash: wgpu::ComputePipeline,
    ranges: wgpu::ComputePipeline,
    reorder: wgpu::ComputePipeline,
    density: wgpu::ComputePipeline,
    forces: wgpu::ComputePipeline,
    integrate: wgpu::ComputePipeline,
}

/// An SPH fluid living on the GPU.
pub struct Fluid {
    device: wgpu::Device,
    queue: wgpu::Queue,
    params: FluidParams,
    derived: DerivedParams,
    n: u32,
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
}

/// The DFSPH path's pipelines, control bind group and statistics.
struct Dfsph {
    pipelines: DfsphPipelines,
    ctl_group: wgpu::BindGroup,
    stats: StatsReadback,
    /// Largest speed the time step is chosen from: the last read-back one.
    v_max: f32,
    /// Iterations recorded per solve this frame: [divergence, density].
    recorded: [u32; 2],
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

/// Checks the input particles: finite and inside the container.
pub(crate) fn validate_particles(
    params: &FluidParams,
    particles: &[Particle],
) -> Result<(), FluidError> {
    if particles.is_empty() {
        return Err(FluidError::NoParticles);
    }
    for (index, p) in particles.iter().enumerate() {
        if !(p.position.is_finite() && p.velocity.is_finite()) {
            return Err(FluidError::InvalidParticle {
                index,
                reason: "position and velocity must be finite".into(),
            });
        }
        if !params.container.contains(p.position) {
            return Err(FluidError::InvalidParticle {
                index,
                reason: format!("position {} is outside the container", p.position),
            });
        }
    }
    Ok(())
}

pub(crate) fn validate_colliders(colliders: &[Collider]) -> Result<(), FluidError> {
    if colliders.len() > MAX_COLLIDERS {
        return Err(FluidError::TooManyColliders {
            count: colliders.len(),
            max: MAX_COLLIDERS,
        });
    }
    colliders
        .iter()
        .enumerate()
        .try_for_each(|(i, c)| c.validate(i))
}

pub(crate) fn validate_pointer(pointer: &Option<Pointer>) -> Result<(), FluidError> {
    if let Some(p) = pointer {
        let ok = p.origin.is_finite()
            && p.direction.is_finite()
            && p.direction.length() > 1e-6
            && p.radius.is_finite()
            && p.radius >= 0.0
            && p.strength.is_finite()
            && p.strength.abs() <= 1e4;
        if !ok {
            return Err(FluidError::InvalidParameter {
                name: "pointer",
                value: format!("{p:?}"),
                allowed: "finite origin, non-zero direction, radius >= 0, |strength| <= 10000 m/s²",
            });
        }
    }
    Ok(())
}

/// External forces: none (cleared), or one finite force per particle.
pub(crate) fn validate_forces(forces: &[Vec3], expected: usize) -> Result<(), FluidError> {
    if forces.is_empty() {
        return Ok(());
    }
    if forces.len() != expected {
        return Err(FluidError::ForceCountMismatch {
            count: forces.len(),
            expected,
        });
    }
    match forces.iter().position(|f| !f.is_finite()) {
        Some(index) => Err(FluidError::InvalidParticle {
            index,
            reason: "external force must be finite".into(),
        }),
        None => Ok(()),
    }
}

/// The most particles this device can hold.
pub fn max_particles(limits: &wgpu::Limits) -> usize {
    max_particles_for(limits, Solver::Wcsph)
}

/// The most particles this device can hold with `solver` (DFSPH's
/// neighbour lists take 4 (1 + 64) bytes a particle).
pub fn max_particles_for(limits: &wgpu::Limits, solver: Solver) -> usize {
    let bytes = match solver {
        Solver::Wcsph => 16,
        Solver::Dfsph => 4 * (1 + MAX_NEIGHBOURS as u64),
    };
    let per_buffer = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
        / bytes;
    (per_buffer as usize).min(sort::MAX_LEN as usize)
}

fn check_limit(limit: &'static str, needed: u64, available: u64) -> Result<(), FluidError> {
    if available < needed {
        return Err(FluidError::DeviceLimit {
            limit,
            needed,
            available,
        });
    }
    Ok(())
}

fn vec4s(v: impl Iterator<Item = (Vec3, f32)>) -> Vec<[f32; 4]> {
    v.map(|(a, w)| [a.x, a.y, a.z, w]).collect()
}

impl Fluid {
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: FluidParams,
        particles: &[Particle],
    ) -> Result<Self, FluidError> {
        let derived = params.derive()?;
        validate_particles(&params, particles)?;
        let limits = device.limits();
        let max = max_particles_for(&limits, params.solver);
        if particles.len() > max {
            return Err(FluidError::TooManyParticles {
                count: particles.len(),
                max,
            });
        }
        check_limit(
            "max_storage_buffers_per_shader_stage",
            STORAGE_BINDINGS as u64 + 1,
            limits.max_storage_buffers_per_shader_stage as u64,
        )?;
        check_limit(
            "max_compute_invocations_per_workgroup",
            256,
            limits.max_compute_invocations_per_workgroup as u64,
        )?;
        check_limit(
            "max_storage_buffer_binding_size",
            4 * (derived.num_cells() as u64 + 1),
            limits.max_storage_buffer_binding_size,
        )?;
        let n = particles.len() as u32;

        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let init = |label: &str, contents: &[u8], extra: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: storage | extra,
            })
        };
        let empty = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: storage,
                mapped_at_creation: false,
            })
        };
        let pos = vec4s(particles.iter().map(|p| (p.position, 0.0)));
        let vel = vec4s(particles.iter().map(|p| (p.velocity, 0.0)));
        let n64 = n as u64;
        let df = params.solver == Solver::Dfsph;
        if df {
            check_limit(
                "max_storage_buffer_binding_size",
                4 * n64 * (1 + MAX_NEIGHBOURS as u64),
                limits.max_storage_buffer_binding_size,
            )?;
        }
        let cells = derived.num_cells() as u64;
        // vertex usage lets a renderer draw straight from the particle buffers
        let drawable = wgpu::BufferUsages::VERTEX;
        let buffers = Buffers {
            params: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sph::params"),
                size: SLOT * MAX_SUBSTEPS as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            positions: init("sph::positions", bytemuck::cast_slice(&pos), drawable),
            velocities: init("sph::velocities", bytemuck::cast_slice(&vel), drawable),
            ext_forces: empty("sph::ext_forces", 16 * n64),
            keys: empty("sph::keys", 4 * n64),
            order: empty("sph::order", 4 * n64),
            sorted_pos: empty("sph::sorted_pos", 16 * n64),
            sorted_vel: empty("sph::sorted_vel", 16 * n64),
            sorted_state: empty("sph::sorted_state", 8 * n64),
            sorted_accel: empty("sph::sorted_accel", 16 * n64),
            cell_start: empty("sph::cell_start", 4 * (cells + 1)),
            colliders: empty(
                "sph::colliders",
                (size_of::<GpuCollider>() * MAX_COLLIDERS) as u64,
            ),
            warm: empty("dfsph::warm", if df { 16 * n64 } else { 16 }),
            neighbours: empty(
                "dfsph::neighbours",
                if df {
                    4 * n64 * (1 + MAX_NEIGHBOURS as u64)
                } else {
                    16
                },
            ),
            sorted_solver: empty("dfsph::sorted_solver", if df { 16 * n64 } else { 16 }),
            solver: empty("dfsph::solver", HEAD_BYTES + 8 * n64.div_ceil(WG as u64)),
            args: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("dfsph::args"),
                size: 32,
                usage: storage | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
        };

        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: true,
                min_binding_size: wgpu::BufferSize::new(size_of::<SimParams>() as u64),
            },
            count: None,
        }];
        entries.extend((1..=STORAGE_BINDINGS).map(|b| sort::storage(b, false)));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sph"),
            entries: &entries,
        });
        let b = &buffers;
        let resources = [
            &b.positions,
            &b.velocities,
            &b.ext_forces,
            &b.keys,
            &b.order,
            &b.sorted_pos,
            &b.sorted_vel,
            &b.sorted_state,
            &b.sorted_accel,
            &b.cell_start,
            &b.colliders,
            &b.warm,
            &b.neighbours,
            &b.sorted_solver,
            &b.solver,
        ];
        let mut group_entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &b.params,
                offset: 0,
                size: wgpu::BufferSize::new(size_of::<SimParams>() as u64),
            }),
        }];
        group_entries.extend(
            resources
                .iter()
                .enumerate()
                .map(|(i, buf)| wgpu::BindGroupEntry {
                    binding: i as u32 + 1,
                    resource: buf.as_entire_binding(),
                }),
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sph"),
            layout: &layout,
            entries: &group_entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sph"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipe = |k| compute_pipeline(device, &pipeline_layout, k);
        let pipelines = Pipelines {
            hash: pipe(&shaders::HASH),
            ranges: pipe(&shaders::RANGES),
            reorder: pipe(&shaders::REORDER),
            density: pipe(&shaders::DENSITY),
            forces: pipe(&shaders::FORCES),
            integrate: pipe(&shaders::INTEGRATE),
        };
        let dfsph = df.then(|| {
            let ctl_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("dfsph::ctl"),
                entries: &[sort::storage(0, false)],
            });
            let ctl_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("dfsph::ctl"),
                layout: &ctl_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffers.args.as_entire_binding(),
                }],
            });
            let ctl_pipeline_layout =
                device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("dfsph::ctl"),
                    bind_group_layouts: &[Some(&layout), Some(&ctl_layout)],
                    immediate_size: 0,
                });
            Dfsph {
                pipelines: DfsphPipelines::new(device, &pipeline_layout, &ctl_pipeline_layout),
                ctl_group,
                stats: StatsReadback::new(device),
                v_max: particles
                    .iter()
                    .map(|p| p.velocity.length())
                    .fold(0.0, f32::max),
                recorded: recorded_iterations(None, &params),
            }
        });
        let mut sort = RadixSort::new(device, n);
        sort.prepare(queue, n, derived.key_bits());
        let sort_binding = sort.bind(device, &buffers.keys, &buffers.order);
        Ok(Self {
            device: device.clone(),
            queue: queue.clone(),
            params,
            derived,
            n,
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
        })
    }

    pub fn len(&self) -> usize {
        self.n as usize
    }
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    pub fn params(&self) -> &FluidParams {
        &self.params
    }
    pub fn derived(&self) -> &DerivedParams {
        &self.derived
    }
    /// Simulated seconds since creation.
    pub fn time(&self) -> f64 {
        self.time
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
        let derived = params.derive()?;
        let p = &self.params;
        let fixed = [
            (
                "particle_spacing",
                p.particle_spacing == params.particle_spacing,
            ),
            (
                "smoothing_ratio",
                p.smoothing_ratio == params.smoothing_ratio,
            ),
            ("rest_density", p.rest_density == params.rest_density),
            ("container", p.container == params.container),
            ("solver", p.solver == params.solver),
        ];
        if let Some((name, _)) = fixed.iter().find(|(_, same)| !same) {
            return Err(FluidError::NeedsRebuild { name });
        }
        self.params = params;
        self.derived = derived;
        Ok(())
    }

    /// Replaces the solid colliders; they are used from the next `step` on.
    pub fn set_colliders(&mut self, colliders: &[Collider]) -> Result<(), FluidError> {
        validate_colliders(colliders)?;
        self.colliders = colliders.to_vec();
        Ok(())
    }

    /// Sets or clears the interaction pointer.
    pub fn set_pointer(&mut self, pointer: Option<Pointer>) -> Result<(), FluidError> {
        validate_pointer(&pointer)?;
        self.pointer = pointer;
        Ok(())
    }

    /// Per-particle external forces (N), in input order; they stay until
    /// replaced. An empty slice clears them.
    pub fn set_external_forces(&mut self, forces: &[Vec3]) -> Result<(), FluidError> {
        validate_forces(forces, self.n as usize)?;
        let data = if forces.is_empty() {
            vec![[0.0f32; 4]; self.n as usize]
        } else {
            vec4s(forces.iter().map(|f| (*f, 0.0)))
        };
        self.queue
            .write_buffer(&self.buffers.ext_forces, 0, bytemuck::cast_slice(&data));
        Ok(())
    }

    /// Sub-steps `step(dt)` would take, and their length: WCSPH's acoustic
    /// bound, or DFSPH's λ s / v_max from the last read-back largest speed,
    /// raised by what gravity can add in the frame.
    pub fn substeps_for(&self, dt: f32) -> (u32, f32) {
        substeps(dt, self.substep_bound(dt), self.params.max_substeps)
    }

    /// The longest sub-step a frame of `dt` may take now (s).
    pub fn substep_bound(&self, dt: f32) -> f32 {
        let v_max = self.dfsph.as_ref().map_or(0.0, |d| d.v_max);
        self.derived.substep_bound(v_max, dt)
    }

    /// The pass names of a sub-step of the running solver, in order.
    pub fn stages(&self) -> &'static [&'static str] {
        match self.dfsph {
            Some(_) => &DFSPH_STAGES,
            None => &STAGES,
        }
    }

    /// What the solves of a recent frame did (DFSPH only), read back
    /// without stalling; `None` until the first read-back arrives.
    pub fn solver_stats(&self) -> Option<SolverStats> {
        self.dfsph.as_ref()?.stats.latest()
    }

    /// DFSPH: iterations recorded per solve in the last frame, [divergence,
    /// density]: the cap the solves ran under (at most `max_iterations`).
    pub fn recorded_iterations(&self) -> Option<[u32; 2]> {
        Some(self.dfsph.as_ref()?.recorded)
    }

    /// Records one frame of `dt` seconds into `encoder`: as many sub-steps
    /// as the stability bound asks, each the full pass sequence of
    /// [`STAGES`]. Submit the encoder before the next `step`'s uniforms
    /// would overwrite these (at most 64 sub-steps per submission).
    pub fn step(&mut self, encoder: &mut wgpu::CommandEncoder, dt: f32) -> StepReport {
        if let Some(d) = &mut self.dfsph {
            let stats = d.stats.latest();
            if let Some(stats) = stats {
                d.v_max = stats.max_speed;
            }
            d.recorded = recorded_iterations(stats.as_ref(), &self.params);
        }
        let (count, sub_dt) = self.substeps_for(dt);
        if count == 0 {
            return StepReport::default();
        }
        if self.slot_cursor + count > MAX_SUBSTEPS {
            self.slot_cursor = 0;
        }
        let first = self.slot_cursor;
        self.slot_cursor += count;

        let gpu: Vec<GpuCollider> = self.colliders.iter().map(GpuCollider::from).collect();
        if !gpu.is_empty() {
            self.queue
                .write_buffer(&self.buffers.colliders, 0, bytemuck::cast_slice(&gpu));
        }
        let mut bytes = vec![0u8; (SLOT * count as u64) as usize];
        for s in 0..count {
            let mut sp = SimParams::new(
                &self.params,
                &self.derived,
                self.n,
                self.colliders.len() as u32,
                self.pointer,
            );
            sp.dt = sub_dt;
            sp.max_speed = self.derived.speed_cap(sub_dt);
            sp.substep_alpha = (s + 1) as f32 / count as f32;
            if let Some(d) = &self.dfsph {
                sp.max_iterations = d.recorded[0];
                sp.max_iterations_density = d.recorded[1];
            }
            let at = (s as u64 * SLOT) as usize;
            bytes[at..at + size_of::<SimParams>()].copy_from_slice(bytemuck::bytes_of(&sp));
        }
        self.queue
            .write_buffer(&self.buffers.params, first as u64 * SLOT, &bytes);
        let timed = self.timer.as_ref().is_some_and(|t| t.can_time());
        if self.dfsph.is_some() {
            // the frame's statistics restart; the control blocks are reset
            // by each solve's warm start
            let frame_stats = size_of::<crate::gpu_types::GpuFrameStats>() as u64;
            encoder.clear_buffer(&self.buffers.solver, 0, Some(frame_stats));
        }
        for s in 0..count {
            let offset = ((first + s) as u64 * SLOT) as u32;
            match &self.dfsph {
                Some(d) => self.encode_dfsph_substep(encoder, d, offset, timed && s == 0),
                None => self.encode_substep(encoder, offset, timed && s == 0),
            }
        }
        if timed && let Some(timer) = &mut self.timer {
            timer.finish(encoder);
        }
        if let Some(d) = &mut self.dfsph {
            d.stats.copy(encoder, &self.buffers.solver);
        }
        // colliders rest from now on unless moved again
        for c in &mut self.colliders {
            c.prev_center = c.center;
            c.velocity = Vec3::ZERO;
        }
        let simulated = count as f32 * sub_dt;
        self.time += simulated as f64;
        StepReport {
            substeps: count,
            substep_dt: sub_dt,
            simulated,
        }
    }

    fn groups(threads: u32) -> (u32, u32) {
        let groups = threads.div_ceil(WG);
        let x = groups.min(MAX_GROUPS_X);
        (x, groups.div_ceil(x))
    }

    fn timestamps(
        &self,
        timed: bool,
        stage: usize,
    ) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.timer
            .as_ref()
            .filter(|_| timed)
            .map(|t| t.compute_writes(stage))
    }

    fn pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        stage: usize,
        pipeline: &wgpu::ComputePipeline,
        offset: u32,
        timed: bool,
    ) {
        // ranges runs over cells (and one past), the rest over particles
        let threads = if stage == 2 {
            self.derived.num_cells() + 1
        } else {
            self.n
        };
        let (x, y) = Self::groups(threads);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(self.stages()[stage]),
            timestamp_writes: self.timestamps(timed, stage),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &[offset]);
        pass.dispatch_workgroups(x, y, 1);
    }

    /// hash → sort → ranges → reorder → neighbours → density (ρ, α) →
    /// divergence solve → viscosity (non-pressure forces) → density solve →
    /// integrate. Each solve is one compute pass: its warm start, then the
    /// recorded number of (error, check, update), the error and update
    /// dispatched indirectly with counts the check sets to zero once the
    /// error is met, and a last error and check.
    fn encode_dfsph_substep(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Dfsph,
        offset: u32,
        timed: bool,
    ) {
        let p = &self.pipelines;
        let dp = &d.pipelines;
        self.pass(encoder, 0, &p.hash, offset, timed);
        self.sort
            .encode(encoder, &self.sort_binding, self.timestamps(timed, 1));
        self.pass(encoder, 2, &p.ranges, offset, timed);
        self.pass(encoder, 3, &p.reorder, offset, timed);
        self.pass(encoder, 4, &dp.neighbours, offset, timed);
        self.pass(encoder, 5, &dp.density, offset, timed);
        self.encode_solve(encoder, d, 0, 6, offset, timed);
        self.pass(encoder, 7, &dp.viscosity, offset, timed);
        self.encode_solve(encoder, d, 1, 8, offset, timed);
        self.pass(encoder, 9, &dp.integrate, offset, timed);
    }

    fn encode_solve(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Dfsph,
        solve: usize,
        stage: usize,
        offset: u32,
        timed: bool,
    ) {
        let dp = &d.pipelines;
        let (x, y) = Self::groups(self.n);
        let args = 16 * solve as u64;
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(DFSPH_STAGES[stage]),
            timestamp_writes: self.timestamps(timed, stage),
        });
        pass.set_bind_group(0, &self.bind_group, &[offset]);
        pass.set_bind_group(1, &d.ctl_group, &[]);
        pass.set_pipeline(&dp.warm_start[solve]);
        pass.dispatch_workgroups(x, y, 1);
        let iterations = d.recorded[solve];
        for it in 0..=iterations {
            pass.set_pipeline(&dp.error[solve]);
            pass.dispatch_workgroups_indirect(&self.buffers.args, args);
            pass.set_pipeline(&dp.check[solve]);
            pass.dispatch_workgroups(1, 1, 1);
            if it < iterations {
                pass.set_pipeline(&dp.pressure_solve[solve]);
                pass.dispatch_workgroups_indirect(&self.buffers.args, args);
            }
        }
    }

    /// hash → sort → ranges → reorder → density → forces → integrate.
    fn encode_substep(&self, encoder: &mut wgpu::CommandEncoder, offset: u32, timed: bool) {
        let p = &self.pipelines;
        self.pass(encoder, 0, &p.hash, offset, timed);
        self.sort
            .encode(encoder, &self.sort_binding, self.timestamps(timed, 1));
        self.pass(encoder, 2, &p.ranges, offset, timed);
        self.pass(encoder, 3, &p.reorder, offset, timed);
        self.pass(encoder, 4, &p.density, offset, timed);
        self.pass(encoder, 5, &p.forces, offset, timed);
        self.pass(encoder, 6, &p.integrate, offset, timed);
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
    }

    /// GPU milliseconds per stage ([`Fluid::stages`] order) of one sub-step
    /// of a recent frame; `None` where the adapter has no timestamp queries.
    pub fn stage_timings(&self) -> Option<Vec<f32>> {
        let mut ms = self.timer.as_ref()?.latest()?;
        ms.truncate(self.stages().len());
        Some(ms)
    }

    /// Blocking read-back of every particle, in input order.
    pub fn read_particles(&self) -> Result<Vec<ParticleState>, FluidError> {
        let pos: Vec<[f32; 4]> = self.read(&self.buffers.positions)?;
        let vel: Vec<[f32; 4]> = self.read(&self.buffers.velocities)?;
        Ok(pos
            .iter()
            .zip(&vel)
            .map(|(p, v)| ParticleState {
                position: Vec3::new(p[0], p[1], p[2]),
                velocity: Vec3::new(v[0], v[1], v[2]),
                density: p[3],
                pressure: v[3],
            })
            .collect())
    }

    /// Blocking read-back of the internal buffers (tests compare them with
    /// the CPU twin stage by stage).
    pub fn read_debug(&self) -> Result<DebugState, FluidError> {
        let b = &self.buffers;
        let head: Vec<u8> = self.read(&b.solver)?;
        Ok(DebugState {
            keys: self.read(&b.keys)?,
            order: self.read(&b.order)?,
            cell_start: self.read(&b.cell_start)?,
            sorted_state: self.read(&b.sorted_state)?,
            sorted_accel: self.read(&b.sorted_accel)?,
            neighbours: self.read(&b.neighbours)?,
            sorted_solver: self.read(&b.sorted_solver)?,
            sorted_vel: self.read(&b.sorted_vel)?,
            solver_head: bytemuck::pod_read_unaligned(&head[..HEAD_BYTES as usize]),
        })
    }

    fn read<T: bytemuck::Pod>(&self, buffer: &wgpu::Buffer) -> Result<Vec<T>, FluidError> {
        read_buffer(&self.device, &self.queue, buffer)
    }
}

/// Copies `buffer` (COPY_SRC) to the CPU, waiting for the GPU.
pub fn read_buffer<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
) -> Result<Vec<T>, FluidError> {
    let size = buffer.size();
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("read-back"),
    });
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| FluidError::ReadBack(e.to_string()))?;
    rx.recv()
        .map_err(|e| FluidError::ReadBack(e.to_string()))?
        .map_err(|e| FluidError::ReadBack(e.to_string()))?;
    let data = {
        let view = staging
            .slice(..)
            .get_mapped_range()
            .map_err(|e| FluidError::ReadBack(e.to_string()))?;
        bytemuck::cast_slice(&view).to_vec()
    };
    staging.unmap();
    Ok(data)
}
