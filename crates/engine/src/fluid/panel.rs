//! The tuning panel: counts and timings, the fluid's parameters live,
//! pause / step / reset, colour mode, pointer, level selector. Every slider
//! is bounded to values that keep the simulation stable.

use std::path::PathBuf;

use glam::Vec3;
use onde_sph::{Emitter, Fluid, FluidParams, Solver};

use super::color::ColorMode;
use super::controls::{
    Controls, FrameTimes, GRAVITY_RANGE, POINTER_RADIUS_RANGE, POINTER_STRENGTH_RANGE,
    SPACING_RANGE, STIFFNESS_RANGE, SUBSTEP_RANGE, SURFACE_TENSION_RANGE, VISCOSITY_RANGE,
};

/// Tolerances the panel offers (fractions of ρ0): 0.01 % to 2 %.
const TOLERANCE_RANGE: std::ops::RangeInclusive<f32> = 1e-4..=2e-2;
const ITERATION_RANGE: std::ops::RangeInclusive<u32> = 1..=200;

/// What the panel shows.
pub(crate) struct PanelInput<'a> {
    /// The running level's name.
    pub level: &'a str,
    pub error: Option<&'a str>,
    pub fluid: Option<&'a Fluid>,
    pub times: &'a FrameTimes,
    /// The emitters running (the level's, as edited here; not the pour).
    pub emitters: &'a [Emitter],
}

/// What the player asked for this frame, besides the controls it edits in
/// place.
#[derive(Debug, Default)]
pub(crate) struct PanelRequests {
    /// New parameters, applied at the next step.
    pub edited: Option<FluidParams>,
    /// One step while paused.
    pub step: bool,
    /// Rebuild the fluid from the level.
    pub reset: bool,
    /// Switch to this level file.
    pub level: Option<PathBuf>,
    /// New emitters, applied at the next step.
    pub emitters: Option<Vec<Emitter>>,
}

/// Draws the panel; returns what the player asked for.
pub(crate) fn panel(
    ctx: &egui::Context,
    input: &PanelInput,
    controls: &mut Controls,
) -> PanelRequests {
    let mut asked = PanelRequests::default();
    egui::Window::new("Fluid")
        .anchor(egui::Align2::RIGHT_TOP, egui::vec2(-8.0, 8.0))
        .default_width(260.0)
        .resizable(false)
        // egui's window title toggles on a double click only (its arrow on
        // one): a collapsing header toggles on a click anywhere on its row
        .title_bar(false)
        .show(ctx, |ui| {
            egui::CollapsingHeader::new(egui::RichText::new("Fluid").heading())
                .default_open(false)
                .show(ui, |ui| contents(ui, input, controls, &mut asked));
        });
    asked
}

/// Nozzle speeds the panel offers (m/s).
const EMITTER_SPEED_RANGE: std::ops::RangeInclusive<f32> = 0.2..=5.0;

/// The population, and the emitters: open or closed, speed and radius, one
/// added over the container's middle, one removed.
fn flow_section(ui: &mut egui::Ui, fluid: &Fluid, emitters: &[Emitter], asked: &mut PanelRequests) {
    let p = fluid.population();
    ui.label(format!(
        "{} of {} particles; {} emitted, {} removed",
        p.alive,
        fluid.capacity(),
        p.emitted,
        p.removed
    ));
    egui::CollapsingHeader::new("Emitters (F pours)")
        .default_open(false)
        .show(ui, |ui| {
            let params = fluid.params();
            let s = params.particle_spacing;
            let now = fluid.time() as f32;
            let mut list = emitters.to_vec();
            let mut changed = false;
            let mut remove = None;
            for (i, e) in list.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    let mut open = e.open_at(now as f64);
                    if ui.checkbox(&mut open, format!("#{i} open")).changed() {
                        // closing stops it now; opening runs it from now on
                        (e.start, e.stop) = if open {
                            (now.min(e.start), None)
                        } else {
                            (e.start, Some(now.max(e.start + 1e-3)))
                        };
                        changed = true;
                    }
                    if ui.small_button("remove").clicked() {
                        remove = Some(i);
                    }
                });
                changed |= ui
                    .add(egui::Slider::new(&mut e.speed, EMITTER_SPEED_RANGE).text("speed (m/s)"))
                    .changed();
                let radius = 0.5 * s..=(8.0 * s).min(0.25 * params.container.size().min_element());
                changed |= ui
                    .add(egui::Slider::new(&mut e.radius, radius).text("radius (m)"))
                    .changed();
            }
            if let Some(i) = remove {
                list.remove(i);
                changed = true;
            }
            if ui.button("add a tap over the middle").clicked() {
                let c = params.container;
                let radius = (3.0 * s).min(0.25 * c.size().min_element());
                let top = c.max.y - radius - 2.0 * s;
                list.push(Emitter {
                    position: Vec3::new(0.5 * (c.min.x + c.max.x), top, 0.5 * (c.min.z + c.max.z)),
                    direction: Vec3::NEG_Y,
                    radius,
                    speed: 1.0,
                    start: now,
                    stop: None,
                });
                changed = true;
            }
            if changed {
                asked.emitters = Some(list);
            }
        });
}

