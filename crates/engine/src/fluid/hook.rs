//! The SPH fluid inside the game: built from each level, stepped by real
//! elapsed time, pushed and pulled by the pointer, drawn from its own GPU
//! buffers, tuned live from an egui panel.

use std::time::Instant;

use onde_sph::{DFSPH_STAGES, Emitter, Fluid, FluidError, FluidParams, Pointer, StepReport};

use super::budget::{MAX_FRAME_DT, SubstepBudget};
use super::build::build_fluid;
use super::controls::{Controls, FrameTimes};
use super::panel::{PanelInput, panel};
use super::spheres::{FluidStyle, SpheresRenderer};
use crate::bodies::{Bodies, advance_bodies};
use crate::hook::{FluidHook, FrameInput, InteractionState, Mode};
use crate::level::Level;
use crate::render::{Backdrop, FrameContext, Layers, Renderer};
use crate::scene::Scene;
use onde_water::{Particles, SceneTextures, WaterConfig, WaterRenderer, WaterStyle, WaterView};

pub struct SphHook {
    device: Option<wgpu::Device>,
    queue: Option<wgpu::Queue>,
    spheres: Option<SpheresRenderer>,
    /// When the held pour began (the fluid's time).
    pour_started: Option<f32>,
    /// The level's emitters as the panel has edited them.
    emitters: Vec<Emitter>,
    surface: Option<WaterRenderer>,
    fluid: Option<Fluid>,
    level: Option<Level>,
    colliders: Vec<onde_sph::Collider>,
    /// The level's rigid bodies, coupled to the fluid both ways.
    bodies: Option<Bodies>,
    pub controls: Controls,
    /// Parameters as the panel edits them; applied at the next update.
    edited: Option<FluidParams>,
    step_once: bool,
    reset: bool,
    pub times: FrameTimes,
    pub error: Option<String>,
    level_request: Option<std::path::PathBuf>,
    /// Sub-steps a frame may take now: lowered while frames are slower than
    /// [`super::budget::TARGET_FRAME_S`], so a slow machine slows the fluid down instead of
    /// spiralling; never above the parameters' `max_substeps`.
    budget: SubstepBudget,
}

impl Default for SphHook {
    fn default() -> Self {
        Self::new(Controls::default())
    }
}

impl SphHook {
    pub fn new(controls: Controls) -> Self {
        Self {
            device: None,
            queue: None,
            spheres: None,
            surface: None,
            fluid: None,
            level: None,
            colliders: Vec::new(),
            bodies: None,
            controls,
            edited: None,
            step_once: false,
            reset: false,
            times: FrameTimes::default(),
            error: None,
            level_request: None,
            budget: SubstepBudget::default(),
            pour_started: None,
            emitters: Vec::new(),
        }
    }

    /// Turns the fluid's diffuse particles on or off as the controls say
    /// (they are drawn with the surface only, so the spheres view skips them).
    fn apply_foam(&mut self) {
        let Some(fluid) = &mut self.fluid else { return };
        let wanted = self.controls.foam && self.controls.surface;
        if wanted != fluid.foam_buffers().is_some() {
            let settings = wanted.then(onde_sph::FoamSettings::default);
            if let Err(e) = fluid.set_foam(settings) {
                self.error = Some(e.to_string());
            }
        }
    }

    /// Replaces the running fluid (tools and tests that build their own).
    pub fn set_fluid(&mut self, fluid: Fluid) {
        self.emitters = fluid.emitters();
        self.fluid = Some(fluid);
    }

    /// The water surface's renderer, once [`FluidHook::init`] ran.
    pub fn surface(&self) -> Option<&WaterRenderer> {
        self.surface.as_ref()
    }

    /// As [`SphHook::surface`], to change its settings.
    pub fn surface_mut(&mut self) -> Option<&mut WaterRenderer> {
        self.surface.as_mut()
    }

    pub fn fluid(&self) -> Option<&Fluid> {
        self.fluid.as_ref()
    }

    pub fn bodies(&self) -> Option<&Bodies> {
        self.bodies.as_ref()
    }

