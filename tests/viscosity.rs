//! Viscosity against an analytic decay, for both solvers: a Taylor–Green
//! vortex in a closed box. With k = π / L, the flow
//! u = U sin(kx) cos(ky), v = −U cos(kx) sin(ky) meets the walls at x, y = 0
//! and L without crossing them, and solves the Navier–Stokes equations
//! exactly (its pressure balances the inertia), its speed decaying as
//! exp(−2νk²t): the kinetic energy as exp(−4νk²t), ν = η / ρ0.
//!
//! The speed stays far below the cap (U = 5 cm/s, the cap √k = 1 m/s for
//! WCSPH), the Reynolds number U L / ν is about 1, and gravity is off, so
//! what removes the energy is viscosity alone. The walls have no viscous
//! term (their side of the Laplacian is missing, a free-slip wall), as the
//! free-slip vortex needs.

mod common;

use common::{gpu, serial};
use glam::Vec3;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, Fluid, FluidParams, ParticleState, Solver};

const L: f32 = 0.4;
const U: f32 = 0.05;

fn kinetic_energy(mass: f32, ps: &[ParticleState]) -> f64 {
    ps.iter()
        .map(|p| 0.5 * mass as f64 * p.velocity.length_squared() as f64)
        .sum()
}

/// The measured energy ratio E(t)/E(0) and the analytic one after `t` s.
fn decay(solver: Solver, viscosity: f32, t: f64) -> (f64, f64) {
    let s = 0.02;
    let params = FluidParams {
        solver,
        particle_spacing: s,
        viscosity,
        stiffness: 1.0,
        gravity: Vec3::ZERO,
        container: Aabb::new(Vec3::ZERO, Vec3::new(L, L, 0.2)),
        friction: 0.0,
        max_substeps: 64,
        ..FluidParams::default()
    };
    let k = std::f32::consts::PI / L;
    let mut particles = fill_box(params.container, s);
    for p in &mut particles {
        let (x, y) = (p.position.x, p.position.y);
        p.velocity = Vec3::new(
            U * (k * x).sin() * (k * y).cos(),
            -U * (k * x).cos() * (k * y).sin(),
            0.0,
        );
    }
    let g = gpu();
    let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    let m = fluid.derived().mass;
    let e0 = kinetic_energy(m, &fluid.read_particles().unwrap());
    while fluid.time() < t {
        let mut enc = g.device.create_command_encoder(&Default::default());
        fluid.step(&mut enc, 1.0 / 60.0);
        g.queue.submit([enc.finish()]);
        fluid.fetch_timings();
        g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    }
    let ps = fluid.read_particles().unwrap();
    let vmax = ps.iter().map(|p| p.velocity.length()).fold(0.0, f32::max);
    assert!(vmax < 2.0 * U, "the vortex sped up to {vmax} m/s");
    let nu = viscosity as f64 / params.rest_density as f64;
    let expected = (-4.0 * nu * (k as f64).powi(2) * fluid.time()).exp();
    (kinetic_energy(m, &ps) / e0, expected)
}

/// η = 16 Pa·s (ν = 0.016 m²/s) takes the energy to 0.31 of its start in
/// 0.3 s. The bound on the decay exponent, ±30 %, is the discretisation's:
/// the Laplacian's own error is O((kh)²), kh = 0.16 (3 %), but the rows
/// within 2h of a wall (4 of every 20, on both axes) see half a kernel, so
/// their Laplacian is one-sided and too small (WCSPH measured 0.82 of the
/// analytic rate), and DFSPH's solves damp the vortex a little themselves
/// (measured 1.15). What it catches is the physics: no viscosity, or a
/// viscosity off by a factor of 1.5, fails; a 1 % error is the twin
/// comparison's to catch (`tests/sph.rs`). At low viscosity this box, filled
/// to the lid, is not a clean reference: at η = 0.5 Pa·s WCSPH's energy rose
/// 5 % in 0.3 s and DFSPH's vortex sped up to 7 U (a known limit, in
/// `docs/physics.md`), so the check is made where viscosity dominates.
fn check(solver: Solver) {
    let _guard = serial();
    let (measured, expected) = decay(solver, 16.0, 0.3);
    let rate = measured.ln() / expected.ln();
    eprintln!("{solver:?}: E/E0 = {measured:.4}, analytic {expected:.4}, rate ratio {rate:.3}");
    assert!(
        (rate - 1.0).abs() < 0.3,
        "{solver:?}: energy decayed to {measured:.4} of its start, the analytic vortex to {expected:.4} (rate ratio {rate:.3})"
    );
}

#[test]
fn taylor_green_vortex_decays_at_the_analytic_rate_with_wcsph() {
    check(Solver::Wcsph);
}

#[test]
fn taylor_green_vortex_decays_at_the_analytic_rate_with_dfsph() {
    check(Solver::Dfsph);
}
