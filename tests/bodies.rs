//! Floating bodies: the GPU's sum of what the fluid gives each body against
//! its CPU twin, Archimedes for floating and sinking bodies, the total
//! momentum of a body and the fluid, and that nothing tunnels or is trapped.

mod common;

use std::path::Path;

use common::{assert_sane, gpu, serial};
use glam::{Quat, Vec3};
use onde_engine::bodies::BodyWorld;
use onde_engine::fluid::{SizeOptions, build_fluid};
use onde_engine::level::parse_level;
use onde_engine::{Level, Scene};
use onde_sph::cpu::{BodyInputs, body_impulses};
use onde_sph::gpu_types::{GpuCollider, SimParams};
use onde_sph::{Fluid, ParticleState, Solver};

fn level(text: &str) -> Level {
    parse_level(text, Path::new("bodies-test.ron")).unwrap()
}

/// One coupled frame of `dt`, waited for, so the next frame has this one's
/// forces (as headless runs do).
fn frame(fluid: &mut Fluid, world: &mut BodyWorld, dt: f32) {
    let g = gpu();
    let plan = world.advance(fluid, dt).unwrap();
    let mut enc = g.device.create_command_encoder(&Default::default());
    fluid.step_planned(&mut enc, plan);
    g.queue.submit([enc.finish()]);
    fluid.fetch_timings();
    g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
}

fn start(level: &Level) -> (Fluid, BodyWorld) {
    let g = gpu();
    let scene = Scene::from_level(level);
    let fluid = build_fluid(&g.device, &g.queue, level, &scene, SizeOptions::default()).unwrap();
    let world = BodyWorld::new(scene, fluid.params());
    (fluid, world)
}

fn v3(a: [f32; 4]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// A tank with a box and a sphere, both dynamic, pushed into moving water.
fn coupled_tank(solver: &str) -> Level {
    level(&format!(
        "(name: \"twin\", container: (min: (0.0, 0.0, 0.0), max: (0.5, 0.5, 0.3)),
          fluid: (particle_spacing: 0.025, solver: {solver}),
          fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (0.5, 0.3, 0.3))],
          camera: (position: (0.25, 0.5, 1.0)),
          entities: [
            (name: \"box\", mesh: Box(half_extents: (0.06, 0.04, 0.05)), position: (0.15, 0.24, 0.15),
             rotation_deg: (0.0, 20.0, 10.0), body: Dynamic(density: 1500.0)),
            (name: \"ball\", mesh: Sphere(radius: 0.05), position: (0.36, 0.2, 0.15), body: Dynamic(density: 2000.0)),
            (name: \"post\", mesh: Box(half_extents: (0.02, 0.25, 0.02)), position: (0.25, 0.25, 0.05), collider: true),
          ])"
    ))
}

