//! Floating bodies: the GPU's sum of what the fluid gives each body against
//! its CPU twin, the total momentum of a body and the fluid, and that
//! nothing tunnels or is trapped (Archimedes is `tests/bodies_archimedes.rs`).

mod common;

use common::bodies::{assert_nobody_inside, frame, level, start, start_on};
use common::{assert_sane, gpu, serial};
use glam::Vec3;
use onde_engine::{Level, Scene};
use onde_sph::cpu::{BodyInputs, body_impulses};
use onde_sph::gpu_types::{GpuCollider, SimParams};
use onde_sph::{Sim, Solver};

fn v3(a: [f32; 4]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// A tank with a box and a sphere, both dynamic, pushed into moving water;
/// `solver` is the fluid section's solver and anything after it.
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
/// impulse and angular impulse within 1e-3 of its size; with surface
/// tension and adhesion, the bodies also take back their pull on the water.
#[test]
fn body_impulses_match_the_cpu_twin() {
    let _serial = serial();
    for solver in [
        "Dfsph",
        "Wcsph",
        "Dfsph, surface_tension: 0.5, adhesion: 0.8",
    ] {
        let level = coupled_tank(solver);
        let (mut fluid, mut world) = start_on(&level, Sim::Gpu);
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
    let (mut fluid, mut world) = start_on(&level, Sim::Gpu);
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
