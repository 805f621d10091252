//! Two-way coupling with rigid bodies, the fluid's half: the impulse and
//! angular impulse each coupled collider (a dynamic body) received from the
//! fluid in a frame, summed on the GPU (`sph::body_forces`, `sph::body_sum`)
//! and read back through a ring, as the solver's statistics are, but always
//! the previous frame's (see `BodyCoupling::take`). The body
//! side (integration, contacts) is the caller's: the engine uses rapier.

use std::sync::{Arc, Mutex};

use glam::Vec3;

use onde_gpu::bindings;

use crate::layout::{self, Binding};
use crate::shaders::{self, compute_pipeline, compute_pipeline_with};
use crate::{MAX_COLLIDERS, Solver};

/// Workgroups per body of `sph::body_forces` (`BODY_GROUPS` in its shader).
pub const BODY_GROUPS: u32 = 32;
/// Read-back buffers in flight: a frame's impulses are lost only if three
/// earlier ones are still being mapped.
const RING: usize = 3;

/// What the fluid gave one body over a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyImpulse {
    /// Linear impulse (N s).
    pub impulse: Vec3,
    /// Angular impulse about the body's centre (N m s).
    pub angular_impulse: Vec3,
}

/// The impulses of one frame, in coupled-collider order, and the simulated
/// time they were gathered over (s): impulse / `simulated` is the mean force.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyForces {
    /// One impulse per coupled collider, in their order.
    pub bodies: Vec<BodyImpulse>,
    /// Simulated time the impulses were gathered over (s).
    pub simulated: f32,
    /// The fluid's time at the end of that frame (s).
    pub time: f64,
}

impl BodyForces {
    /// From the shader's `[impulse, angular impulse]` pairs of `vec4`s.
    pub fn from_gpu(pairs: &[[f32; 4]], simulated: f32, time: f64) -> Self {
        let v = |a: &[f32; 4]| Vec3::new(a[0], a[1], a[2]);
        Self {
            bodies: pairs
                .chunks_exact(2)
                .map(|p| BodyImpulse {
                    impulse: v(&p[0]),
                    angular_impulse: v(&p[1]),
                })
                .collect(),
            simulated,
            time,
        }
    }
}

struct Slot {
    buffer: wgpu::Buffer,
    busy: Arc<Mutex<bool>>,
    /// Copied this frame, not yet mapped: (bodies, simulated, time).
    pending: Option<(usize, f32, f64)>,
}

/// The coupling passes, their buffers and the read-back ring.
pub(crate) struct BodyCoupling {
    forces: wgpu::ComputePipeline,
    sum: wgpu::ComputePipeline,
    group: wgpu::BindGroup,
    pub impulses: wgpu::Buffer,
    ring: Vec<Slot>,
    /// The newest frame arrived and not yet taken, and the fluid time of
    /// the newest ever arrived (an older frame mapped late is dropped).
    latest: Arc<Mutex<(Option<BodyForces>, f64)>>,
    /// To wait for a read-back still in flight (see `BodyCoupling::take`).
    device: wgpu::Device,
}

/// Bytes of the per-body impulse buffer: two `vec4`s per possible body.
const IMPULSE_BYTES: u64 = 32 * MAX_COLLIDERS as u64;

/// The buffers of the fluid the coupling passes read, at their
/// `shaders/sph/common.wgsl` binding numbers.
pub(crate) struct Inputs<'a> {
    pub params: &'a wgpu::Buffer,
    pub ext_forces: &'a wgpu::Buffer,
    pub order: &'a wgpu::Buffer,
    pub sorted_pos: &'a wgpu::Buffer,
    pub sorted_vel: &'a wgpu::Buffer,
    pub sorted_state: &'a wgpu::Buffer,
    pub sorted_accel: &'a wgpu::Buffer,
    /// The ranges, whose tail holds the living count.
    pub cell_start: &'a wgpu::Buffer,
    pub colliders: &'a wgpu::Buffer,
}

