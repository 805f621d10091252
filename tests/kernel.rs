//! The cubic-spline kernel and the analytic wall terms, on the CPU (the
//! WGSL copies are checked through the GPU-vs-CPU tests).

use onde_sph::kernel;
use std::f64::consts::PI;

const H: f32 = 0.05;

#[test]
fn kernel_integrates_to_one() {
    // radial quadrature: ∫ K dV = 4π ∫ K r² dr
    let steps = 20_000;
    let dr = 2.0 * H as f64 / steps as f64;
    let integral: f64 = (0..steps)
        .map(|i| {
            let r = (i as f64 + 0.5) * dr;
            4.0 * PI * r * r * kernel::w(r as f32, H) as f64 * dr
        })
        .sum();
    assert!((integral - 1.0).abs() < 0.005, "∫K = {integral}");
    // and a coarse lattice sum (what the simulation actually does)
    let s = H / 3.0;
    let lattice = kernel::lattice_sum(s, H) as f64 * (s as f64).powi(3);
    assert!((lattice - 1.0).abs() < 0.005, "lattice ∑K s³ = {lattice}");
}

#[test]
fn kernel_has_compact_support() {
    assert_eq!(kernel::w(2.0 * H, H), 0.0);
    assert_eq!(kernel::w(3.0 * H, H), 0.0);
    assert_eq!(kernel::dw(2.0 * H, H), 0.0);
    assert!(kernel::w(1.999 * H, H) > 0.0);
}

#[test]
fn gradient_matches_finite_differences() {
    let e = 1e-3 * H as f64;
    for i in 1..200 {
        let r = i as f64 / 100.0 * H as f64;
        if (r - H as f64).abs() < 2.0 * e {
            continue;
        }
        let fd =
            (kernel::w((r + e) as f32, H) as f64 - kernel::w((r - e) as f32, H) as f64) / (2.0 * e);
        let exact = kernel::dw(r as f32, H) as f64;
        let scale = 1.0 / (PI * (H as f64).powi(4));
        assert!(
            (fd - exact).abs() < 2e-3 * scale,
            "r/h = {}: fd {fd} vs {exact}",
            r / H as f64
        );
    }
}

#[test]
fn pressure_gradient_never_vanishes_inside_support() {
    // the true gradient goes to 0 at r -> 0 (clumping); the held one does not
    assert!(kernel::dw(0.01 * H, H).abs() < 0.05 * kernel::dw(0.66 * H, H).abs());
    for i in 0..199 {
        let r = i as f32 / 100.0 * H;
        assert!(
            kernel::dw_pressure(r, H) < 0.0,
            "zero slope at r/h = {}",
            r / H
        );
        let true_slope = kernel::dw(r, H);
        if r >= 2.0 / 3.0 * H {
            assert!((kernel::dw_pressure(r, H) - true_slope).abs() <= 1e-3 * true_slope.abs());
        }
    }
}

#[test]
fn laplacian_weight_is_positive_where_the_spline_one_is_not() {
    for i in 0..200 {
        let r = (i as f32 + 0.5) / 100.0 * H;
        assert!(kernel::lap(r, H) >= 0.0, "negative at r/h = {}", r / H);
    }
    // the spline's own Laplacian K'' + 2K'/r is negative for small q
    let r = 0.2 * H;
    let e = 1e-4 * H;
    let second = (kernel::w(r + e, H) - 2.0 * kernel::w(r, H) + kernel::w(r - e, H)) / (e * e);
    assert!(second + 2.0 * kernel::dw(r, H) / r < 0.0);
}

#[test]
fn wall_volume_fraction_matches_half_space_integral() {
    // numeric ∫ over z > d of K, by slabs: A(z) = 2π ∫_z^{2h} K(r) r dr
    let n = 4000;
    let slab = |z: f64| -> f64 {
        let dr = (2.0 * H as f64 - z) / n as f64;
        (0..n)
            .map(|i| {
                let r = z + (i as f64 + 0.5) * dr;
                2.0 * PI * kernel::w(r as f32, H) as f64 * r * dr
            })
            .sum()
    };
    for k in 0..=20 {
        let delta = k as f64 / 10.0;
        let d = delta * H as f64;
        let dz = (2.0 * H as f64 - d) / 400.0;
        let phi: f64 = (0..400).map(|i| slab(d + (i as f64 + 0.5) * dz) * dz).sum();
        let analytic = kernel::wall_phi(delta as f32) as f64;
        assert!(
            (phi - analytic).abs() < 1e-3,
            "δ = {delta}: {phi} vs {analytic}"
        );
        let g_numeric = slab(d) * H as f64 / 2.0;
        let g = kernel::wall_g(delta as f32) as f64;
        assert!(
            (g - g_numeric).abs() < 1e-3,
            "δ = {delta}: G {g} vs {g_numeric}"
        );
    }
    assert!((kernel::wall_phi(0.0) - 0.5).abs() < 1e-6);
    assert_eq!(kernel::wall_phi(2.0), 0.0);
}

#[test]
fn mass_calibration_gives_rest_density_inside_a_lattice() {
    let params = onde_sph::FluidParams::default();
    let d = params.derive().unwrap();
    let rho = d.mass * kernel::lattice_sum(params.particle_spacing, d.h);
    assert!((rho - params.rest_density).abs() < 1e-3 * params.rest_density);
    // and the mass is within a few percent of ρ0 s³
    let naive = params.rest_density * params.particle_spacing.powi(3);
    assert!(
        (d.mass / naive - 1.0).abs() < 0.05,
        "mass {} vs ρ0 s³ {naive}",
        d.mass
    );
}
