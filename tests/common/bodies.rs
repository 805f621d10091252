//! What the bodies' test binaries share: a level from text, a coupled
//! frame, a level's fluid and bodies, the water level a volume gives, and
//! the check that no particle is trapped in a body.

use std::path::Path;

use glam::{Quat, Vec3};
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

/// The water level the water's volume gives: N particles of m / ρ0 each
/// plus what the bodies displace below it, over the tank's floor area
/// (solved by fixed point; the planks' share depends on the level). The
/// top particles' heights are no reference: at a free surface they sink
/// into the layer below (no pressure holds them up), so "top + s/2" reads
/// about 1 cm low in this tank.
pub fn volume_level(
    n: usize,
    spacing: f32,
    area: f32,
    planks: &[(Vec3, Quat)],
    half: Vec3,
    sunk: f32,
) -> f32 {
    let plank_volume = 8.0 * half.x * half.y * half.z;
    let mut level = 0.0;
    for _ in 0..50 {
        let displaced: f32 = planks
            .iter()
            .map(|(c, r)| submerged_fraction(*c, *r, half, level) * plank_volume)
            .sum();
        level = (n as f32 * spacing.powi(3) + displaced + sunk) / area;
    }
    level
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

/// Volume fraction of an oriented box below the plane y = `level`, by a
/// 24³ sample of its interior.
pub fn submerged_fraction(center: Vec3, rotation: Quat, half: Vec3, level: f32) -> f32 {
    let n = 24;
    let mut below = 0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let u = Vec3::new(i as f32, j as f32, k as f32) + 0.5;
                let local = (u / n as f32 * 2.0 - 1.0) * half;
                if (center + rotation * local).y < level {
                    below += 1;
                }
            }
        }
    }
    below as f32 / (n * n * n) as f32
}
