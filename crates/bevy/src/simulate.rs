//! The fluid in Bevy's render world, on Bevy's own device and queue: made
//! (or changed) from the extracted volume in `Render`'s prepare step,
//! stepped by Bevy's virtual clock in the `RenderGraph` schedule before
//! the cameras draw, its read-backs started after the frame's submission.

use std::time::Instant;

use bevy::prelude::*;
use bevy::render::renderer::{PendingCommandBuffers, RenderDevice, RenderQueue};
use onde_sph::{Collider, Fluid, FluidError, FluidParams, FoamSettings, Sim, StepReport};

use crate::bridge::Bridge;
use onde_engine::fluid::budget::{MAX_FRAME_DT, SubstepBudget, substep_ms};
use onde_engine::fluid::build::default_capacity;
use onde_engine::fluid::{fill_blocks, relaxed_fluid};

use crate::components::{FluidPace, FluidStats, FluidVolume};
use crate::extract::ExtractedFluid;
use crate::probe::DensityProbe;

/// The render world's fluid.
#[derive(Resource)]
pub struct FluidRender {
    /// Where the sub-steps run ([`crate::OndePlugin::sim`]).
    pub sim: Sim,
    pub fluid: Option<Fluid>,
    /// The volume the fluid was made from.
    source: Option<(Entity, FluidVolume)>,
    /// Why the last change asked for was refused.
    error: Option<String>,
    /// Warnings already logged (once each).
    warned: Vec<String>,
    probe: DensityProbe,
    stepped: Option<StepReport>,
    /// Sub-steps a slow frame may take ([`FluidPace::RealTime`]).
    budget: SubstepBudget,
    /// Wall time of the last frame's step (ms).
    record_ms: f32,
    /// Simulated seconds the fluid could take in a frame at its budget.
    capacity: f32,
    /// Whether the last frame was stepped (its read-backs are to start).
    fresh: bool,
    /// Whether a fluid ran: when it goes, the virtual clock is given back
    /// its full speed.
    was_running: bool,
}

impl FluidRender {
    pub fn new(sim: Sim) -> Self {
        Self {
            sim,
            fluid: None,
            source: None,
            error: None,
            warned: Vec::new(),
            probe: DensityProbe::default(),
            stepped: None,
            budget: SubstepBudget::default(),
            record_ms: 0.0,
            capacity: 0.0,
            fresh: false,
            was_running: false,
        }
    }

    fn warn_once(&mut self, message: String) {
        if !self.warned.contains(&message) {
            warn!("{message}");
            self.warned.push(message);
        }
    }

    fn refuse(&mut self, what: &str, e: impl std::fmt::Display) {
        let message = format!("onde: {what}: {e}");
        if self.error.as_ref() != Some(&message) {
            error!("{message}");
        }
        self.error = Some(message);
    }
}

/// A fluid for `volume`: its blocks filled at the rest spacing, less what
/// lies in the colliders, the colliders set, the lattice relaxed (unless
/// the volume says not to): the engine's own `build_fluid` pieces.
pub fn build(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    volume: &FluidVolume,
    colliders: &[Collider],
    sim: Sim,
) -> Result<Fluid, FluidError> {
    let particles = fill_blocks(&volume.blocks, volume.params.particle_spacing, colliders);
    let mut params = volume.params;
    // room for the emitters, as the engine gives a level
    if params.max_particles == 0 && !volume.emitters.is_empty() {
        let spacing = params.particle_spacing;
        params.max_particles = default_capacity(&volume.emitters, spacing, particles.len()).0;
    }
    let mut fluid = if volume.relax {
        relaxed_fluid(device, queue, params, &particles, colliders, sim)?
    } else {
        let mut fluid = Fluid::with_sim(device, queue, params, &particles, sim)?;
        fluid.set_colliders(colliders)?;
        fluid
    };
    fluid.set_sinks(&volume.sinks)?;
    fluid.set_emitters(&volume.emitters)?;
    if volume.foam {
        fluid.set_foam(Some(FoamSettings::default()))?;
    }
    Ok(fluid)
}

