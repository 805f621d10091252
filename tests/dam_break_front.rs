//! The surge front of a collapsing column against the experiment every
//! dam-break code is checked against: Martin & Moyce (1952), "An experimental
//! study of the collapse of liquid columns on a rigid horizontal plane",
//! Phil. Trans. R. Soc. A 244, their column twice as tall as it is wide
//! (n² = 2). In their units the front Z = x / a (a the column's width) is a
//! function of T = t √(2g / a) alone, whatever a is, so a 0.2 m column in
//! our tank is the same flow as their 2.25-inch one.
//!
//! Both solvers; the tank is quasi-2-D (0.1 m deep, free-slip side walls).

mod common;

use common::{assert_sane, fit_line, frame, gpu, serial};
use glam::Vec3;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, Fluid, FluidParams, Solver};

/// Martin & Moyce's Fig. 3, n² = 2, a = 2.25 in: (T, Z), read off the plot.
const MARTIN_MOYCE: [(f32, f32); 6] = [
    (0.83, 1.22),
    (1.22, 1.47),
    (2.00, 2.29),
    (2.55, 3.00),
    (3.35, 4.13),
    (4.03, 4.94),
];

fn martin_moyce(t: f32) -> f32 {
    let w = MARTIN_MOYCE.windows(2).find(|w| t <= w[1].0).unwrap();
    let ((t0, z0), (t1, z1)) = (w[0], w[1]);
    z0 + (z1 - z0) * (t - t0) / (t1 - t0)
}

const A: f32 = 0.2;
const DEPTH: f32 = 0.1;
const S: f32 = 0.0125;

/// The front: the largest x with at least one row of particles across the
/// tank's depth at or beyond it, so a lone droplet ahead does not count.
fn front(xs: &mut [f32]) -> f32 {
    xs.sort_by(|a, b| b.total_cmp(a));
    let row = (DEPTH / S).round() as usize;
    xs[row - 1]
}

/// The front Z(T) sampled every frame from T = 1.5 (the surge formed) to 4.
fn front_curve(solver: Solver) -> Vec<(f32, f32)> {
    let _serial = serial();
    let g = gpu();
    let params = FluidParams {
        solver,
        particle_spacing: S,
        container: Aabb::new(Vec3::ZERO, Vec3::new(6.0 * A, 3.0 * A, DEPTH)),
        ..FluidParams::default()
    };
    let particles = fill_box(Aabb::new(Vec3::ZERO, Vec3::new(A, 2.0 * A, DEPTH)), S);
    let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    let time_scale = (2.0 * params.gravity.length() / A).sqrt();
    let mut curve = Vec::new();
    // frames of 1/240 s: T advances 0.04 a frame
    loop {
        frame(&mut fluid, 1.0 / 240.0);
        let ps = fluid.read_particles().unwrap();
        let t = fluid.time() as f32 * time_scale;
        if t > 4.0 {
            break;
        }
        if t < 1.5 {
            continue;
        }
        assert_sane(&params, &ps);
        let mut xs: Vec<f32> = ps.iter().map(|p| p.position.x).collect();
        curve.push((t, front(&mut xs) / A));
    }
    curve
}

/// The surge's speed dZ/dT over 1.5 ≤ T ≤ 4 within 10 % of the
/// experiment's, and the front at most 0.6 a ahead of or behind it.
///
/// Why a speed and a bounded offset rather than Z itself: the experiment's
/// column took a moment to be released, a column released at once is
/// ahead of it by a nearly constant time, and published simulations of it
/// commonly run ahead by such a shift. Ours is a lead of
/// about 0.3 a (T ≈ 0.25, 25 ms for this column) with the speed within a
/// few per cent; 0.6 a bounds the shift, the speed checks the physics (half
/// the gravity, twice the viscosity or a wrong pressure force change it).
fn check(solver: Solver) {
    let curve = front_curve(solver);
    let reference: Vec<(f32, f32)> = curve.iter().map(|&(t, _)| (t, martin_moyce(t))).collect();
    let (ours, theirs) = (fit_line(&curve).0, fit_line(&reference).0);
    let offset = curve
        .iter()
        .zip(&reference)
        .map(|((_, z), (_, zr))| z - zr)
        .sum::<f32>()
        / curve.len() as f32;
    for ((t, z), (_, zr)) in curve.iter().zip(&reference).step_by(12) {
        eprintln!("{solver:?}: T {t:.2}, Z {z:.3}, Martin & Moyce {zr:.3}");
    }
    eprintln!(
        "{solver:?}: dZ/dT {ours:.3} against Martin & Moyce's {theirs:.3}, mean lead {offset:.3} a"
    );
    assert!(curve.len() > 40, "only {} samples", curve.len());
    assert!(
        (ours - theirs).abs() < 0.1 * theirs,
        "{solver:?}: the surge runs at dZ/dT = {ours:.3}, the experiment at {theirs:.3}"
    );
    assert!(
        offset.abs() < 0.6,
        "{solver:?}: the front is {offset:.3} a off the experiment"
    );
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn dfsph_front_follows_martin_and_moyce() {
    check(Solver::Dfsph);
}

#[test]
#[ignore = "long: cargo test -- --ignored --skip known_limit"]
fn wcsph_front_follows_martin_and_moyce() {
    check(Solver::Wcsph);
}
