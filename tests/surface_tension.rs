//! Surface tension in N/m against Rayleigh's drop (zero gravity, on the CPU
//! backend, whose passes `tests/dfsph.rs` checks against the GPU's): a
//! blob released from a 2:1:1 box becomes round, oscillates with Rayleigh's
//! l = 2 period T = 2π √(ρ R³ / (8σ)) and holds the Laplace pressure 2σ/R
//! inside; with σ = 0 it stays a box.

use glam::{Mat3, Vec3};
use onde_sph::cpu::CpuFluid;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, FluidParams, ParticleState};

/// A drop of `cells` × cells/2 × cells/2 particles at spacing `s`, in a
/// zero-gravity cube with a clear margin of four spacings.
struct Drop {
    params: FluidParams,
    fluid: CpuFluid,
    /// The radius of the sphere of the blob's volume.
    radius: f32,
}

impl Drop {
    fn new(s: f32, cells: u32, sigma: f32, viscosity: f32) -> Self {
        let a = s * (cells / 2) as f32;
        let side = 4.0 * a;
        let params = FluidParams {
            particle_spacing: s,
            gravity: Vec3::ZERO,
            viscosity,
            container: Aabb::new(Vec3::ZERO, Vec3::splat(side)),
            surface_tension: sigma,
            ..FluidParams::default()
        };
        let c = Vec3::splat(0.5 * side);
        let half = Vec3::new(a, 0.5 * a, 0.5 * a);
        let particles = fill_box(Aabb::new(c - half, c + half), s);
        let volume = particles.len() as f32 * s * s * s;
        let radius = (3.0 * volume / (4.0 * std::f32::consts::PI)).cbrt();
        let fluid = CpuFluid::new(params, &particles).unwrap();
        Self {
            params,
            fluid,
            radius,
        }
    }

    /// Rayleigh's l = 2 period for this drop.
    fn rayleigh_period(&self) -> f32 {
        let p = &self.params;
        let r = self.radius;
        2.0 * std::f32::consts::PI * (p.rest_density * r * r * r / (8.0 * p.surface_tension)).sqrt()
    }
}

/// Covariance of the positions about their centre.
fn covariance(ps: &[ParticleState]) -> (Vec3, Mat3) {
    let n = ps.len() as f32;
    let c = ps.iter().map(|p| p.position).sum::<Vec3>() / n;
    let mut m = Mat3::ZERO;
    for p in ps {
        let d = p.position - c;
        m += Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    (c, m * (1.0 / n))
}

/// Eigenvalues of a symmetric 3×3 matrix, ascending (the trigonometric
/// closed form).
fn eigenvalues(m: Mat3) -> [f32; 3] {
    let m = m.as_dmat3();
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let off = a.y * a.y + a.z * a.z + b.z * b.z;
    let q = (a.x + b.y + c.z) / 3.0;
    let p2 = (a.x - q).powi(2) + (b.y - q).powi(2) + (c.z - q).powi(2) + 2.0 * off;
    if p2 < 1e-30 {
        return [q as f32; 3];
    }
    let p = (p2 / 6.0).sqrt();
    let shifted = (m - glam::DMat3::from_diagonal(glam::DVec3::splat(q))) * (1.0 / p);
    let phi = (0.5 * shifted.determinant()).clamp(-1.0, 1.0).acos() / 3.0;
    let big = q + 2.0 * p * phi.cos();
    let small = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [small as f32, (3.0 * q - big - small) as f32, big as f32]
}

/// The smallest over the largest principal radius of gyration.
fn roundness(ps: &[ParticleState]) -> f32 {
    let e = eigenvalues(covariance(ps).1);
    (e[0] / e[2]).sqrt()
}

/// One sample of a run: time, the l = 2 elongation along the box's long
/// axis (⟨x²⟩ − (⟨y²⟩ + ⟨z²⟩)/2, m²), roundness, the mean pressure of the
/// particles within R/2 of the centre, and the fastest particle.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f32,
    elongation: f32,
    roundness: f32,
    inner_pressure: f32,
    vmax: f32,
}

fn sample(drop: &Drop) -> Sample {
    let ps = drop.fluid.particles();
    let (c, m) = covariance(&ps);
    let inner: Vec<f32> = ps
        .iter()
        .filter(|p| (p.position - c).length() < 0.5 * drop.radius)
        .map(|p| p.pressure)
        .collect();
    Sample {
        t: drop.fluid.time() as f32,
        elongation: m.col(0).x - 0.5 * (m.col(1).y + m.col(2).z),
        roundness: roundness(&ps),
        inner_pressure: inner.iter().sum::<f32>() / inner.len().max(1) as f32,
        vmax: ps.iter().map(|p| p.velocity.length()).fold(0.0, f32::max),
    }
}

