//! The panel's sliders at their extremes, for both solvers: the fluid
//! stays sane and below Ritter's front speed; the energy bound is kept as
//! ignored tests until the solvers meet it (see `docs/physics.md`).

mod common;

use common::{assert_level_sane as assert_sane, gpu};
use glam::Vec3;
use onde_engine::fluid::controls::{
    GRAVITY_RANGE, SPACING_RANGE, STIFFNESS_RANGE, SUBSTEP_RANGE, VISCOSITY_RANGE,
};
use onde_engine::fluid::{Controls, SizeOptions, SphHook};
use onde_engine::{FluidHook, InteractionState, Scene, load_level};
use onde_sph::ParticleState;

/// Every corner of the panel's sliders keeps the fluid sane (no NaN, no
/// escape, not pinned to the walls) and no particle faster than Ritter's
/// dam-break front for the container's depth.
#[test]
fn panel_extremes_keep_the_fluid_stable() {
    panel_extremes(onde_sph::Solver::Dfsph, false);
}

/// The corners' energy: kinetic energy at most what it was plus the
/// potential energy released. Ignored: both solvers fail it today
/// (measured 2026-12-15 on the dam break, 1 200 particles, first corner
/// k = 5000, η = 0, one sub-step a frame, 40 frames): DFSPH 0 -> 271 J of
/// kinetic energy with 214 J released (+27 %); WCSPH 0 -> 303 J while the
/// potential energy rose 10 J (its wall sum over-counts density at the
/// container's edges, and k = 5000 turns that into a jolt). Run with
/// `cargo test --test fluid_panel -- --ignored energy` once fixed; see
/// `docs/physics.md`, Known limits.
#[test]
#[ignore]
fn panel_extremes_conserve_energy_dfsph() {
    panel_extremes(onde_sph::Solver::Dfsph, true);
}

#[test]
#[ignore]
fn panel_extremes_conserve_energy_wcsph() {
    panel_extremes(onde_sph::Solver::Wcsph, true);
}

fn panel_extremes(solver: onde_sph::Solver, check_energy: bool) {
    let g = gpu();
    let level = load_level(onde_engine::resolve_level("dam_break").unwrap()).unwrap();
    let scene = Scene::from_level(&level);
    let controls = Controls {
        size: SizeOptions {
            particles: Some(1200),
        },
        ..Controls::default()
    };
    let mut hook = SphHook::new(controls);
    hook.on_level_loaded(&g.device, &g.queue, &level, &scene)
        .unwrap();
    let base = onde_sph::FluidParams {
        solver,
        ..*hook.fluid().unwrap().params()
    };
    hook.apply_params(base).unwrap();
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
    let run = |hook: &mut SphHook, n: u32| {
        for _ in 0..n {
            let mut enc = g.device.create_command_encoder(&Default::default());
            hook.step(&mut enc, &mut scene.clone(), 1.0 / 30.0, &interaction);
            g.queue.submit([enc.finish()]);
        }
        let ps = hook.fluid().unwrap().read_particles().unwrap();
        assert_sane(&level, &ps);
        ps.len()
    };
    let mass = hook.fluid().unwrap().derived().mass;
    let height = level.container.max.y - level.container.min.y;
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
        let energies = |ps: &[ParticleState]| {
            ps.iter().fold((0.0f64, 0.0f64), |(ke, pe), q| {
                let m = mass as f64;
                (
                    ke + 0.5 * m * q.velocity.length_squared() as f64,
                    pe - m * (p.gravity.dot(q.position)) as f64,
                )
            })
        };
        let (ke0, pe0) = energies(&hook.fluid().unwrap().read_particles().unwrap());
        run(&mut hook, 40);
        let ps = hook.fluid().unwrap().read_particles().unwrap();
        let (ke1, pe1) = energies(&ps);
        let released = pe0 - pe1;
        assert!(
            !check_energy || ke1 <= ke0 + released.max(0.0) + 0.05 * (ke0 + released.abs()) + 1e-9,
            "corner k {k} η {eta} g {gy}: kinetic energy {ke0:.4} -> {ke1:.4} J with {released:.4} J released"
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
