//! The panel's sliders at their extremes, for both solvers: the fluid
//! stays sane, below Ritter's front speed, and gains no energy beyond the
//! potential energy it releases (long tier).

mod common;

use common::{assert_level_sane as assert_sane, gpu};
use glam::Vec3;
use onde_engine::bodies::BodyState;
use onde_engine::fluid::controls::{
    GRAVITY_RANGE, POINTER_RADIUS_RANGE, POINTER_STRENGTH_RANGE, SPACING_RANGE, STIFFNESS_RANGE,
    SUBSTEP_RANGE, VISCOSITY_RANGE,
};
use onde_engine::fluid::{Controls, FluidOptions, SphHook};
use onde_engine::level::MeshKind;
use onde_engine::{FluidHook, InteractionState, Scene, load_level};
use onde_sph::ParticleState;

/// Every corner of the panel's sliders keeps the fluid sane (no NaN, no
/// escape, not pinned to the walls) and no particle faster than Ritter's
/// dam-break front for the container's depth.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn panel_extremes_keep_the_fluid_stable() {
    panel_extremes(onde_sph::Solver::Dfsph, false);
}

/// The corners' energy, for both solvers: after every frame of each
/// corner (at least a simulated second), the kinetic and (WCSPH) elastic
/// energy is at most what it was at the corner's start plus the potential
/// energy released. Both failed this until the level's lattice was relaxed
/// before the first frame ([`onde_sph::Fluid::relax`]): measured 2026-12-15
/// on the dam break, 1 200 particles, first corner k = 5000, η = 0, one
/// sub-step a frame, 40 frames, DFSPH reached 271 J of kinetic energy with
/// 214 J released, 115 J of it in the first three sub-steps from the
/// lattice's 4-7 % over ρ0 at the walls. And until the test kept one scene
/// (below): 558 J against 283 J released at the last corner.
///
/// The budget counts the level's dynamic body, the ball, with the water
/// (its kinetic, rotational and potential energy). It once counted the
/// water alone, and failed on CI by 0.05 J at the corner g = −30
/// (2026-12-22): the bodies kept the level's gravity when the panel
/// changed it ([`onde_engine::bodies::Bodies::follow`]), so the ball
/// weighed a third of what the water's buoyancy expected. With the ball
/// in the budget that corner read 3.09 J over it; since the fix, 0.17-0.34 J
/// under it, from run to run. That is closer than the potential energy a
/// compression within DFSPH's tolerance can move at 30 m/s² (0.74 J), so
/// the budget now allows that too; that corner then reads 0.70 J under.
#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn panel_corners_conserve_energy_dfsph() {
    panel_extremes(onde_sph::Solver::Dfsph, true);
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn panel_corners_conserve_energy_wcsph() {
    panel_extremes(onde_sph::Solver::Wcsph, true);
}

/// A dynamic body's kinetic (linear and rotational) and potential energy
/// under `gravity` (J), its shape's inertia about its centre.
fn body_energy(state: &BodyState, mesh: MeshKind, gravity: Vec3) -> (f64, f64) {
    let m = state.mass as f64;
    let w = state.orientation.inverse() * state.angular_velocity;
    let moments = match mesh {
        MeshKind::Sphere { radius } => Vec3::splat(0.4 * radius * radius),
        MeshKind::Box { half_extents: h } => {
            Vec3::new(
                h.y * h.y + h.z * h.z,
                h.x * h.x + h.z * h.z,
                h.x * h.x + h.y * h.y,
            ) / 3.0
        }
        MeshKind::Plane { .. } => Vec3::ZERO,
    };
    (
        m * 0.5 * (state.velocity.length_squared() + (moments * w * w).element_sum()) as f64,
        -m * gravity.dot(state.position) as f64,
    )
}

/// What a run calls with the particles after every frame.
type PerFrame<'a> = dyn FnMut(&[ParticleState]) + 'a;