/// Makes, changes or drops the fluid as the volume asks, then gives it the
/// frame's colliders and pointer. A change that fails changes nothing: the
/// running fluid runs on and the error is reported in [`FluidStats`].
pub fn prepare_fluid(
    mut state: ResMut<FluidRender>,
    frame: Res<ExtractedFluid>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let state = &mut *state;
    if frame.ignored_volumes > 0 {
        state.warn_once(format!(
            "onde: {} FluidVolume(s) beyond the first are ignored (one fluid per world)",
            frame.ignored_volumes
        ));
    }
    if frame.ignored_colliders > 0 {
        state.warn_once(format!(
            "onde: {} FluidCollider(s) beyond the first {} are ignored",
            frame.ignored_colliders,
            onde_sph::MAX_COLLIDERS
        ));
    }
    let Some((entity, volume)) = &frame.volume else {
        if state.source.take().is_some() {
            state.fluid = None;
            state.error = None;
            state.probe.reset();
        }
        return;
    };
    let changed = state
        .source
        .as_ref()
        .is_none_or(|(e, v)| e != entity || v != volume);
    if changed {
        let same_water = state.source.as_ref().is_some_and(|(e, v)| {
            e == entity && v.blocks == volume.blocks && v.relax == volume.relax
        });
        let live = match (&mut state.fluid, same_water) {
            (Some(fluid), true) => Some(
                fluid
                    // the capacity the build chose stays
                    .set_params(FluidParams {
                        max_particles: match volume.params.max_particles {
                            0 => fluid.params().max_particles,
                            n => n,
                        },
                        ..volume.params
                    })
                    .and_then(|()| fluid.set_foam(volume.foam.then(FoamSettings::default)))
                    .and_then(|()| fluid.set_sinks(&volume.sinks))
                    .and_then(|()| fluid.set_emitters(&volume.emitters)),
            ),
            _ => None,
        };
        match live {
            Some(Ok(())) => state.error = None,
            Some(Err(FluidError::NeedsRebuild { .. })) | None => {
                let device: &wgpu::Device = device.wgpu_device();
                match build(device, &queue, volume, &frame.colliders, state.sim) {
                    Ok(fluid) => {
                        info!(
                            "onde: {} particles, simulated on the {}",
                            fluid.len(),
                            if fluid.sim() == Sim::Cpu {
                                "CPU"
                            } else {
                                "GPU"
                            }
                        );
                        state.fluid = Some(fluid);
                        state.error = None;
                        state.probe.reset();
                    }
                    Err(e) => state.refuse("the FluidVolume was refused", e),
                }
            }
            Some(Err(e)) => state.refuse("the FluidVolume's change was refused", e),
        }
        // asked once: a refused volume is not retried until it changes
        state.source = Some((*entity, volume.clone()));
    }
    let Some(fluid) = &mut state.fluid else {
        return;
    };
    let colliders = fluid.set_colliders(&frame.colliders);
    let pointer = fluid.set_pointer(frame.pointer);
    if let Err(e) = colliders {
        state.refuse("the FluidColliders were refused", e);
    } else if let Err(e) = pointer {
        state.refuse("the FluidPointer was refused", e);
    }
}

/// Records the frame's sub-steps (and the density read-back's copy) ahead
/// of the cameras' passes, which draw the result.
pub fn step_fluid(
    mut state: ResMut<FluidRender>,
    frame: Res<ExtractedFluid>,
    device: Res<RenderDevice>,
    mut pending: ResMut<PendingCommandBuffers>,
) {
    let state = &mut *state;
    let Some(fluid) = &mut state.fluid else {
        state.stepped = None;
        return;
    };
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("onde_bevy::fluid"),
    });
    let dt = frame.dt.max(0.0);
    let plan = match frame.pace {
        FluidPace::Exact => fluid.plan(dt),
        FluidPace::RealTime => {
            let last = state.stepped.map_or(0, |r| r.substeps);
            let cost = substep_ms(
                fluid.stage_timings().as_deref(),
                fluid.sim() == Sim::Cpu,
                state.record_ms,
                last,
            );
            let budget = state.budget.update(frame.real_dt, cost);
            fluid.plan_within(dt.min(MAX_FRAME_DT), budget)
        }
    };
    let t = Instant::now();
    let report = fluid.step_planned(&mut encoder, plan);
    state.record_ms = t.elapsed().as_secs_f32() * 1e3;
    state.stepped = Some(report);
    state.fresh = true;
    // the most the fluid could have simulated this frame at its budget
    state.capacity = (plan.dt * state.budget.0 as f32).min(MAX_FRAME_DT);
    state.probe.record(
        device.wgpu_device(),
        &mut encoder,
        fluid.positions_buffer(),
        fluid.len() as u32,
    );
    pending.push_encoder(encoder, "onde_bevy::fluid");
}

/// After the frame's submission: starts the read-backs, collects those
/// that landed, and hands the statistics and the bodies' forces to the
/// main world.
pub fn after_submit(
    mut state: ResMut<FluidRender>,
    frame: Res<ExtractedFluid>,
    device: Res<RenderDevice>,
    bridge: Res<Bridge>,
) {
    let state = &mut *state;
    let mut shared = bridge.lock();
    let Some(fluid) = &mut state.fluid else {
        shared.stats = FluidStats {
            error: state.error.clone(),
            ..Default::default()
        };
        shared.body_forces.clear();
        shared.rest_density = 0.0;
        if std::mem::take(&mut state.was_running) {
            shared.pace = Some(1.0);
        }
        return;
    };
    state.was_running = true;
    shared.gravity = Vec3::from_array(fluid.params().gravity.to_array());
    shared.rest_density = fluid.params().rest_density;
    if let Some(report) = state.stepped.filter(|_| std::mem::take(&mut state.fresh)) {
        fluid.fetch_timings();
        state.probe.after_submit();
        let _ = device.poll(wgpu::PollType::Poll);
        shared.stats.substeps = report.substeps;
        shared.pace = match frame.pace {
            FluidPace::RealTime if frame.real_dt > 0.0 => {
                Some((state.capacity / frame.real_dt).clamp(0.02, 1.0))
            }
            _ => None,
        };
    }
    state.probe.collect(fluid.params().rest_density);
    let stats = &mut shared.stats;
    stats.running = true;
    stats.sim = Some(fluid.sim());
    stats.particles = fluid.len();
    stats.time = fluid.time();
    stats.error = state.error.clone();
    if let Some(d) = state.probe.latest {
        stats.mean_compression = d.mean_compression;
        stats.max_compression = d.max_compression;
        stats.center_of_mass = d.center_of_mass;
    }
    if let Some(s) = fluid.solver_stats() {
        stats.iterations = s.mean_iterations();
        stats.max_speed = s.max_speed;
    }
    if !frame.bodies.is_empty()
        && let Some(forces) = fluid.body_forces()
    {
        shared.body_forces.push((frame.bodies.clone(), forces));
        // a main world that stopped taking them holds a few at most
        let extra = shared.body_forces.len().saturating_sub(4);
        shared.body_forces.drain(..extra);
    }
}
