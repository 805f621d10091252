//! CPU copies of the kernel functions in `shaders/sph/common.wgsl`.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use std::f32::consts::PI;

/// Cubic spline K(r, h), support 2h.
pub fn w(r: f32, h: f32) -> f32 {
    let q = r / h;
    let s = 1.0 / (PI * h * h * h);
    if q < 1.0 {
        s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    } else if q < 2.0 {
        let t = 2.0 - q;
        s * 0.25 * t * t * t
    } else {
        0.0
    }
}

/// The true dK/dr.
pub fn dw(r: f32, h: f32) -> f32 {
    let q = r / h;
    let s = 1.0 / (PI * h * h * h * h);
    if q < 1.0 {
        s * (-3.0 * q + 2.25 * q * q)
    } else if q < 2.0 {
        let t = 2.0 - q;
        s * (-0.75 * t * t)
    } else {
        0.0
    }
}

/// dK/dr used for pressure: the slope is held at its q = 2/3 value below 2/3.
pub fn dw_pressure(r: f32, h: f32) -> f32 {
    if r < 2.0 / 3.0 * h {
        -1.0 / (PI * h * h * h * h)
    } else {
        dw(r, h)
    }
}

/// Discrete Laplacian weight −2 (dK/dr) / r, never negative.
pub fn lap(r: f32, h: f32) -> f32 {
    let q = r / h;
    let s = 1.0 / (PI * h * h * h * h * h);
    if q < 1.0 {
        -2.0 * s * (-3.0 + 2.25 * q)
    } else if q < 2.0 {
        let t = 2.0 - q;
        2.0 * s * 0.75 * t * t / q
    } else {
        0.0
    }
}

/// Fraction of the kernel's volume beyond a plane at distance δh.
pub fn wall_phi(delta: f32) -> f32 {
    let x = delta.max(0.0);
    let (x2, x3) = (x * x, x * x * x);
    if x < 1.0 {
        x3 * x3 / 20.0 - 3.0 * x2 * x3 / 20.0 + x3 / 3.0 - 0.7 * x + 0.5
    } else if x < 2.0 {
        // in t = 2 − δ, so the tail is not a difference of O(6) terms in
        // f32 (which left it wrong by ~1e-6 near δ = 2)
        let t = 2.0 - x;
        let t5 = t * t * t * t * t;
        t5 * (3.0 - t) / 60.0
    } else {
        0.0
    }
}

/// −(dφ/dδ)/2: the kernel's mass on the plane at distance δh.
pub fn wall_g(delta: f32) -> f32 {
    let x = delta.max(0.0);
    let x2 = x * x;
    if x < 1.0 {
        -0.15 * x2 * x2 * x + 0.375 * x2 * x2 - 0.5 * x2 + 0.35
    } else if x < 2.0 {
        let t = 2.0 - x;
        t * t * t * t * (5.0 - 2.0 * t) / 40.0
    } else {
        0.0
    }
}

/// Σ_j |∇K|² over an infinite cubic lattice of spacing `s` (the centre
/// node adds nothing): what DFSPH's α denominator Σ_j |m ∇K_ij|² reads, per
/// unit mass squared, for a particle inside resting fluid.
pub fn lattice_gradient_sq(s: f32, h: f32) -> f32 {
    lattice_total(s, h, |r| (dw(r, h) as f64).powi(2))
}

/// Σ K over an infinite cubic lattice of spacing `s`, centred on a node:
/// what a particle inside resting fluid sums to, per unit mass.
pub fn lattice_sum(s: f32, h: f32) -> f32 {
    lattice_total(s, h, |r| w(r, h) as f64)
}

/// Σ f(r) over the nodes of a cubic lattice of spacing `s` within the
/// support 2h of its centre node (the centre included, at r = 0).
fn lattice_total(s: f32, h: f32, f: impl Fn(f32) -> f64) -> f32 {
    let reach = (2.0 * h / s).ceil() as i32;
    let mut sum = 0.0f64;
    for z in -reach..=reach {
        for y in -reach..=reach {
            for x in -reach..=reach {
                sum += f(s * ((x * x + y * y + z * z) as f32).sqrt());
            }
        }
    }
    sum as f32
}