/// `sph::body_forces` + `sph::body_sum` against the twin, for one sub-step
/// of each solver, from the GPU's own arrays of that sub-step: each body's
/// impulse and angular impulse within 1e-3 of its size.
#[test]
fn body_impulses_match_the_cpu_twin() {
    let _serial = serial();
    for solver in ["Dfsph", "Wcsph"] {
        let level = coupled_tank(solver);
        let (mut fluid, mut world) = start(&level);
        // the bodies move and spin, so their velocity enters the walls' terms
        for id in world.scene.dynamic_bodies() {
            let e = world.scene.get_mut(id).unwrap();
            e.velocity = Vec3::new(0.1, -0.1, 0.05);
            e.angular_velocity = Vec3::new(0.5, -1.0, 0.3);
        }
        world.bodies = onde_engine::bodies::Bodies::new(&world.scene, fluid.params());
        // a few frames so the water presses on the bodies, then one sub-step
        for _ in 0..5 {
            frame(&mut fluid, &mut world, 1.0 / 60.0);
        }
        // one sub-step: a frame as long as the longest sub-step allowed now
        let dt = fluid.substeps_for(1e-3).1;
        let (count, sub_dt) = fluid.substeps_for(dt);
        assert_eq!(count, 1, "{solver}: one sub-step");
        let plan = world.advance(&mut fluid, dt).unwrap();
        let colliders = world.scene.colliders();
        let g = gpu();
        let mut enc = g.device.create_command_encoder(&Default::default());
        fluid.step_planned(&mut enc, plan);
        g.queue.submit([enc.finish()]);
        let got = fluid.read_body_forces().unwrap();
        let d = fluid.read_debug().unwrap();

        let gpu_colliders: Vec<GpuCollider> = colliders.iter().map(GpuCollider::from).collect();
        let mut sp = SimParams::new(
            fluid.params(),
            fluid.derived(),
            fluid.len() as u32,
            gpu_colliders.len() as u32,
            2,
            None,
        );
        sp.dt = sub_dt;
        sp.max_speed = fluid.derived().speed_cap(sub_dt);
        sp.substep_alpha = 1.0;
        let pos: Vec<Vec3> = d.sorted_pos.iter().map(|p| v3(*p)).collect();
        let vel: Vec<Vec3> = d.sorted_vel.iter().map(|p| v3(*p)).collect();
        let accel: Vec<Vec3> = d.sorted_accel.iter().map(|p| v3(*p)).collect();
        let ext = vec![Vec3::ZERO; pos.len()];
        let want = body_impulses(
            &sp,
            &gpu_colliders,
            &BodyInputs {
                pos: &pos,
                vel: &vel,
                state: &d.sorted_state,
                accel: &accel,
                ext: &ext,
                pre_integrated: fluid.params().solver == Solver::Dfsph,
            },
        );
        assert_eq!(got.bodies.len(), 2);
        for (b, (g, w)) in got.bodies.iter().zip(&want).enumerate() {
            assert!(
                w.impulse.length() > 1e-6,
                "{solver}: body {b} feels no water: {w:?} {:?}",
                world.states()
            );
            let close = |a: Vec3, b: Vec3| (a - b).length() <= 1e-3 * b.length() + 1e-9;
            assert!(
                close(g.impulse, w.impulse) && close(g.angular_impulse, w.angular_impulse),
                "{solver}: body {b}: GPU {g:?}, twin {w:?}"
            );
        }
    }
}