/// Runs `seconds` in frames of 1/60 s, a sample after each.
fn run(drop: &mut Drop, seconds: f32) -> Vec<Sample> {
    let frames = (seconds * 60.0).round() as usize;
    (0..frames)
        .map(|_| {
            drop.fluid.step(1.0 / 60.0);
            sample(drop)
        })
        .collect()
}

/// The l = 2 oscillation's period: twice the time between the first two
/// times the elongation crosses zero (the drop passing through round).
fn period(samples: &[Sample]) -> Option<f32> {
    let crossings: Vec<f32> = samples
        .windows(2)
        .filter(|w| w[0].elongation * w[1].elongation < 0.0)
        .map(|w| {
            let (a, b) = (w[0].elongation, w[1].elongation);
            w[0].t + (w[1].t - w[0].t) * a / (a - b)
        })
        .collect();
    (crossings.len() >= 2).then(|| 2.0 * (crossings[1] - crossings[0]))
}

/// The principal radii of gyration's ratio from the last `seconds` of a
/// run: its mean.
fn settled_roundness(samples: &[Sample], seconds: f32) -> f32 {
    let end = samples.last().unwrap().t;
    let tail: Vec<f32> = samples
        .iter()
        .filter(|s| s.t >= end - seconds)
        .map(|s| s.roundness)
        .collect();
    tail.iter().sum::<f32>() / tail.len() as f32
}

#[test]
fn a_blob_becomes_round_and_without_surface_tension_stays_a_box() {
    // some viscosity (0.1 Pa·s, against the period's 0.001) so it settles
    // within the test: Rayleigh's damping time R² / (5ν) is then 3 s
    let mut drop = Drop::new(0.005, 20, 0.0728, 0.1);
    let samples = run(&mut drop, 2.5);
    let round = settled_roundness(&samples, 0.5);
    let vmax = samples.iter().map(|s| s.vmax).fold(0.0, f32::max);
    eprintln!("σ 0.0728 N/m: settled roundness {round:.3}, fastest {vmax:.3} m/s");
    assert!(round > 0.95, "the drop is not round: {round:.3}");
    assert_no_clumping(&drop);
    let mut control = Drop::new(0.005, 20, 0.0, 0.1);
    let samples = run(&mut control, 1.0);
    let round = settled_roundness(&samples, 0.5);
    eprintln!("σ 0: roundness {round:.3}");
    assert!(
        round < 0.6,
        "with no surface tension the box rounded: {round:.3}"
    );
}

/// No two particles closer than half a spacing: the cohesion's repulsive
/// core (and the pressure) keep them apart.
fn assert_no_clumping(drop: &Drop) {
    let ps = drop.fluid.particles();
    let s = drop.params.particle_spacing;
    let mut nearest = f32::MAX;
    for (i, a) in ps.iter().enumerate() {
        for b in &ps[i + 1..] {
            nearest = nearest.min((a.position - b.position).length());
        }
    }
    eprintln!("nearest neighbours {:.3} spacings apart", nearest / s);
    assert!(nearest > 0.5 * s, "clumped: {:.3} spacings", nearest / s);
}

/// Rayleigh's period within 10 % at R and 2R (the same 2 000 particles at
/// twice the spacing: the same σ gives the same physics at any spacing)
/// and at σ and 4σ.
#[test]
#[ignore = "long: three drops, 9 simulated seconds on the CPU backend"]
fn the_drop_oscillates_with_rayleighs_period() {
    for (s, sigma, seconds) in [
        (0.005, 0.0728, 2.2),
        (0.01, 0.0728, 6.0),
        (0.005, 0.2912, 1.2),
    ] {
        let mut drop = Drop::new(s, 20, sigma, 0.001);
        let rayleigh = drop.rayleigh_period();
        let samples = run(&mut drop, seconds);
        let measured = period(&samples).expect("no oscillation");
        eprintln!(
            "R {:.4} m, σ {sigma} N/m: period {measured:.3} s against Rayleigh's {rayleigh:.3} s ({:+.1} %)",
            drop.radius,
            100.0 * (measured / rayleigh - 1.0)
        );
        assert!((measured / rayleigh - 1.0).abs() < 0.1);
    }
}

/// The mean pressure over the last half of a `seconds` run of the
/// particles within R/2 of the drop's centre.
fn inner_pressure(drop: &mut Drop, seconds: f32) -> f32 {
    let samples = run(drop, seconds);
    let tail = &samples[samples.len() / 2..];
    tail.iter().map(|s| s.inner_pressure).sum::<f32>() / tail.len() as f32
}