fn contents(
    ui: &mut egui::Ui,
    input: &PanelInput,
    controls: &mut Controls,
    asked: &mut PanelRequests,
) {
    egui::ComboBox::from_label("level")
        .selected_text(input.level)
        .show_ui(ui, |ui| {
            for (name, path) in crate::level::available_levels() {
                if ui.selectable_label(false, name).clicked() {
                    asked.level = Some(path);
                }
            }
        });
    if let Some(e) = input.error {
        ui.colored_label(egui::Color32::from_rgb(255, 110, 100), e);
    }
    let Some(fluid) = input.fluid else {
        ui.label("no fluid in this level");
        return;
    };
    let mut params = *fluid.params();
    let count = fluid.len();
    let derived = *fluid.derived();
    let t = input.times;
    let substeps = t.report.substeps.max(1) as f32;
    let gpu_sim: Option<f32> = t.stages.map(|s| s.iter().sum::<f32>() * substeps);
    let on_cpu = fluid.sim() == onde_sph::Sim::Cpu;
    ui.label(format!(
        "{count} particles, h = {:.1} mm, simulated on the {}",
        derived.h * 1e3,
        if on_cpu { "CPU" } else { "GPU" }
    ));
    ui.label(format!(
        "{:.0} fps, {:.1} ms per frame",
        1e3 / t.frame_ms.max(1e-3),
        t.frame_ms
    ));
    let surface_ms: f32 =
        t.surface_gpu_ms.iter().flatten().sum::<f32>() + t.see_through_gpu_ms.unwrap_or(0.0);
    match (gpu_sim, t.render_gpu_ms) {
        (Some(sim), render) if on_cpu => ui.label(format!(
            "CPU: simulation {sim:.1} ms; GPU: render {}",
            render.map_or("not timed here".to_string(), |r| format!(
                "{:.1} ms (scene {r:.1}, water {surface_ms:.1})",
                r + surface_ms
            ))
        )),
        (Some(sim), Some(render)) => ui.label(format!(
            "GPU: simulation {sim:.1} ms, render {:.1} ms (scene {render:.1}, water {surface_ms:.1}); CPU recording {:.1} ms",
            render + surface_ms,
            t.record_ms
        )),
        (Some(sim), None) => ui.label(format!(
            "simulation {sim:.1} ms GPU + {:.1} ms CPU, rendering and rest {:.1} ms",
            t.record_ms,
            (t.frame_ms - sim - t.record_ms).max(0.0)
        )),
        (None, _) => ui.label(format!(
            "simulation recorded in {:.1} ms CPU (no GPU timestamps here)",
            t.record_ms
        )),
    };
    ui.label(format!(
        "{} sub-steps × {:.2} ms (bound {:.2} ms), simulated {:.2} s",
        t.report.substeps,
        t.report.substep_dt * 1e3,
        derived.max_dt * 1e3,
        fluid.time()
    ));
    if let (Some(v), Some(rec)) = (t.solver, fluid.recorded_iterations()) {
        let it = v.mean_iterations();
        ui.label(format!(
            "DFSPH iterations/sub-step: divergence {:.1}, density {:.1} (recorded {} / {}); errors {:.3} % / {:.3} %; v max {:.2} m/s",
            it[0],
            it[1],
            rec[0],
            rec[1],
            100.0 * v.max_error[0],
            100.0 * v.max_error[1],
            v.max_speed
        ));
    }
    if let Some(stages) = t.stages {
        let title = if on_cpu {
            "CPU time per stage (mean sub-step)"
        } else {
            "GPU time per stage (one sub-step)"
        };
        egui::CollapsingHeader::new(title)
            .default_open(false)
            .show(ui, |ui| {
                egui::Grid::new("stages").num_columns(2).show(ui, |ui| {
                    for (name, ms) in t.stage_names.iter().zip(stages) {
                        ui.label(*name);
                        ui.label(format!("{ms:.3} ms"));
                        ui.end_row();
                    }
                    let mut render: Vec<(&str, f32)> = Vec::new();
                    render.extend(t.render_gpu_ms.map(|ms| ("render::main pass", ms)));
                    if let Some(s) = &t.surface_gpu_ms {
                        render.extend(onde_water::PREPASSES.iter().copied().zip(s.iter().copied()));
                    }
                    render.extend(t.see_through_gpu_ms.map(|ms| ("water::composite", ms)));
                    for (name, ms) in render {
                        ui.label(format!("{name} (per frame)"));
                        ui.label(format!("{ms:.3} ms"));
                        ui.end_row();
                    }
                });
            });
    }
    if fluid.flows() {
        flow_section(ui, fluid, input.emitters, asked);
    }
    ui.separator();
    ui.horizontal(|ui| {
        let label = if controls.paused { "Resume" } else { "Pause" };
        if ui.button(label).clicked() {
            controls.paused = !controls.paused;
        }
        if ui
            .add_enabled(controls.paused, egui::Button::new("Step"))
            .clicked()
        {
            asked.step = true;
        }
        if ui.button("Reset").clicked() {
            asked.reset = true;
        }
    });
    ui.checkbox(&mut controls.surface, "smooth water surface (else spheres)");
    ui.add_enabled(
        controls.surface,
        egui::Checkbox::new(&mut controls.foam, "foam, spray and bubbles"),
    );
    ui.horizontal(|ui| {
        ui.label("colour");
        for mode in ColorMode::ALL {
            ui.radio_value(&mut controls.color_mode, mode, mode.label());
        }
    });
    ui.separator();
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("solver (rebuilds)");
        for (solver, label) in [(Solver::Dfsph, "DFSPH"), (Solver::Wcsph, "WCSPH")] {
            changed |= ui.radio_value(&mut params.solver, solver, label).changed();
        }
    });
    // surface tension runs in the DFSPH solver only
    if params.solver == Solver::Wcsph {
        params.surface_tension = 0.0;
        params.adhesion = 0.0;
    }
    match params.solver {
        Solver::Wcsph => {
            changed |= ui
                .add(
                    egui::Slider::new(&mut params.stiffness, STIFFNESS_RANGE)
                        .logarithmic(true)
                        .text("k (m²/s²)"),
                )
                .changed();
        }
        Solver::Dfsph => {
            changed |= ui
                .add(
                    egui::Slider::new(&mut params.density_tolerance, TOLERANCE_RANGE)
                        .logarithmic(true)
                        .text("density tolerance"),
                )
                .changed();
            changed |= ui
                .add(
                    egui::Slider::new(&mut params.divergence_tolerance, TOLERANCE_RANGE)
                        .logarithmic(true)
                        .text("divergence tolerance"),
                )
                .changed();
            changed |= ui
                .add(
                    egui::Slider::new(&mut params.max_iterations, ITERATION_RANGE)
                        .text("max iterations"),
                )
                .changed();
            changed |= ui
                .add(
                    egui::Slider::new(&mut params.min_iterations, 1..=params.max_iterations)
                        .text("min iterations"),
                )
                .changed();
            changed |= ui
                .add(egui::Slider::new(&mut params.cfl, 0.1..=0.8).text("CFL λ"))
                .changed();
            changed |= ui
                .add(
                    egui::Slider::new(&mut params.surface_tension, SURFACE_TENSION_RANGE)
                        .text("surface tension σ (N/m)"),
                )
                .changed();
            // adhesion is a share of the cohesion: nothing to share at σ = 0
            if params.surface_tension == 0.0 {
                params.adhesion = 0.0;
            }
            changed |= ui
                .add_enabled(
                    params.surface_tension > 0.0,
                    egui::Slider::new(&mut params.adhesion, 0.0..=1.0).text("adhesion"),
                )
                .changed();
        }
    }
    changed |= ui
        .add(egui::Slider::new(&mut params.viscosity, VISCOSITY_RANGE).text("η (Pa·s)"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut params.max_substeps, SUBSTEP_RANGE).text("max sub-steps"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut params.gravity.y, GRAVITY_RANGE).text("gravity y (m/s²)"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut params.restitution, 0.0..=1.0).text("restitution"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut params.friction, 0.0..=1.0).text("friction"))
        .changed();
    // spacing rebuilds the fluid: only when the slider is let go
    let id = egui::Id::unique("onde fluid spacing");
    let mut spacing: f32 = ui.data_mut(|d| *d.get_temp_mut_or(id, params.particle_spacing));
    let response = ui.add(
        egui::Slider::new(&mut spacing, SPACING_RANGE)
            .text("spacing (m), rebuilds")
            .fixed_decimals(3),
    );
    ui.data_mut(|d| d.insert_temp(id, spacing));
    if (response.drag_stopped() || (response.changed() && !response.dragged()))
        && spacing != params.particle_spacing
    {
        params.particle_spacing = spacing;
        changed = true;
    }
    if !response.dragged() && !response.has_focus() && !changed {
        ui.data_mut(|d| d.insert_temp(id, params.particle_spacing));
    }
    if changed {
        asked.edited = Some(params);
    }
    ui.separator();
    ui.label("pointer (interaction mode: left pushes, right pulls)");
    ui.add(
        egui::Slider::new(&mut controls.pointer_radius, POINTER_RADIUS_RANGE).text("radius (m)"),
    );
    ui.add(
        egui::Slider::new(&mut controls.pointer_strength, POINTER_STRENGTH_RANGE)
            .text("strength (m/s²)"),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every text the pass drew, with its rectangle.
    fn texts(shapes: &[egui::epaint::ClippedShape]) -> Vec<(String, egui::Rect)> {
        fn walk(s: &egui::Shape, out: &mut Vec<(String, egui::Rect)>) {
            match s {
                egui::Shape::Text(t) => {
                    out.push((t.galley.text().to_owned(), s.visual_bounding_rect()))
                }
                egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        shapes.iter().for_each(|c| walk(&c.shape, &mut out));
        out
    }

    fn frame(ctx: &egui::Context, events: Vec<egui::Event>) -> Vec<(String, egui::Rect)> {
        let times = FrameTimes::default();
        let input = PanelInput {
            level: "pool",
            error: None,
            fluid: None,
            times: &times,
            emitters: &[],
        };
        let mut controls = Controls::default();
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 720.0),
            )),
            events,
            ..Default::default()
        };
        let mut out = ctx.run_pass(raw, |ctx| {
            panel(ctx, &input, &mut controls);
        });
        // no renderer here to take the font atlas
        out.textures_delta.clear();
        texts(&out.shapes)
    }

    #[test]
    fn one_click_on_the_title_opens_the_panel() {
        const BODY: &str = "no fluid in this level";
        let ctx = egui::Context::default();
        let mut shown = Vec::new();
        for _ in 0..3 {
            shown = frame(&ctx, vec![]);
        }
        assert!(!shown.iter().any(|(t, _)| t == BODY), "starts closed");
        let at = shown
            .iter()
            .find(|(t, _)| t == "Fluid")
            .expect("title drawn")
            .1
            .center();
        let button = |pressed| egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        };
        frame(&ctx, vec![egui::Event::PointerMoved(at)]);
        frame(&ctx, vec![button(true)]);
        frame(&ctx, vec![button(false)]);
        for _ in 0..30 {
            shown = frame(&ctx, vec![]);
        }
        assert!(
            shown.iter().any(|(t, _)| t == BODY),
            "one click on the title opens it"
        );
    }
}
