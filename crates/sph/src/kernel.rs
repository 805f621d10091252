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