/// Volume fraction of an oriented box below the plane y = `level`, by a
/// 24³ sample of its interior.
fn submerged_fraction(center: Vec3, rotation: Quat, half: Vec3, level: f32) -> f32 {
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

/// The water level the water's volume gives: N particles of m / ρ0 each
/// plus what the bodies displace below it, over the tank's floor area
/// (solved by fixed point; the planks' share depends on the level). The
/// top particles' heights are no reference: at a free surface they sink
/// into the layer below (no pressure holds them up), so "top + s/2" reads
/// about 1 cm low in this tank.
fn volume_level(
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

/// What the Archimedes tank showed in its sixth second, per plank.
struct Floating {
    names: [String; 2],
    /// Mean submerged fraction.
    fractions: [f32; 2],
    /// Mean vertical speed over 0.1 s (m/s).
    speeds: [f32; 2],
    /// The momentum the added mass held back over that second, over the
    /// plank's weight's impulse in it.
    withheld: [f32; 2],
}

/// Archimedes, with the default solver: let go 1.5 cm above their floating
/// depth into resting water, a plank of 500 kg/m³ floats half submerged,
/// one of 250 a quarter (each within 5 % of the fraction, as a mean over
/// the sixth second after release), and both stop bobbing: vertical speed
/// under 1 cm/s (mean over that second, speed over 0.1 s). A ball of
/// 2 000 sinks to the floor and stays there; no body leaves the tank and no
/// particle is left inside one.
///
/// The tank is small (the planks cover a third of it), so their waves come
/// back rather than radiate away: η = 2 Pa s (the shipped levels use 0.4–0.5)
/// damps the sloshing. Wide, low planks are upright-stable at both
/// densities; a cube of relative density 0.21–0.79 floats tilted.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn bodies_float_sink_and_settle_as_archimedes_says() {
    let f = archimedes_tank();
    for (b, want) in [0.5, 0.25].into_iter().enumerate() {
        let got = f.fractions[b];
        assert!(
            (got - want).abs() <= 0.05 * want,
            "{}: submerged fraction {got:.3}, want {want} ± 5 %",
            f.names[b],
        );
        assert!(
            f.speeds[b] < 0.01,
            "{}: still bobbing at {} m/s 5 s after release",
            f.names[b],
            f.speeds[b]
        );
        // at rest the added mass holds nothing back
        assert!(
            f.withheld[b] < 0.02,
            "{}: the added mass held back {} of the weight's impulse at rest",
            f.names[b],
            f.withheld[b]
        );
    }
}

/// Seconds the Archimedes tank's water settles before the planks are let go.
const SETTLE: f64 = 1.5;

/// Runs the Archimedes tank for 6 s after the planks are let go, checking on the way that nothing
/// leaves it, and at the end that the stone lies on the floor and no
/// particle is inside a body.
fn archimedes_tank() -> Floating {
    let _serial = serial();
    let tank = |half: &str, quarter: &str| {
        level(&format!(
            "(name: \"archimedes\", container: (min: (-0.45, 0.0, -0.18), max: (0.45, 0.5, 0.18)),
              fluid: (particle_spacing: 0.03, viscosity: 2.0),
              fluid_blocks: [(min: (-0.45, 0.0, -0.18), max: (0.45, 0.24, 0.18))],
              camera: (position: (0.0, 0.5, 1.2)),
              entities: [
                (name: \"half\", mesh: Box(half_extents: (0.14, 0.06, 0.1)), position: (-0.24, 0.26, 0.0), {half}),
                (name: \"quarter\", mesh: Box(half_extents: (0.14, 0.06, 0.1)), position: (0.12, 0.29, 0.0), {quarter}),
                (name: \"stone\", mesh: Sphere(radius: 0.05), position: (0.36, 0.29, 0.0), body: Dynamic(density: 2000.0)),
              ])"
        ))
    };
    let held = tank("collider: true", "collider: true");
    let level = tank(
        "body: Dynamic(density: 500.0)",
        "body: Dynamic(density: 250.0)",
    );
    // The water first settles around the planks held where they will be let
    // go, and the stone sinks: started together, the block's collapse
    // around them set off a seiche (period 1.2 s, ±3 cm at the end walls
    // after 5 s) that the planks rode at 1.3-3.5 cm/s, which is the water
    // moving, not the planks bobbing.
    let (mut fluid, mut world) = start(&held);
    while fluid.time() < SETTLE {
        frame(&mut fluid, &mut world, 1.0 / 60.0);
    }
    // the last frame's forces are the stone's alone; the new world's first
    // body is a plank
    let _ = fluid.body_forces();
    let stone = world
        .scene
        .get(world.scene.find("stone").unwrap())
        .unwrap()
        .clone();
    let mut scene = Scene::from_level(&level);
    let id = scene.find("stone").unwrap();
    *scene.get_mut(id).unwrap() = stone;
    let mut world = BodyWorld::new(scene, fluid.params());
    let release = fluid.time();
    let half = Vec3::new(0.14, 0.06, 0.1);
    let spacing = fluid.params().particle_spacing;
    let n = fluid.len();
    let stone_volume = 4.0 / 3.0 * std::f32::consts::PI * 0.05f32.powi(3);
    let area = level.container.size().x * level.container.size().z;
    let dt = 1.0 / 60.0;
    // heights a tenth of a second apart: the bobbing, without the
    // frame-to-frame noise of the particles' pressure
    let mut heights: Vec<[f32; 2]> = Vec::new();
    let (mut speed_sum, mut fraction_sum, mut late) = ([0.0f32; 2], [0.0f32; 2], 0);
    let mut withheld_from: Option<[Vec3; 2]> = None;
    while fluid.time() < release + 6.0 {
        frame(&mut fluid, &mut world, dt);
        let states = world.states();
        for s in &states {
            assert!(
                level.container.contains(s.position) && s.position.is_finite(),
                "{} left the tank: {s:?}",
                s.name
            );
        }
        heights.push([states[0].position.y, states[1].position.y]);
        if fluid.time() >= release + 5.0 {
            let planks: Vec<(Vec3, Quat)> = states[..2]
                .iter()
                .map(|s| (s.position, s.orientation))
                .collect();
            let water = volume_level(n, spacing, area, &planks, half, stone_volume);
            withheld_from.get_or_insert_with(|| {
                let w = world.bodies.withheld_momentum();
                [w[0], w[1]]
            });
            let (now, before) = (heights[heights.len() - 1], heights[heights.len() - 7]);
            for b in 0..2 {
                speed_sum[b] += (now[b] - before[b]).abs() / 0.1;
                fraction_sum[b] += submerged_fraction(planks[b].0, planks[b].1, half, water);
            }
            late += 1;
        }
    }
    let ps = fluid.read_particles().unwrap();
    assert_sane(fluid.params(), &ps);
    let states = world.states();
    let from = withheld_from.expect("no frame in the sixth second");
    let withheld = [0, 1].map(|b| {
        let weight = states[b].mass * fluid.params().gravity.length() * (late as f32 * dt);
        (world.bodies.withheld_momentum()[b] - from[b]).length() / weight
    });
    let f = Floating {
        names: [states[0].name.clone(), states[1].name.clone()],
        fractions: fraction_sum.map(|s| s / late as f32),
        speeds: speed_sum.map(|s| s / late as f32),
        withheld,
    };
    eprintln!(
        "submerged {:?} (want 0.5, 0.25), vertical speeds {:?} m/s, withheld {:?} of the weight's impulse",
        f.fractions, f.speeds, f.withheld
    );
    // on the floor, where the sloshing may roll it (it did, at 12 cm/s)
    let stone = &states[2];
    assert!(
        (stone.position.y - 0.05).abs() < 0.1 * spacing && stone.velocity.y.abs() < 0.01,
        "the stone should lie on the floor: {stone:?}"
    );
    assert_nobody_inside(&fluid, &world, &ps);
    f
}

/// A ball of 600 kg/m³ (the dam break's) let go 3 cm above its floating
/// depth into still water, at 30 frames a second as a game runs them:
/// it floats still at the depth Archimedes gives under Earth's gravity,
/// and again after the panel's gravity slider jumps to −30 m/s² (over the
/// third second of each: heights within a quarter radius, 2.5 cm, of each
/// other, and their middle within 1.5 cm of the water's volume's level
/// plus the cap a 0.6 share of the ball fills). Measured 2026-12-22 on
/// lavapipe: 0.86 and 0.96 cm, 0.55 and 0.54 cm off. At −30 a bob of
/// about ±5 mm at about 2.5 Hz is left in the third second: the lag
/// term is first order in the frame's phase (ω dt = 0.5 there).
/// Before 2026-12-22 neither held. The bodies kept the level's gravity
/// when the panel changed it, and the ball weighed a third of what the
/// water's buoyancy expected. And the buoyancy, a frame late, is a spring
/// pulling towards where the ball was: negative damping, which `Bodies`'s
/// lag term now adds back.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn a_ball_floats_still_at_30_frames_a_second() {
    let _serial = serial();
    let (radius, spacing, depth) = (0.1f32, 0.042f32, 0.336f32);
    // a cap of depth x r holds x² (3 − x) / 4 of the ball, 0.6 of it for
    // 600 kg/m³ in water (x = 1.1341)
    let x = 1.134_14f32;
    assert!((x * x * (3.0 - x) / 4.0 - 0.6).abs() < 1e-4);
    let (w, d) = (1.26f32, 0.588f32);
    let sunk = 0.6 * 4.0 / 3.0 * std::f32::consts::PI * radius.powi(3);
    let water = volume_level(
        ((w / spacing).round() * (depth / spacing).round() * (d / spacing).round()) as usize,
        spacing,
        w * d,
        &[],
        Vec3::ZERO,
        sunk,
    );
    let level = level(&format!(
        "(name: \"bobbing\", container: (min: (0.0, 0.0, 0.0), max: ({w}, 0.8, {d})),
          fluid: (particle_spacing: {spacing}),
          fluid_blocks: [(min: (0.0, 0.0, 0.0), max: ({w}, {depth}, {d}))],
          camera: (position: (0.6, 0.8, 2.0)),
          entities: [
            (name: \"ball\", mesh: Sphere(radius: {radius}), position: ({}, {}, {}),
             body: Dynamic(density: 600.0)),
          ])",
        0.5 * w,
        water + radius * (1.0 - x) + 0.03,
        0.5 * d
    ));
    let (mut fluid, mut world) = start(&level);
    // the particles the ball's start leaves (it overlaps the lattice)
    let floats_at =
        volume_level(fluid.len(), spacing, w * d, &[], Vec3::ZERO, sunk) + radius * (1.0 - x);
    let ball = world.scene.find("ball").unwrap();
    let dt = 1.0 / 30.0;
    let mut settle_and_measure = |fluid: &mut Fluid, until: f64, what: &str| {
        while fluid.time() < until - 1.0 {
            frame(fluid, &mut world, dt);
        }
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        while fluid.time() < until {
            frame(fluid, &mut world, dt);
            let e = &world.scene.entities[ball.0];
            lo = lo.min(e.position.y);
            hi = hi.max(e.position.y);
        }
        assert_sane(fluid.params(), &fluid.read_particles().unwrap());
        eprintln!("{what}: the ball between {lo:.4} and {hi:.4} m; Archimedes: {floats_at:.4} m");
        assert!(hi - lo < 0.25 * radius, "{what}: bobbing {:.3} m", hi - lo);
        let mid = 0.5 * (lo + hi);
        assert!(
            (mid - floats_at).abs() < 0.015,
            "{what}: floats at {mid} m, Archimedes {floats_at} m"
        );
    };
    settle_and_measure(&mut fluid, 3.0, "g = −9.81");
    let strong = onde_sph::FluidParams {
        gravity: Vec3::new(0.0, -30.0, 0.0),
        ..*fluid.params()
    };
    fluid.set_params(strong).unwrap();
    settle_and_measure(&mut fluid, 6.0, "g = −30");
}

/// No particle deeper than a quarter spacing inside any collider.
fn assert_nobody_inside(fluid: &Fluid, world: &BodyWorld, ps: &[ParticleState]) {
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

/// A heavy ball thrown hard into a tank, with WCSPH's short sub-steps: it
/// never leaves the container (floor and walls hold it) over 2 000
/// sub-steps, comes to rest on the floor, and no particle is left inside it.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn a_thrown_ball_never_tunnels_and_traps_no_water() {
    let _serial = serial();
    let level = level(
        "(name: \"throw\", container: (min: (0.0, 0.0, 0.0), max: (0.6, 0.4, 0.3)),
          fluid: (particle_spacing: 0.025, solver: Wcsph, max_substeps: 64),
          fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (0.6, 0.15, 0.3))],
          camera: (position: (0.3, 0.4, 1.0)),
          entities: [
            (name: \"ball\", mesh: Sphere(radius: 0.05), position: (0.1, 0.3, 0.15), body: Dynamic(density: 3000.0)),
          ])",
    );
    let (mut fluid, mut world) = start(&level);
    let id = world.scene.dynamic_bodies()[0];
    world.scene.get_mut(id).unwrap().velocity = Vec3::new(4.0, -5.0, 1.0);
    world.bodies = onde_engine::bodies::Bodies::new(&world.scene, fluid.params());
    let mut substeps = 0;
    while substeps < 2000 {
        substeps += fluid.substeps_for(1.0 / 60.0).0;
        frame(&mut fluid, &mut world, 1.0 / 60.0);
        let b = &world.states()[0];
        // the contact may let the ball sink into a wall by a fifth of a
        // spacing before it holds; a tunnel goes on through
        let r = 0.05 - 0.2 * fluid.params().particle_spacing;
        let (lo, hi) = (level.container.min + r, level.container.max - r);
        assert!(
            b.position.cmpge(lo).all() && b.position.cmple(hi).all(),
            "the ball went through a wall at {} s: {b:?}",
            fluid.time()
        );
    }
    let ps = fluid.read_particles().unwrap();
    assert_sane(fluid.params(), &ps);
    assert_nobody_inside(&fluid, &world, &ps);
    let b = &world.states()[0];
    assert!(
        b.position.y < 0.06,
        "the ball should lie on the floor: {b:?}"
    );
}

