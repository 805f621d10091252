//! The GPU fluid: buffers, pipelines and the frame of passes.

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::gpu_types::{GpuCollider, SimParams};
use crate::params::substeps;
use crate::shaders::{self, compute_pipeline};
use crate::sort::{self, RadixSort, SortBinding};
use crate::timing::PassTimer;
use crate::{
    Collider, DerivedParams, FluidError, FluidParams, MAX_COLLIDERS, MAX_SUBSTEPS, Particle,
    ParticleState, Pointer,
};

/// The passes of one sub-step, in order; also the GPU timing labels.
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
/// Storage buffers bound by the sph passes (`shaders/sph/common.wgsl`).
const STORAGE_BINDINGS: u32 = 11;

/// Internal buffers of the last sub-step, read back for tests.
#[derive(Clone, Debug, Default)]
pub struct DebugState {
    pub keys: Vec<u32>,
    pub order: Vec<u32>,
    /// First sorted slot with key >= c, for every cell c and one past.
    pub cell_start: Vec<u32>,
    /// (density, pressure) per sorted slot.
    pub sorted_state: Vec<[f32; 2]>,
    /// Acceleration per sorted slot.
    pub sorted_accel: Vec<[f32; 4]>,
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
}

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
    let per_buffer = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
        / 16;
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
        let max = max_particles(&limits);
        if particles.len() > max {
            return Err(FluidError::TooManyParticles {
                count: particles.len(),
                max,
            });
        }
        check_limit(
            "max_storage_buffers_per_shader_stage",
            STORAGE_BINDINGS as u64,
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
        entries.extend(
            (1..=STORAGE_BINDINGS).map(|binding| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: false },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }),
        );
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
            timer: PassTimer::new(device, queue, STAGES.len(), "sph::timestamps"),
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

    /// Sub-steps `step(dt)` would take, and their length.
    pub fn substeps_for(&self, dt: f32) -> (u32, f32) {
        substeps(dt, self.derived.max_dt, self.params.max_substeps)
    }

    /// Records one frame of `dt` seconds into `encoder`: as many sub-steps
    /// as the stability bound asks, each the full pass sequence of
    /// [`STAGES`]. Submit the encoder before the next `step`'s uniforms
    /// would overwrite these (at most 64 sub-steps per submission).
    pub fn step(&mut self, encoder: &mut wgpu::CommandEncoder, dt: f32) -> StepReport {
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
            sp.substep_alpha = (s + 1) as f32 / count as f32;
            let at = (s as u64 * SLOT) as usize;
            bytes[at..at + size_of::<SimParams>()].copy_from_slice(bytemuck::bytes_of(&sp));
        }
        self.queue
            .write_buffer(&self.buffers.params, first as u64 * SLOT, &bytes);
        let timed = self.timer.as_ref().is_some_and(|t| t.can_time());
        for s in 0..count {
            self.encode_substep(encoder, ((first + s) as u64 * SLOT) as u32, timed && s == 0);
        }
        if timed && let Some(timer) = &mut self.timer {
            timer.finish(encoder);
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
            label: Some(STAGES[stage]),
            timestamp_writes: self.timestamps(timed, stage),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &[offset]);
        pass.dispatch_workgroups(x, y, 1);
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

    /// Call after submitting a frame: starts reading its stage timings.
    pub fn fetch_timings(&mut self) {
        if let Some(t) = &mut self.timer {
            t.fetch();
        }
    }

    /// GPU milliseconds per stage ([`STAGES`] order) of one sub-step of a
    /// recent frame; `None` where the adapter has no timestamp queries.
    pub fn stage_timings(&self) -> Option<[f32; STAGES.len()]> {
        self.timer.as_ref()?.latest()?.try_into().ok()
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
        Ok(DebugState {
            keys: self.read(&b.keys)?,
            order: self.read(&b.order)?,
            cell_start: self.read(&b.cell_start)?,
            sorted_state: self.read(&b.sorted_state)?,
            sorted_accel: self.read(&b.sorted_accel)?,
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