    /// Builds the level's fluid with `params` (the level's own if `None`).
    fn build(&mut self, params: Option<FluidParams>) -> Result<(), FluidError> {
        let (Some(device), Some(queue), Some(level)) = (&self.device, &self.queue, &self.level)
        else {
            return Ok(());
        };
        let mut level = level.clone();
        if let Some(mut p) = params {
            // a level without a capacity gets the default for its new size
            if level.fluid.max_particles == 0 {
                p.max_particles = 0;
            }
            level.fluid = p;
        }
        // particles are placed around the level's colliders as they start,
        // then meet the colliders where they are now
        let scene = Scene::from_level(&level);
        let mut fluid = build_fluid(device, queue, &level, &scene, self.controls.fluid)?;
        fluid.set_colliders(&self.colliders)?;
        log::info!(
            "{}: {} particles, simulated on the {} (--sim {})",
            level.name,
            fluid.len(),
            fluid.sim().name().to_uppercase(),
            self.controls.fluid.sim
        );
        self.emitters = fluid.emitters();
        self.fluid = Some(fluid);
        Ok(())
    }

    /// Changes the parameters the way the panel does: live where the fluid
    /// allows it, by a rebuild where the particles or grid depend on them
    /// (spacing). A refused change leaves the running fluid as it was.
    pub fn apply_params(&mut self, params: FluidParams) -> Result<(), FluidError> {
        let Some(fluid) = &mut self.fluid else {
            return Ok(());
        };
        // a level without a capacity keeps the one its fluid was given
        let mut params = params;
        if self
            .level
            .as_ref()
            .is_some_and(|l| l.fluid.max_particles == 0)
        {
            params.max_particles = fluid.params().max_particles;
        }
        match fluid.set_params(params) {
            Err(FluidError::NeedsRebuild { .. }) => {
                params.validate()?;
                let previous = (self.fluid.take(), self.controls.fluid);
                // an explicit spacing replaces a requested particle count
                self.controls.fluid.particles = None;
                if let Err(e) = self.build(Some(params)) {
                    (self.fluid, self.controls.fluid) = previous;
                    return Err(e);
                }
                Ok(())
            }
            other => other,
        }
    }

    /// Steps the fluid, and the bodies with it, by one frame of `dt` real
    /// seconds; the bodies' new poses are written into `scene`.
    pub fn step(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &mut Scene,
        dt: f32,
        interaction: &InteractionState,
    ) {
        if let Some(p) = self.edited.take()
            && let Err(e) = self.apply_params(p)
        {
            self.error = Some(e.to_string());
        }
        if self.reset {
            self.reset = false;
            let params = self.fluid.as_ref().map(|f| *f.params());
            if let Some(level) = &self.level {
                scene.reset_bodies(level);
            }
            if let Err(e) = self.build(params) {
                self.error = Some(e.to_string());
            }
            self.bodies = self.fluid.as_ref().map(|f| Bodies::new(scene, f.params()));
        }
        let Some(fluid) = &mut self.fluid else {
            return;
        };
        fluid.fetch_timings();
        // collect the read-backs the GPU has finished (never waits): where
        // the last frame is done, the bodies' forces are a frame late, as
        // in headless runs, not two
        if let Some(device) = &self.device {
            let _ = device.poll(wgpu::PollType::Poll);
        }
        self.times.stage_names = fluid.stages();
        self.times.stages = fluid.stage_timings().map(|ms| {
            let mut a = [0.0; DFSPH_STAGES.len()];
            a.iter_mut().zip(ms).for_each(|(a, m)| *a = m);
            a
        });
        self.times.solver = fluid.solver_stats();
        self.colliders = scene.colliders();
        if let Err(e) = fluid.set_colliders(&self.colliders) {
            self.error = Some(e.to_string());
        }
        let pointer = pointer_force(&self.controls, interaction);
        if let Err(e) = fluid.set_pointer(pointer) {
            self.error = Some(e.to_string());
        }
        if fluid.flows() {
            let mut emitters = self.emitters.clone();
            let pour = pouring_ray(interaction)
                .and_then(|ray| super::pour::pour_emitter(fluid.params(), &ray, fluid.time()));
            match (pour, self.pour_started) {
                // a held pour keeps its start, so its schedule runs on
                (Some(p), Some(t)) => emitters.push(Emitter { start: t, ..p }),
                (Some(p), None) => {
                    self.pour_started = Some(p.start);
                    emitters.push(p);
                }
                (None, _) => self.pour_started = None,
            }
            if fluid.emitters() != emitters
                && let Err(e) = fluid.set_emitters(&emitters)
            {
                self.error = Some(e.to_string());
            }
        }
        let running = !self.controls.paused || std::mem::take(&mut self.step_once);
        if !running {
            self.times.report = StepReport::default();
            return;
        }
        // a slow frame: as many sub-steps as fit in the simulation's share
        // of it (halve where a sub-step's cost is not known); a fast one:
        // one more
        let budget = self.budget.update(dt, self.times.substep_ms());
        // one plan for the frame, handed to the bodies and the fluid
        let plan = if self.controls.paused {
            fluid.plan(1.0 / 60.0)
        } else {
            // at most `budget` sub-steps: the fluid runs slower than real time
            fluid.plan_within(dt.clamp(0.0, MAX_FRAME_DT), budget)
        };
        if let Some(bodies) = &mut self.bodies
            && let Err(e) = advance_bodies(fluid, bodies, scene, plan)
        {
            self.error = Some(e.to_string());
        }
        let t = Instant::now();
        self.times.report = fluid.step_planned(encoder, plan);
        self.times.record_ms = t.elapsed().as_secs_f32() * 1e3;
        self.times.on_cpu = fluid.sim() == onde_sph::Sim::Cpu;
    }
}