/// A caller that records frames without waiting for the GPU (a game loop
/// that runs ahead) still hands the bodies the previous frame's forces,
/// never none or older ones: stale forces make light bodies overshoot (a
/// soak that ran ahead threw the harbour's planks, 68 sub-steps a frame).
#[test]
fn body_forces_are_one_frame_late_however_far_the_caller_runs_ahead() {
    let _serial = serial();
    let level = coupled_tank("Dfsph");
    let (mut fluid, mut world) = start(&level);
    let g = gpu();
    let mut end_of_last = None;
    for frame in 0..8 {
        let got = fluid.body_forces().map(|f| f.time);
        assert_eq!(
            got, end_of_last,
            "frame {frame}: forces of the fluid time {got:?}, want the last frame's"
        );
        let plan = world.advance(&mut fluid, 1.0 / 60.0).unwrap();
        let mut enc = g.device.create_command_encoder(&Default::default());
        fluid.step_planned(&mut enc, plan);
        g.queue.submit([enc.finish()]);
        fluid.fetch_timings();
        // no poll: the next frame is recorded while the GPU may be on this one
        end_of_last = Some(fluid.time());
    }
}

/// With gravity off, a ball shot through a floating blob of water: the
/// total momentum of the ball and the fluid stays what the ball started
/// with (plus the last frame's impulse, which the ball receives next frame).
#[test]
fn a_body_and_the_fluid_keep_their_momentum() {
    let _serial = serial();
    for solver in ["Dfsph", "Wcsph"] {
        let level = level(&format!(
            "(name: \"momentum\", container: (min: (-0.5, -0.5, -0.5), max: (0.5, 0.5, 0.5)),
              fluid: (particle_spacing: 0.025, gravity: (0.0, 0.0, 0.0), solver: {solver}),
              fluid_blocks: [(min: (-0.2, -0.2, -0.2), max: (0.2, 0.2, 0.2))],
              camera: (position: (0.0, 0.0, 1.5)),
              entities: [
                (name: \"ball\", mesh: Sphere(radius: 0.06), position: (-0.12, 0.01, 0.0), body: Dynamic(density: 800.0)),
              ])"
        ));
        let (mut fluid, mut world) = start(&level);
        let id = world.scene.dynamic_bodies()[0];
        world.scene.get_mut(id).unwrap().velocity = Vec3::new(0.6, 0.0, 0.0);
        world.bodies = onde_engine::bodies::Bodies::new(&world.scene, fluid.params());
        let mass = world.states()[0].mass;
        let start_momentum = mass * Vec3::new(0.6, 0.0, 0.0);
        let m = fluid.derived().mass;
        for _ in 0..20 {
            frame(&mut fluid, &mut world, 1.0 / 60.0);
        }
        let ps = fluid.read_particles().unwrap();
        let fluid_momentum: Vec3 = ps.iter().map(|p| m * p.velocity).sum();
        let body = &world.states()[0];
        // the last frame's impulse is not read back yet; the one before is
        // half applied; the ball's added mass held some back
        let pending: Vec3 =
            fluid.read_body_forces().unwrap().bodies[0].impulse + world.bodies.owed_impulses()[0];
        let withheld = world.bodies.withheld_momentum()[0];
        let rho0 = fluid.params().rest_density;
        let total = fluid_momentum + mass * body.velocity + pending + withheld;
        eprintln!(
            "{solver}: fluid {fluid_momentum}, ball {} (speed {}), pending {pending}, withheld {withheld}, total {total}, start {start_momentum}",
            mass * body.velocity,
            body.velocity
        );
        // the ball has given the water a good share of its momentum; of
        // each impulse the added mass holds back at most m_a / (m + m_a) <=
        // rho0 / (rho0 + rho_b), and here the impulses all point one way
        assert!(
            fluid_momentum.x > 0.1 * start_momentum.x,
            "{solver}: the water did not move"
        );
        assert!(
            withheld.length() < rho0 / (rho0 + 800.0) * fluid_momentum.length(),
            "{solver}: the added mass held back {withheld} of the water's {fluid_momentum}"
        );
        assert!(
            (total - start_momentum).length() < 0.02 * start_momentum.length(),
            "{solver}: momentum {total}, started {start_momentum}"
        );
    }
}

