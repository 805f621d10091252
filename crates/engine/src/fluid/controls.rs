//! What the player tunes (the panel's controls, with the ranges every
//! slider keeps to) and what the panel shows (the frame's timings).

use onde_sph::{DFSPH_STAGES, SolverStats, StepReport};

use super::build::FluidOptions;
use super::color::ColorMode;

/// What the panel and the pointer can change, with the ranges the panel
/// allows; every value in range keeps the fluid stable (tests/fluid_game.rs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controls {
    pub color_mode: ColorMode,
    /// A smooth screen-space water surface; else lit spheres.
    pub surface: bool,
    /// Foam, spray and bubbles (diffuse particles), drawn with the surface.
    pub foam: bool,
    pub paused: bool,
    /// Radius of the push/pull tube around the pointer ray (m).
    pub pointer_radius: f32,
    /// Acceleration at the ray (m/s²).
    pub pointer_strength: f32,
    pub fluid: FluidOptions,
}

impl Default for Controls {
    fn default() -> Self {
        Self {
            color_mode: ColorMode::Water,
            surface: true,
            foam: true,
            paused: false,
            pointer_radius: 0.15,
            pointer_strength: 40.0,
            fluid: FluidOptions::default(),
        }
    }
}

pub const STIFFNESS_RANGE: std::ops::RangeInclusive<f32> = 50.0..=5000.0;
pub const VISCOSITY_RANGE: std::ops::RangeInclusive<f32> = 0.0..=20.0;
/// Surface tension σ (N/m): water's is 0.0728. The top, 27 times water's,
/// stays under the capillary bound (`onde_sph::max_surface_tension`: 8.9
/// N/m) at the panel's finest spacing and fewest sub-steps.
pub const SURFACE_TENSION_RANGE: std::ops::RangeInclusive<f32> = 0.0..=2.0;
pub const SPACING_RANGE: std::ops::RangeInclusive<f32> = 0.025..=0.1;
pub const SUBSTEP_RANGE: std::ops::RangeInclusive<u32> = 1..=64;
pub const GRAVITY_RANGE: std::ops::RangeInclusive<f32> = -30.0..=30.0;
pub const POINTER_RADIUS_RANGE: std::ops::RangeInclusive<f32> = 0.02..=0.6;
pub const POINTER_STRENGTH_RANGE: std::ops::RangeInclusive<f32> = 0.0..=200.0;

/// Timings of the last frames, for the panel.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameTimes {
    pub frame_ms: f32,
    /// CPU time of the simulation's step: recording its passes (GPU), or
    /// running its sub-steps (CPU backend).
    pub record_ms: f32,
    /// Whether the sub-steps ran on the CPU (`record_ms` is then their
    /// cost).
    pub on_cpu: bool,
    /// Time of one sub-step per stage ([`FrameTimes::stage_names`]): GPU
    /// timestamps where they exist, or the CPU backend's wall clock.
    pub stages: Option<[f32; DFSPH_STAGES.len()]>,
    pub stage_names: &'static [&'static str],
    /// What the pressure solves of a recent frame did (DFSPH).
    pub solver: Option<SolverStats>,
    /// GPU time of the engine's main render pass (entities, or spheres).
    pub render_gpu_ms: Option<f32>,
    /// GPU time of the water surface's prepasses, per
    /// [`onde_water::PREPASSES`].
    pub surface_gpu_ms: Option<[f32; onde_water::PREPASSES.len()]>,
    /// GPU time of the see-through pass (the water's composite).
    pub see_through_gpu_ms: Option<f32>,
    pub report: StepReport,
}

impl FrameTimes {
    /// What one sub-step of the last frame cost (ms): its stages' time
    /// (GPU timestamps, or the CPU backend's wall clock), else the CPU
    /// backend's whole step over its sub-steps; `None` where neither is
    /// known.
    pub fn substep_ms(&self) -> Option<f32> {
        super::budget::substep_ms(
            self.stages.as_ref().map(|s| &s[..]),
            self.on_cpu,
            self.record_ms,
            self.report.substeps,
        )
    }
}