impl BodyCoupling {
    pub fn new(device: &wgpu::Device, solver: Solver, inputs: Inputs) -> Self {
        let usage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let buffer = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let partials = buffer("sph::body_partials", IMPULSE_BYTES * BODY_GROUPS as u64);
        let impulses = buffer("sph::body_impulses", IMPULSE_BYTES);
        // only the bindings these passes use: ten storage buffers fit
        // every adapter, where the whole group's fourteen plus three would not
        let stored = [
            (Binding::ExtForces, inputs.ext_forces),
            (Binding::Order, inputs.order),
            (Binding::SortedPos, inputs.sorted_pos),
            (Binding::SortedVel, inputs.sorted_vel),
            (Binding::SortedState, inputs.sorted_state),
            (Binding::SortedAccel, inputs.sorted_accel),
            (Binding::CellStart, inputs.cell_start),
            (Binding::BodyPartials, &partials),
            (Binding::BodyImpulses, &impulses),
            (Binding::Colliders, inputs.colliders),
        ];
        let (entries, resources) = layout::buffer_group(inputs.params, &stored);
        let layout = bindings::layout(device, "sph::bodies", &entries);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sph::bodies"),
            layout: &layout,
            entries: &resources,
        });
        let pipeline_layout = bindings::pipeline_layout(device, "sph::bodies", &[&layout]);
        let pre_integrated = (solver == Solver::Dfsph) as u8 as f64;
        let ring = (0..RING)
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("sph::body_impulses readback"),
                    size: IMPULSE_BYTES,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                busy: Arc::new(Mutex::new(false)),
                pending: None,
            })
            .collect();
        Self {
            forces: compute_pipeline_with(
                device,
                &pipeline_layout,
                &shaders::BODY_FORCES,
                &[("PRE_INTEGRATED", pre_integrated)],
            ),
            sum: compute_pipeline(device, &pipeline_layout, &shaders::BODY_SUM),
            group,
            impulses,
            ring,
            latest: Arc::new(Mutex::new((None, f64::NEG_INFINITY))),
            device: device.clone(),
        }
    }

    /// At the start of a frame with bodies: the impulses restart from zero.
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.impulses, 0, None);
    }

    /// After a sub-step's integrate: adds what the fluid gave each of the
    /// `bodies` coupled colliders in it.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        offset: u32,
        bodies: u32,
        timestamp_writes: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("sph::body_forces"),
            timestamp_writes,
        });
        pass.set_bind_group(0, &self.group, &layout::sim_params_offsets(offset));
        pass.set_pipeline(&self.forces);
        pass.dispatch_workgroups(BODY_GROUPS, bodies, 1);
        pass.set_pipeline(&self.sum);
        pass.dispatch_workgroups(bodies, 1, 1);
    }

    /// At the end of a frame: copies its impulses into a free read-back
    /// buffer, if one is free.
    pub fn copy(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        bodies: usize,
        simulated: f32,
        time: f64,
    ) {
        let Some(slot) = self
            .ring
            .iter_mut()
            .find(|s| s.pending.is_none() && !*s.busy.lock().unwrap())
        else {
            return;
        };
        encoder.copy_buffer_to_buffer(&self.impulses, 0, &slot.buffer, 0, 32 * bodies as u64);
        *slot.busy.lock().unwrap() = true;
        slot.pending = Some((bodies, simulated, time));
    }

    /// After submitting: starts mapping what was copied.
    pub fn fetch(&mut self) {
        for slot in &mut self.ring {
            let Some((bodies, simulated, time)) = slot.pending.take() else {
                continue;
            };
            let (busy, latest, buffer) =
                (slot.busy.clone(), self.latest.clone(), slot.buffer.clone());
            let bytes = 32 * bodies as u64;
            slot.buffer
                .slice(..bytes)
                .map_async(wgpu::MapMode::Read, move |result| {
                    if result.is_ok() {
                        if let Ok(view) = buffer.slice(..bytes).get_mapped_range() {
                            let pairs: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&view);
                            let forces = BodyForces::from_gpu(&pairs, simulated, time);
                            let mut latest = latest.lock().unwrap();
                            if latest.1 < time {
                                *latest = (Some(forces), time);
                            }
                        }
                        buffer.unmap();
                    }
                    *busy.lock().unwrap() = false;
                });
        }
    }

    /// The newest frame's impulses that arrived since the last call,
    /// waiting for a read-back still in flight first: the bodies then get
    /// the previous frame's forces however far the caller runs ahead of the
    /// GPU. Two frames late, light bodies overshoot and feed the fluid
    /// (a soak that did not wait threw the harbour's planks and took 68
    /// sub-steps a frame).
    pub fn take(&self) -> Option<BodyForces> {
        if self.ring.iter().any(|s| *s.busy.lock().unwrap()) {
            // a lost device shows up in the next submit's error instead
            let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
        }
        self.latest.lock().unwrap().0.take()
    }
}