/// Dragging, without water: a dynamic ball pulled to the cursor by the
/// spring ends within a centimetre of it (held against gravity), and let go
/// it flies on with the speed it had and falls.
#[test]
fn a_dragged_body_follows_the_spring_and_flies_on_when_let_go() {
    let level = level(
        "(name: \"drag\", container: (min: (0.0, 0.0, 0.0), max: (2.0, 2.0, 2.0)),
          fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (0.2, 0.2, 0.2))],
          camera: (position: (1.0, 1.0, 4.0)),
          entities: [
            (name: \"ball\", mesh: Sphere(radius: 0.1), position: (0.5, 0.1, 1.0), body: Dynamic(density: 500.0)),
          ])",
    );
    let mut scene = Scene::from_level(&level);
    let mut bodies = onde_engine::bodies::Bodies::new(&scene, &level.fluid_params());
    // the fluid's first answer: nothing (bodies wait for one)
    bodies.receive(onde_sph::BodyForces {
        bodies: vec![Default::default()],
        simulated: 1.0 / 60.0,
        time: 0.0,
    });
    let id = scene.dynamic_bodies()[0];
    let target = Vec3::new(1.2, 1.0, 1.0);
    scene.get_mut(id).unwrap().drag_target = Some(target);
    for _ in 0..120 {
        bodies.step(&mut scene, 1.0 / 60.0);
    }
    let e = scene.get(id).unwrap().clone();
    assert!(
        (e.position - target).length() < 0.01,
        "the spring should hold the ball at the cursor: {:?}",
        e.position
    );
    // a quick pull sideways, then let go
    scene.get_mut(id).unwrap().drag_target = Some(target + Vec3::new(0.5, 0.0, 0.0));
    for _ in 0..6 {
        bodies.step(&mut scene, 1.0 / 60.0);
    }
    let thrown = scene.get(id).unwrap().velocity;
    assert!(thrown.x > 1.0, "the pull should have sped it up: {thrown}");
    scene.get_mut(id).unwrap().drag_target = None;
    bodies.step(&mut scene, 1.0 / 60.0);
    let after = scene.get(id).unwrap().velocity;
    assert!(
        (after.x - thrown.x).abs() < 0.05 * thrown.x && after.y < thrown.y,
        "let go, it keeps its speed and falls: {thrown} then {after}"
    );
}

