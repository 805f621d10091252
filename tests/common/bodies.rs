//! What the bodies' test binaries share: a level from text, a coupled
//! frame, a level's fluid and bodies, the water level a volume gives, and
//! the check that no particle is trapped in a body.

use std::path::Path;

use onde_engine::bodies::BodyWorld;
use onde_engine::fluid::{FluidOptions, build_fluid};
use onde_engine::level::parse_level;
use onde_engine::{Level, Scene};
use onde_sph::gpu_types::{GpuCollider, SimParams};
use onde_sph::{Fluid, ParticleState, Sim};

use super::gpu;

pub fn level(text: &str) -> Level {
    parse_level(text, Path::new("bodies-test.ron")).unwrap()
}

/// One coupled frame of `dt`, waited for, so the next frame has this one's
/// forces (as headless runs do).
pub fn frame(fluid: &mut Fluid, world: &mut BodyWorld, dt: f32) {
    let g = gpu();
    let plan = world.advance(fluid, dt).unwrap();
    let mut enc = g.device.create_command_encoder(&Default::default());
    fluid.step_planned(&mut enc, plan);
    g.queue.submit([enc.finish()]);
    fluid.fetch_timings();
    g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
}

/// The level's fluid and its bodies, stepped where a user's would be
/// (`Sim::Auto`: the CPU backend on a software adapter). The GPU's coupling
/// passes are held to their twin by `body_impulses_match_the_cpu_twin`,
/// which starts on the GPU.
pub fn start(level: &Level) -> (Fluid, BodyWorld) {
    start_on(level, Sim::Auto)
}

/// As [`start`], the fluid stepped where `sim` says.
pub fn start_on(level: &Level, sim: Sim) -> (Fluid, BodyWorld) {
    let g = gpu();
    let scene = Scene::from_level(level);
    let options = FluidOptions {
        sim,
        ..Default::default()
    };
    let fluid = build_fluid(&g.device, &g.queue, level, &scene, options).unwrap();
    let world = BodyWorld::new(scene, fluid.params());
    (fluid, world)
}

/// No particle deeper than a quarter spacing inside any collider.
pub fn assert_nobody_inside(fluid: &Fluid, world: &BodyWorld, ps: &[ParticleState]) {
    let colliders = world.scene.colliders();
    let sp = SimParams::new(
        fluid.params(),
        fluid.derived(),
        ps.len() as u32,
        colliders.len() as u32,
        0,
        None,
    );
    let gpu_colliders: Vec<GpuCollider> = colliders.iter().map(GpuCollider::from).collect();
    let spacing = fluid.params().particle_spacing;
    let inside = ps
        .iter()
        .filter(|p| {
            gpu_colliders
                .iter()
                .any(|c| onde_sph::cpu::collider_surface(&sp, c, p.position).0 < -0.25 * spacing)
        })
        .count();
    assert_eq!(inside, 0, "particles trapped inside a body");
}