fn panel_extremes(solver: onde_sph::Solver, check_energy: bool) {
    let g = gpu();
    let level = load_level(onde_engine::resolve_level("dam_break").unwrap()).unwrap();
    let meshes: std::collections::HashMap<String, MeshKind> = level
        .entities
        .iter()
        .map(|e| (e.name.clone(), e.mesh))
        .collect();
    // one scene for the whole run, as the game keeps it: the bodies write
    // their poses into it, and each frame's colliders sweep from the last
    // pose to the new one (a fresh copy each frame swept the ball from its
    // starting place every frame, a paddle through the water)
    let scene = std::cell::RefCell::new(Scene::from_level(&level));
    let controls = Controls {
        fluid: FluidOptions {
            particles: Some(1200),
            ..Default::default()
        },
        ..Controls::default()
    };
    let mut hook = SphHook::new(controls);
    hook.on_level_loaded(&g.device, &g.queue, &level, &scene.borrow())
        .unwrap();
    let with_solver = onde_sph::FluidParams {
        solver,
        ..*hook.fluid().unwrap().params()
    };
    hook.apply_params(with_solver).unwrap();
    // as built: a WCSPH fluid keeps its count (no room for pouring)
    let base = *hook.fluid().unwrap().params();
    assert_eq!(base.solver, solver);
    let corners = [
        (
            *STIFFNESS_RANGE.end(),
            *VISCOSITY_RANGE.start(),
            *SUBSTEP_RANGE.start(),
            -9.81,
        ),
        (
            *STIFFNESS_RANGE.start(),
            *VISCOSITY_RANGE.end(),
            *SUBSTEP_RANGE.end(),
            -9.81,
        ),
        (
            *STIFFNESS_RANGE.start(),
            *VISCOSITY_RANGE.start(),
            *SUBSTEP_RANGE.start(),
            *GRAVITY_RANGE.start(),
        ),
        (
            *STIFFNESS_RANGE.end(),
            *VISCOSITY_RANGE.end(),
            *SUBSTEP_RANGE.end(),
            *GRAVITY_RANGE.end(),
        ),
    ];
    let interaction = InteractionState::default();
    // the bodies' states after the last frame, for the budget
    let states = |hook: &SphHook| {
        hook.bodies()
            .map_or_else(Vec::new, |b| b.states(&scene.borrow()))
    };
    let bodies = std::cell::RefCell::new(states(&hook));
    // n frames of 1/30 s, and on until `seconds` are simulated (a corner
    // of one sub-step a frame simulates less than its frames); `each` sees
    // the particles after every frame, if given
    let run_for = |hook: &mut SphHook, n: u32, seconds: f64, mut each: Option<&mut PerFrame>| {
        let start = hook.fluid().unwrap().time();
        let mut frames = 0;
        while frames < n || (hook.fluid().unwrap().time() - start < seconds && frames < 5000) {
            let mut enc = g.device.create_command_encoder(&Default::default());
            hook.step(&mut enc, &mut scene.borrow_mut(), 1.0 / 30.0, &interaction);
            g.queue.submit([enc.finish()]);
            frames += 1;
            *bodies.borrow_mut() = states(hook);
            if let Some(each) = each.as_mut() {
                each(&hook.fluid().unwrap().read_particles().unwrap());
            }
        }
        let ps = hook.fluid().unwrap().read_particles().unwrap();
        assert_sane(&level, &ps);
        ps.len()
    };
    let run = |hook: &mut SphHook, n: u32| run_for(hook, n, 0.0, None);
    let mass = hook.fluid().unwrap().derived().mass;
    let height = level.container.max.y - level.container.min.y;
    let area = (level.container.max.x - level.container.min.x)
        * (level.container.max.z - level.container.min.z);
    for (k, eta, substeps, gy) in corners {
        let p = onde_sph::FluidParams {
            stiffness: k,
            viscosity: eta,
            max_substeps: substeps,
            gravity: Vec3::new(0.0, gy, 0.0),
            ..base
        };
        hook.apply_params(p).unwrap();
        assert_eq!(*hook.fluid().unwrap().params(), p);
        // energy: the solvers only dissipate, so the kinetic energy after
        // is at most the kinetic energy before plus the potential energy
        // released, under this corner's gravity (5 % for the time
        // discretisation's work error)
        // WCSPH's p = k (ρ − ρ0)⁺ stores m k (ln(ρ/ρ0) + ρ0/ρ − 1) in a
        // compressed particle (∫ p/ρ² dρ), which the pressure gives back as
        // motion; DFSPH keeps ρ at ρ0 and stores none
        let rho0 = p.rest_density as f64;
        let elastic = |rho: f64| match solver {
            onde_sph::Solver::Wcsph if rho > rho0 => {
                k as f64 * ((rho / rho0).ln() + rho0 / rho - 1.0)
            }
            _ => 0.0,
        };
        // and the bodies', which trade energy with the water
        let energies = |ps: &[ParticleState]| {
            let fluid = ps.iter().fold((0.0f64, 0.0f64), |(ke, pe), q| {
                let m = mass as f64;
                (
                    ke + m * (0.5 * q.velocity.length_squared() as f64 + elastic(q.density as f64)),
                    pe - m * (p.gravity.dot(q.position)) as f64,
                )
            });
            bodies.borrow().iter().fold(fluid, |(ke, pe), b| {
                let (kb, pb) = body_energy(b, meshes[&b.name], p.gravity);
                (ke + kb, pe + pb)
            })
        };
        let start = hook.fluid().unwrap().read_particles().unwrap();
        let (ke0, pe0) = energies(&start);
        // DFSPH holds the mean compression under its tolerance ε, not at
        // zero, so two states may differ by ε in it: that moves the water's
        // centre of mass by ε H / 2 (H its depth at rest) and reads as
        // M |g| ε H / 2 of potential energy released (0.74 J at 30 m/s²,
        // against the 0.2 J the 5 % gave at that corner's start); WCSPH's
        // compression is the elastic energy above
        let water = start.len() as f64 * mass as f64;
        let depth = water / (rho0 * (area as f64));
        let squeeze = match solver {
            onde_sph::Solver::Dfsph => {
                water * gy.abs() as f64 * p.density_tolerance as f64 * depth / 2.0
            }
            onde_sph::Solver::Wcsph => 0.0,
        };
        // checked after every frame, so a jolt the fluid later dissipates
        // is caught too (the lattice's walls, before relaxing, gave one in
        // the first three sub-steps)
        let mut worst = (f64::NEG_INFINITY, 0.0, 0.0);
        let t0 = hook.fluid().unwrap().time();
        let mut track = |ps: &[ParticleState]| {
            let (ke, pe) = energies(ps);
            let released = pe0 - pe;
            let allowed = ke0 + released.max(0.0) + 0.05 * (ke0 + released.abs()) + squeeze + 1e-9;
            if ke - allowed > worst.0 {
                worst = (ke - allowed, ke, released);
            }
        };
        run_for(
            &mut hook,
            40,
            1.0,
            check_energy.then_some(&mut track as &mut PerFrame),
        );
        let simulated = hook.fluid().unwrap().time() - t0;
        assert!(simulated >= 1.0, "corner k {k}: {simulated} s simulated");
        let ps = hook.fluid().unwrap().read_particles().unwrap();
        let (ke1, pe1) = energies(&ps);
        eprintln!(
            "{solver:?} corner k {k} η {eta} g {gy}: {ke0:.2} -> {ke1:.2} J, {:.2} J released in {simulated:.2} s; closest to the bound: {:.2} J under it",
            pe0 - pe1,
            -worst.0
        );
        assert!(
            !check_energy || worst.0 <= 0.0,
            "{solver:?} corner k {k} η {eta} g {gy}: kinetic and elastic energy {ke0:.4} -> {:.4} J with {:.4} J released",
            worst.1,
            worst.2
        );
        // and no particle faster than the fastest surge water of the
        // container's depth can make: Ritter's dam-break front, 2 √(g H)
        // (faster than a free fall from H: the bulk pushes the front)
        let v_max = ps.iter().map(|q| q.velocity.length()).fold(0.0, f32::max);
        let ritter = 2.0 * (gy.abs() * height).sqrt();
        assert!(
            v_max <= ritter + (2.0 * ke0 / mass as f64).sqrt() as f32,
            "corner k {k} η {eta} g {gy}: {v_max} m/s, Ritter's front for the container's depth is {ritter}"
        );
    }
    // spacing rebuilds the fluid, with the new particle count
    let before = run(&mut hook, 1);
    let coarse = onde_sph::FluidParams {
        particle_spacing: *SPACING_RANGE.end(),
        ..base
    };
    hook.apply_params(coarse).unwrap();
    let after = run(&mut hook, 40);
    assert!(
        after < before,
        "coarser spacing kept {after} of {before} particles"
    );
    assert_eq!(
        hook.fluid().unwrap().params().particle_spacing,
        *SPACING_RANGE.end()
    );
    // a refused value changes nothing
    let bad = onde_sph::FluidParams {
        stiffness: -1.0,
        ..coarse
    };
    assert!(hook.apply_params(bad).is_err());
    assert_eq!(hook.fluid().unwrap().params().stiffness, coarse.stiffness);
}