/// The harbour's heavy crate (2 500 kg/m³, 0.2 m, at the harbour's spacing)
/// sinks through 0.3 m of water onto the floor and must stay there. The
/// particles caught between its bottom and the floor read more than ρ0 from
/// the two walls and themselves alone, so no motion of the fluid can relieve
/// them: the density solve raised their pressure to 2.4 MPa and threw the
/// harbour's crate out of the water at 39 m/s (docs/physics.md, Floating
/// bodies). Two bounds any landing obeys: it may bounce, but never faster
/// than it landed, and the kinetic energy of the crate and the water never
/// exceeds the potential energy the crate gave up on its way down.
#[test]
fn a_sinking_crate_lands_on_the_floor_and_stays() {
    let _serial = serial();
    let level = level(
        "(name: \"landing\", container: (min: (0.0, 0.0, 0.0), max: (0.8, 0.6, 0.6)),
          fluid: (particle_spacing: 0.05, viscosity: 0.5),
          fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (0.8, 0.3, 0.6))],
          camera: (position: (0.4, 0.8, 1.6)),
          entities: [
            (name: \"crate\", mesh: Box(half_extents: (0.1, 0.1, 0.1)), position: (0.4, 0.4, 0.3),
             rotation_deg: (0.0, -15.0, 0.0), body: Dynamic(density: 2500.0)),
          ])",
    );
    let (mut fluid, mut world) = start(&level);
    let m = fluid.derived().mass;
    let start_y = world.states()[0].position.y;
    let mut landed: Option<(f64, f32)> = None;
    let (mut fastest, mut highest, mut energy_ratio) = (0.0f32, 0.0f32, 0.0f32);
    while fluid.time() < 2.0 {
        frame(&mut fluid, &mut world, 1.0 / 60.0);
        let c = world.states()[0].clone();
        assert!(c.position.is_finite(), "crate {c:?}");
        let ps = fluid.read_particles().unwrap();
        assert_sane(fluid.params(), &ps);
        let kinetic = 0.5 * c.mass * c.velocity.length_squared()
            + ps.iter()
                .map(|p| 0.5 * m * p.velocity.length_squared())
                .sum::<f32>();
        let released = c.mass * 9.81 * (start_y - c.position.y).max(0.0);
        match landed {
            None if c.position.y < 0.1 + 0.5 * 0.05 => {
                landed = Some((fluid.time(), c.velocity.length()))
            }
            None => {}
            Some(_) => {
                fastest = fastest.max(c.velocity.length());
                highest = highest.max(c.position.y);
                energy_ratio = energy_ratio.max(kinetic / released.max(1e-6));
            }
        }
    }
    let c = world.states()[0].clone();
    let (t, speed) = landed.expect("the crate never reached the floor");
    eprintln!(
        "landing: at {t:.2} s at {speed:.2} m/s; after: fastest {fastest:.2} m/s, highest {highest:.3} m, kinetic energy at most {energy_ratio:.3} of the released; end {c:?}"
    );
    assert!(
        fastest <= speed,
        "the crate left the floor at {fastest} m/s, landing at {speed}"
    );
    assert!(highest < 0.1 + 0.05, "the crate rose to {highest} m");
    assert!(
        energy_ratio < 1.0,
        "kinetic energy {energy_ratio} times what the crate released"
    );
}