/// The Laplace pressure, from two resting drops: what the solver reports
/// inside a drop is 2σ/R plus the pressure under a flat surface of the same
/// water (the cohesion's own pull on the bulk, the same for both), so the
/// difference between the drops is 2σ (1/R1 − 1/R2). Within 20 %. At
/// 4 × 0.0728 N/m: at 0.0728 the difference (0.9 Pa) is below what the
/// drops' residual motion moves the mean by.
#[test]
#[ignore = "long: two drops, 10 simulated seconds on the CPU backend"]
fn the_drop_holds_laplaces_pressure() {
    let sigma = 0.2912;
    let mut small = Drop::new(0.005, 20, sigma, 0.1);
    let mut large = Drop::new(0.005, 28, sigma, 0.1);
    let (p_small, p_large) = (
        inner_pressure(&mut small, 5.0),
        inner_pressure(&mut large, 5.0),
    );
    let measured = p_small - p_large;
    let expected = 2.0 * sigma * (1.0 / small.radius - 1.0 / large.radius);
    eprintln!(
        "inside R = {:.4} m: {p_small:.2} Pa, R = {:.4} m: {p_large:.2} Pa; difference {measured:.2} Pa against 2σ (1/R1 − 1/R2) = {expected:.2} Pa ({:+.0} %)",
        small.radius,
        large.radius,
        100.0 * (measured / expected - 1.0)
    );
    assert!((measured / expected - 1.0).abs() < 0.2);
}

/// The contact angle of a drop resting on the floor in zero gravity, for
/// `adhesion`: a cube of water let go on the floor settles into a spherical
/// cap, whose height h and volume V give the sphere's radius
/// R = (3V / (π h²) + h) / 3 and cos θ = 1 − h / R.
fn contact_angle(adhesion: f32) -> f32 {
    let s = 0.005;
    let cells = 12.0;
    let side = 4.0 * cells * s;
    let params = FluidParams {
        particle_spacing: s,
        gravity: Vec3::ZERO,
        viscosity: 0.1,
        container: Aabb::new(Vec3::ZERO, Vec3::splat(side)),
        surface_tension: 0.2912,
        adhesion,
        ..FluidParams::default()
    };
    let c = 0.5 * side;
    let a = 0.5 * cells * s;
    let block = Aabb::new(
        Vec3::new(c - a, 0.0, c - a),
        Vec3::new(c + a, 2.0 * a, c + a),
    );
    let particles = fill_box(block, s);
    let mut fluid = CpuFluid::new(params, &particles).unwrap();
    run_fluid(&mut fluid, 3.0);
    let ps = fluid.particles();
    let height = ps.iter().map(|p| p.position.y).fold(0.0, f32::max) + 0.5 * s;
    let volume = ps.len() as f32 * s * s * s;
    let radius = (3.0 * volume / (std::f32::consts::PI * height * height) + height) / 3.0;
    let bottom = ps.iter().map(|p| p.position.y).fold(f32::MAX, f32::min);
    eprintln!(
        "adhesion {adhesion}: cap height {height:.4} m, sphere radius {radius:.4} m, lowest particle {bottom:.4} m"
    );
    (1.0 - height / radius).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The contact angle falls as adhesion rises, within 25° of Young–Dupré's
/// cos θ = 2 · adhesion − 1 (the angles measured are in docs/physics.md; at
/// adhesion 1 the water wets the floor completely, spreads to the walls
/// and climbs them, and has no angle to measure).
#[test]
#[ignore = "long: three drops, 9 simulated seconds on the CPU backend"]
fn adhesion_sets_the_contact_angle() {
    let angles: Vec<(f32, f32)> = [0.25, 0.5, 0.75]
        .into_iter()
        .map(|a| (a, contact_angle(a)))
        .collect();
    for (a, theta) in &angles {
        let ideal = (2.0 * a - 1.0f32).clamp(-1.0, 1.0).acos().to_degrees();
        eprintln!("adhesion {a}: contact angle {theta:.0}° (Young–Dupré {ideal:.0}°)");
        assert!((theta - ideal).abs() < 25.0, "adhesion {a}: {theta:.0}°");
    }
    for w in angles.windows(2) {
        assert!(
            w[1].1 < w[0].1,
            "more adhesion, no smaller angle: {angles:?}"
        );
    }
}

fn run_fluid(fluid: &mut CpuFluid, seconds: f32) {
    for _ in 0..(seconds * 60.0).round() as usize {
        fluid.step(1.0 / 60.0);
    }
}