/// The settings a player can reach that no level uses, at once, for a
/// simulated second: the finest spacing the slider allows, the stiffest
/// fluid, perfectly bouncy frictionless walls (restitution 1, friction 0),
/// and the pointer at its greatest strength and radius pushing down the
/// middle of a small tank.
fn extremes_for_a_second(solver: onde_sph::Solver) {
    let _serial = common::serial();
    let g = gpu();
    let s = *SPACING_RANGE.start();
    let tank = onde_sph::Aabb::new(Vec3::ZERO, Vec3::new(0.6, 0.6, 0.3));
    let params = onde_sph::FluidParams {
        solver,
        particle_spacing: s,
        stiffness: *STIFFNESS_RANGE.end(),
        restitution: 1.0,
        friction: 0.0,
        max_substeps: *SUBSTEP_RANGE.end(),
        container: tank,
        ..onde_sph::FluidParams::default()
    };
    let block = onde_sph::Aabb::new(Vec3::ZERO, Vec3::new(0.3, 0.3, 0.3));
    let particles = onde_sph::setup::fill_box(block, s);
    let mut fluid = onde_sph::Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    let d = *fluid.derived();
    fluid
        .set_pointer(Some(onde_sph::Pointer {
            origin: Vec3::new(0.15, 1.0, 0.15),
            direction: -Vec3::Y,
            radius: *POINTER_RADIUS_RANGE.end(),
            strength: *POINTER_STRENGTH_RANGE.end(),
        }))
        .unwrap();
    let height = tank.max.y;
    let gravity = params.gravity.length();
    let mut worst = (0.0f64, 0.0f32);
    let mut worst_stats = None;
    while fluid.time() < 1.0 {
        common::frame(&mut fluid, 1.0 / 60.0);
        let ps = fluid.read_particles().unwrap();
        common::assert_sane(&params, &ps);
        let summary = onde_sph::export::Summary::of(&ps, 0.0, params.rest_density);
        let v_max = ps.iter().map(|q| q.velocity.length()).fold(0.0, f32::max);
        if summary.mean_density_error > worst.0 {
            worst_stats = Some((fluid.solver_stats(), fluid.recorded_iterations()));
        }
        worst = (worst.0.max(summary.mean_density_error), worst.1.max(v_max));
    }
    eprintln!(
        "{solver:?} extremes: {} particles, worst mean compression {:.2e} (solver, recorded iterations: {worst_stats:?}), fastest {:.2} m/s",
        particles.len(),
        worst.0,
        worst.1
    );
    // the largest body force the fluid feels: gravity and the pointer
    let accel = gravity + *POINTER_STRENGTH_RANGE.end();
    match solver {
        onde_sph::Solver::Wcsph => {
            // the weakly compressible fluid's premise: a body force a over
            // a depth H compresses it by a H / c² at the floor; twice that
            // (a surge's impact) is the most a stable run may show on average
            let bound = 2.0 * accel * height / (d.sound_speed * d.sound_speed);
            assert!(
                worst.0 < bound as f64,
                "mean compression {} over 2 a H / c² = {bound}",
                worst.0
            );
            // and a flow at Mach ≥ 0.5 compresses by 1/8 or more
            assert!(
                worst.1 < 0.5 * d.sound_speed,
                "{} m/s is past half the speed of sound {}",
                worst.1,
                d.sound_speed
            );
        }
        onde_sph::Solver::Dfsph => {
            // Monaghan's 1 %, the density fluctuation SPH calls
            // incompressible. The solve's own tolerance (0.05 %) is not met
            // every frame here: its iteration budget, recorded from the
            // frames before, lags a flow the pointer speeds up by 3 m/s a
            // frame (measured 2026-12-16: 0.22 % at worst; 1.6 % before the
            // sub-step bound counted the pointer's acceleration)
            assert!(worst.0 < 0.01, "mean compression {} over 1 %", worst.0);
        }
    }
    // nothing outruns what the pointer and gravity can give in a second
    // from rest with no drag at all: (a_pointer + g) · 1 s
    assert!(worst.1 < accel, "{} m/s from rest in 1 s", worst.1);
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn extremes_hold_for_a_second_dfsph() {
    extremes_for_a_second(onde_sph::Solver::Dfsph);
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn extremes_hold_for_a_second_wcsph() {
    extremes_for_a_second(onde_sph::Solver::Wcsph);
}