/// The harbour's raft (three planks of 600 kg/m³, 56 × 8 × 14 cm, 2 cm
/// apart, at the harbour's spacing) let go with their keels 1 cm under the
/// surface of still water. The water they push together outweighs each
/// about three times, and it answers a frame late: before the bodies carried
/// an added mass (`AddedMass` in `crates/engine/src/bodies.rs`) the
/// harbour's planks reached the water at 0.45 m/s and were sent back up at
/// 0.96 m/s, clear of the surface, again and again. Two bounds planks
/// dropped into still water obey: none rises above where it was let go (they
/// have no energy to), and none moves faster upwards than it fell in.
#[test]
fn a_raft_let_go_on_the_water_does_not_bounce_out() {
    let _serial = serial();
    let plank = |name: &str, z: f32| {
        format!(
            "(name: \"{name}\", mesh: Box(half_extents: (0.28, 0.04, 0.07)), position: (0.5, 0.33, {z}), body: Dynamic(density: 600.0)),"
        )
    };
    let level = level(&format!(
        "(name: \"raft\", container: (min: (0.0, 0.0, 0.0), max: (1.0, 0.6, 0.7)),
          fluid: (particle_spacing: 0.05, viscosity: 0.5),
          fluid_blocks: [(min: (0.0, 0.0, 0.0), max: (1.0, 0.3, 0.7))],
          camera: (position: (0.5, 0.8, 1.8)),
          entities: [{} {} {}])",
        plank("plank 1", 0.19),
        plank("plank 2", 0.35),
        plank("plank 3", 0.51)
    ));
    let (mut fluid, mut world) = start(&level);
    let start_y = world.states()[0].position.y;
    let (mut falling, mut rising, mut highest) = ([0.0f32; 3], [0.0f32; 3], [f32::MIN; 3]);
    let mut hit = [false; 3];
    while fluid.time() < 1.5 {
        frame(&mut fluid, &mut world, 1.0 / 60.0);
        for (b, p) in world.states().iter().enumerate() {
            assert!(p.position.is_finite(), "plank {p:?}");
            falling[b] = falling[b].max(-p.velocity.y);
            hit[b] |= p.velocity.y > 0.0;
            if hit[b] {
                rising[b] = rising[b].max(p.velocity.y);
                highest[b] = highest[b].max(p.position.y);
            }
        }
    }
    assert_sane(fluid.params(), &fluid.read_particles().unwrap());
    eprintln!(
        "raft: fell in at {falling:?} m/s, rose at most at {rising:?} m/s to {highest:?} m (let go at {start_y})"
    );
    for b in 0..3 {
        assert!(hit[b], "plank {} never stopped falling", b + 1);
        assert!(
            highest[b] <= start_y,
            "plank {} rose to {} m, let go at {start_y}",
            b + 1,
            highest[b]
        );
        assert!(
            rising[b] < falling[b],
            "plank {} rose at {} m/s, having fallen in at {}",
            b + 1,
            rising[b],
            falling[b]
        );
    }
}