/// Akinci et al. 2013's cohesion spline C(r) with support `reach` (their
/// h; ours is 2h): attraction between h/2 and h, repulsion below.
pub fn cohesion(r: f32, reach: f32) -> f32 {
    if r >= reach || r <= 0.0 {
        return 0.0;
    }
    let s = 32.0 / (PI * reach.powi(9));
    let t = (reach - r) * (reach - r) * (reach - r) * r * r * r;
    if 2.0 * r > reach {
        s * t
    } else {
        s * (2.0 * t - reach.powi(6) / 64.0)
    }
}

/// Akinci et al. 2013's adhesion spline A(r) with support `reach`: an
/// attraction between reach/2 and reach only.
pub fn adhesion(r: f32, reach: f32) -> f32 {
    if r >= reach || 2.0 * r <= reach {
        return 0.0;
    }
    let x = 2.0 * (2.0 * r - reach) * (reach - r) / reach;
    0.007 / reach.powf(3.25) * x.sqrt().sqrt()
}

/// Positive nodes and their weights of 8-point Gauss–Legendre quadrature
/// on [−1, 1] (the negative ones mirror them).
const GAUSS8: [(f32, f32); 4] = [
    (0.183_434_64, 0.362_683_8),
    (0.525_532_4, 0.313_706_65),
    (0.796_666_5, 0.222_381_03),
    (0.960_289_9, 0.101_228_54),
];

/// The adhesion a plane wall of rest density exerts, per unit β ρ0, on a
/// particle at distance `d`: ∫ A(|x|) (x·n)/|x| over the half-space beyond
/// the plane = π ∫_d^reach A(r) (r² − d²) dr (a sphere of radius r has
/// ∫ cos θ dS = π (r² − d²) beyond it). Eight Gauss–Legendre points over
/// the spline's support, on both backends (`wall_adhesion` in WGSL).
pub fn wall_adhesion(d: f32, reach: f32) -> f32 {
    let lo = d.max(0.5 * reach);
    if lo >= reach {
        return 0.0;
    }
    let (mid, half) = (0.5 * (reach + lo), 0.5 * (reach - lo));
    let mut sum = 0.0;
    // in pairs, as the WGSL sums them
    for (x, wt) in GAUSS8 {
        let (r_in, r_out) = (mid - half * x, mid + half * x);
        sum += wt
            * (adhesion(r_in, reach) * (r_in * r_in - d * d)
                + adhesion(r_out, reach) * (r_out * r_out - d * d));
    }
    PI * half * sum
}

/// ∫_0^1 t⁴ g(t) dt for the cohesion spline C(r) = 32/(π H⁹) H⁶ g(r/H):
/// with it a continuum of density ρ0 under pairwise forces γ m² C has the
/// surface tension σ = (π/8) ρ0² γ ∫ r⁴ C(r) dr = 4 ρ0² γ H² · this
/// (docs/physics.md, Surface tension): 7.457e-4.
pub fn cohesion_moment() -> f64 {
    let g = |t: f64| {
        let c = (1.0 - t).powi(3) * t.powi(3);
        if t > 0.5 { c } else { 2.0 * c - 1.0 / 64.0 }
    };
    // Simpson on each half (g is smooth on both)
    let n = 2000;
    let simpson = |a: f64, b: f64| {
        let step = (b - a) / n as f64;
        let mut s = 0.0;
        for k in 0..=n {
            let t = a + step * k as f64;
            let w = if k == 0 || k == n { 1.0 } else if k % 2 == 1 { 4.0 } else { 2.0 };
            s += w * t.powi(4) * g(t);
        }
        s * step / 3.0
    };
    simpson(0.0, 0.5) + simpson(0.5, 1.0)
}

/// ∫_0^reach d · wall_adhesion(d) dd: a plane wall's work of adhesion per
/// unit area, per unit β ρ0² (docs/physics.md, Adhesion).
pub fn adhesion_moment(reach: f32) -> f64 {
    let n = 400;
    let step = reach as f64 / n as f64;
    (0..n)
        .map(|k| {
            let d = step * (k as f64 + 0.5);
            d * wall_adhesion(d as f32, reach) as f64 * step
        })
        .sum()
}
