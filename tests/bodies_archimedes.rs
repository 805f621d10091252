//! Floating bodies against Archimedes: planks of 500 and 250 kg/m³ float
//! half and a quarter submerged and stop bobbing, a stone sinks and stays,
//! and a ball floats still at 30 frames a second under two gravities.

mod common;

use common::bodies::{assert_nobody_inside, frame, level, start};
use common::{assert_sane, serial};
use glam::{Quat, Vec3};
use onde_engine::Scene;
use onde_engine::bodies::BodyWorld;
use onde_engine::bodies::measure::{submerged_fraction, volume_level};
use onde_sph::Fluid;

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
