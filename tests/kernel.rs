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
    // against the spline's slope written out here, not the crate's `dw`:
    // dK/dr = σ/h (−3q + 9/4 q²) below q = 1, −σ/h · 3/4 (2 − q)² up to 2,
    // σ = 1/(π h³); held at its q = 2/3 value, −σ/h, below 2/3
    let sigma_h = 1.0 / (std::f32::consts::PI * H.powi(4));
    for i in 0..200 {
        let q = i as f32 / 100.0;
        let expected = if q < 2.0 / 3.0 {
            -sigma_h
        } else if q < 1.0 {
            sigma_h * (-3.0 * q + 2.25 * q * q)
        } else {
            -sigma_h * 0.75 * (2.0 - q).powi(2)
        };
        let got = kernel::dw_pressure(q * H, H);
        assert!(
            (got - expected).abs() <= 1e-5 * sigma_h,
            "q = {q}: {got} vs {expected}"
        );
        assert!(q >= 2.0 - 1e-6 || got < 0.0, "zero slope at q = {q}");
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
        // relative: φ falls to 1.3e-3 at δ = 1.5 and to 0 at 2, where an
        // absolute 1e-3 would pass anything; the floor, 1e-7, is f32's
        // rounding of the polynomial's O(1/2) terms (0.5 × 2⁻²³ ≈ 6e-8),
        // which cancel in the tail
        assert!(
            (phi - analytic).abs() <= 1e-3 * analytic + 1e-7,
            "δ = {delta}: {phi} vs {analytic}"
        );
        let g_numeric = slab(d) * H as f64 / 2.0;
        let g = kernel::wall_g(delta as f32) as f64;
        assert!(
            (g - g_numeric).abs() <= 1e-3 * g_numeric + 1e-7,
            "δ = {delta}: G {g} vs {g_numeric}"
        );
    }
    assert!((kernel::wall_phi(0.0) - 0.5).abs() < 1e-6);
    assert_eq!(kernel::wall_phi(2.0), 0.0);
}

/// The calibrated mass, summed by brute force over a lattice written out
/// here (not `kernel::lattice_sum`), gives ρ0 at a particle deep inside it.
#[test]
fn mass_calibration_gives_rest_density_inside_a_lattice() {
    let params = onde_sph::FluidParams::default();
    let d = params.derive().unwrap();
    let s = params.particle_spacing;
    let reach = (2.0 * d.h / s).ceil() as i32 + 1;
    let mut rho = 0.0f64;
    for x in -reach..=reach {
        for y in -reach..=reach {
            for z in -reach..=reach {
                let r = (glam::Vec3::new(x as f32, y as f32, z as f32) * s).length();
                rho += (d.mass * kernel::w(r, d.h)) as f64;
            }
        }
    }
    assert!(
        (rho - params.rest_density as f64).abs() < 1e-3 * params.rest_density as f64,
        "ρ = {rho} inside the lattice"
    );
    // and the mass is within a few percent of ρ0 s³ (the lattice sum of the
    // spline at h = s is not exactly 1/s³)
    let naive = params.rest_density * s.powi(3);
    assert!(
        (d.mass / naive - 1.0).abs() < 0.05,
        "mass {} vs ρ0 s³ {naive}",
        d.mass
    );
}

/// A frame's sub-steps: equal ones within the bound, and where the cap
/// binds, the cap's number of the bound's length (the frame falls short).
#[test]
fn substeps_split_a_frame_and_the_cap_binds() {
    use onde_sph::substeps;
    let (n, dt) = substeps(1.0 / 60.0, 0.005, 64);
    assert_eq!(n, 4);
    assert!((dt - 1.0 / 240.0).abs() < 1e-9);
    let (n, dt) = substeps(1.0 / 60.0, 1e-4, 16);
    assert_eq!(
        (n, dt),
        (16, 1e-4),
        "the cap binds: 16 × 0.1 ms of a 16.7 ms frame"
    );
    assert_eq!(substeps(0.01, 0.02, 8), (1, 0.01));
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert_eq!(substeps(bad, 0.005, 16), (0, 0.0), "dt = {bad}");
    }
}

#[test]
fn lattice_gradient_sum_is_the_three_shells_at_h_equal_s() {
    // at h = s the support 2h holds three shells of neighbours: 6 at r = s,
    // 12 at √2 s and 8 at √3 s, where h⁴ dK/dr = -3q + 9q²/4 (q < 1) or
    // -3(2 - q)²/4, over π
    let slope = |q: f64| {
        if q < 1.0 {
            -3.0 * q + 2.25 * q * q
        } else {
            -0.75 * (2.0 - q).powi(2)
        }
    };
    let shells: f64 = [(6.0, 1.0f64), (12.0, 2.0f64.sqrt()), (8.0, 3.0f64.sqrt())]
        .iter()
        .map(|&(n, q)| n * slope(q).powi(2))
        .sum::<f64>()
        / (PI * PI);
    let h = H as f64;
    let got = kernel::lattice_gradient_sq(H, H) as f64 * h.powi(8);
    assert!(
        (got - shells).abs() < 1e-5 * shells,
        "{got} vs {shells} (0.4248)"
    );
}