/// The ray to pour along: the pour key held in interaction mode.
pub fn pouring_ray(i: &InteractionState) -> Option<crate::camera::Ray> {
    (i.mode == Mode::Interaction && i.pouring)
        .then_some(i.pointer_ray)
        .flatten()
}

/// Push (left button) or pull (right button) along the pointer ray, in
/// interaction mode, when no entity is being dragged.
pub fn pointer_force(controls: &Controls, i: &InteractionState) -> Option<Pointer> {
    if i.mode != Mode::Interaction || i.dragging.is_some() {
        return None;
    }
    let sign = match (i.left_down, i.right_down) {
        (true, false) => 1.0,
        (false, true) => -1.0,
        _ => return None,
    };
    let ray = i.pointer_ray?;
    Some(Pointer {
        origin: ray.origin,
        direction: ray.dir,
        radius: controls.pointer_radius,
        strength: sign * controls.pointer_strength,
    })
}

impl FluidHook for SphHook {
    fn init(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, renderer: &Renderer) {
        self.device = Some(device.clone());
        self.queue = Some(queue.clone());
        self.spheres = Some(SpheresRenderer::new(
            device,
            renderer.camera_layout(),
            renderer.color_format(),
            renderer.sample_count(),
        ));
        let mut config = WaterConfig::new(renderer.color_format(), crate::render::DEPTH_FORMAT)
            .scaled_for(device);
        config.scene_samples = renderer.sample_count();
        // ONDE_SURFACE_SCALE overrides, as ONDE_RENDER_SCALE does the scene's
        if let Some(scale) = std::env::var("ONDE_SURFACE_SCALE")
            .ok()
            .and_then(|v| v.parse::<f32>().ok())
            .filter(|v| v.is_finite())
        {
            config.scale = scale.clamp(0.25, 1.0);
        }
        self.surface = Some(WaterRenderer::new(device, queue, &config));
    }

    fn on_level_loaded(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        level: &Level,
        scene: &Scene,
    ) -> anyhow::Result<()> {
        self.device = Some(device.clone());
        self.queue = Some(queue.clone());
        self.level = Some(level.clone());
        self.colliders = scene.colliders();
        self.fluid = None;
        self.bodies = None;
        self.error = None;
        self.build(None)?;
        self.bodies = Some(Bodies::new(scene, &level.fluid_params()));
        Ok(())
    }

    fn update(&mut self, encoder: &mut wgpu::CommandEncoder, frame: &mut FrameInput) {
        self.times.frame_ms = frame.dt * 1e3;
        self.times.render_gpu_ms = frame.render_gpu_ms;
        self.times.see_through_gpu_ms = frame.see_through_gpu_ms;
        if let Some(surface) = &mut self.surface {
            // the last frame, which carried its timestamps, is submitted
            surface.fetch_timing();
            self.times.surface_gpu_ms = surface.gpu_ms().and_then(|v| v.try_into().ok());
        }
        self.apply_foam();
        self.step(encoder, &mut *frame.scene, frame.dt, frame.interaction);
        if let (Some(fluid), Some(spheres)) = (&self.fluid, &self.spheres) {
            spheres.copy_count(encoder, fluid.count_buffer());
        }
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }

    fn ui(&mut self, ctx: &egui::Context) {
        let input = PanelInput {
            level: self.level.as_ref().map_or("", |l| l.name.as_str()),
            error: self.error.as_deref(),
            fluid: self.fluid.as_ref(),
            times: &self.times,
            emitters: &self.emitters,
        };
        let asked = panel(ctx, &input, &mut self.controls);
        if let Some(e) = asked.emitters {
            self.emitters = e;
        }
        if asked.edited.is_some() {
            self.edited = asked.edited;
        }
        self.step_once |= asked.step;
        self.reset |= asked.reset;
        if asked.level.is_some() {
            self.level_request = asked.level;
        }
    }

    fn draws_fluid(&self) -> bool {
        true
    }

    fn take_level_request(&mut self) -> Option<std::path::PathBuf> {
        self.level_request.take()
    }

    fn status(&self) -> Option<String> {
        let f = self.fluid.as_ref()?;
        let r = self.times.report;
        let p = f.population();
        let flow = if f.flows() {
            format!(" ({} emitted, {} removed)", p.emitted, p.removed)
        } else {
            String::new()
        };
        Some(format!(
            "{} particles{flow} · {} sub-steps of {:.2} ms · t = {:.2} s",
            p.alive,
            r.substeps,
            r.substep_dt * 1e3,
            f.time()
        ))
    }
}

impl Layers for SphHook {
    fn opaque(&mut self, pass: &mut wgpu::RenderPass<'_>, ctx: &FrameContext) {
        if self.fluid.is_none() || self.see_through() {
            return;
        }
        let (Some(fluid), Some(renderer), Some(queue)) = (&self.fluid, &self.spheres, &self.queue)
        else {
            return;
        };
        let p = fluid.params();
        renderer.set_style(
            queue,
            FluidStyle {
                radius: 0.8 * p.particle_spacing,
                mode: self.controls.color_mode as u32,
                speed_scale: 3.0,
                rest_density: p.rest_density,
            },
        );
        renderer.draw(
            pass,
            ctx.camera_bind_group,
            fluid.positions_buffer(),
            fluid.velocities_buffer(),
        );
    }

    fn see_through(&self) -> bool {
        self.controls.surface && self.fluid.is_some() && self.surface.is_some()
    }

    fn prepare_see_through(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        ctx: &FrameContext,
        backdrop: &Backdrop,
    ) {
        let (Some(fluid), Some(surface), Some(device), Some(queue)) =
            (&self.fluid, &mut self.surface, &self.device, &self.queue)
        else {
            return;
        };
        let p = fluid.params();
        let c = ctx.camera_uniform;
        let view = WaterView {
            view: glam::Mat4::from_cols_array_2d(&c.view),
            proj: glam::Mat4::from_cols_array_2d(&c.proj),
            sun_dir: glam::Vec4::from(c.sun_dir).truncate(),
            sun_color: glam::Vec4::from(c.sun_color).truncate(),
            ambient: c.sun_color[3],
        };
        let style = WaterStyle {
            mode: self.controls.color_mode as u32,
            ..WaterStyle::water(p.particle_spacing, p.rest_density)
        };
        let particles = Particles {
            positions: fluid.positions_buffer(),
            velocities: fluid.velocities_buffer(),
            count: fluid.capacity() as u32,
            live: Some(fluid.count_buffer()),
        };
        let scene = SceneTextures {
            color: backdrop.color,
            depth: backdrop.depth,
        };
        surface.prepare(
            device, queue, encoder, &view, ctx.size, style, particles, scene,
        );
    }

    fn draw_see_through(&mut self, pass: &mut wgpu::RenderPass<'_>, _ctx: &FrameContext) {
        if let Some(surface) = &self.surface {
            let foam = self.fluid.as_ref().and_then(|f| f.foam_buffers());
            let foam = foam.map(|(positions, velocities, count)| Particles {
                positions,
                velocities,
                count,
                live: None,
            });
            surface.draw(pass, foam);
        }
    }
}
