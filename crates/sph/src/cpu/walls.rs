//! The twin of the boundary terms in `shaders/sph/common.wgsl`: the
//! colliders' and the container's surfaces, and the analytic share of rest
//! fluid beyond them in density and its gradient.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::Vec3;

use super::grid::v3;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::kernel;

/// `collider_point_velocity`: the solid's velocity at `x`.
pub fn collider_point_velocity(sp: &SimParams, c: &GpuCollider, x: Vec3) -> Vec3 {
    let center = v3(c.prev_center).lerp(v3(c.center), sp.substep_alpha);
    v3(c.velocity) + v3(c.angular_velocity).cross(x - center)
}

/// Signed distance and outward normal of a collider at `p`.
pub fn collider_surface(sp: &SimParams, c: &GpuCollider, p: Vec3) -> (f32, Vec3) {
    let center = v3(c.prev_center).lerp(v3(c.center), sp.substep_alpha);
    if c.kind == 1 {
        let d = p - center;
        let len = d.length();
        let n = if len > 1e-12 { d / len } else { Vec3::Y };
        return (len - c.half_extents[0], n);
    }
    let rot = glam::Quat::from_array(c.rotation);
    let local = rot.conjugate() * (p - center);
    let q = local.abs() - v3(c.half_extents);
    let (dist, n_local) = if q.cmpgt(Vec3::ZERO).any() {
        let outside = q.max(Vec3::ZERO);
        let dist = outside.length();
        (dist, local.signum() * outside / dist)
    } else {
        let dist = q.max_element();
        let axis = if q.x >= q.y && q.x >= q.z {
            0
        } else if q.y >= q.z {
            1
        } else {
            2
        };
        let sign = if local[axis] >= 0.0 { 1.0 } else { -1.0 };
        (dist, Vec3::AXES[axis] * sign)
    };
    (dist, rot * n_local)
}

/// `wall_density_fraction`: the walls as a union, 1 − Π(1 − φ_k) (DFSPH),
/// or as the seed's sum (WCSPH).
pub fn wall_density_fraction(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> f32 {
    if sp.wall_union == 0 {
        return wall_sum_fraction(sp, colliders, p);
    }
    let lo = (p - v3(sp.wall_min)) / sp.h;
    let hi = (v3(sp.wall_max) - p) / sp.h;
    let mut empty: f32 = (0..3)
        .map(|k| (1.0 - kernel::wall_phi(lo[k])) * (1.0 - kernel::wall_phi(hi[k])))
        .product();
    for c in colliders {
        empty *= 1.0 - kernel::wall_phi(collider_surface(sp, c, p).0 / sp.h);
    }
    1.0 - empty
}

/// The gradient of [`wall_density_fraction`] (points into the walls).
pub fn wall_density_gradient(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> Vec3 {
    if sp.wall_union == 0 {
        return wall_sum_gradient(sp, colliders, p);
    }
    wall_terms(sp, colliders, p).gradient
}

/// `wall_sum_fraction`: the seed's Σ φ_k.
pub fn wall_sum_fraction(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> f32 {
    let lo = (p - v3(sp.wall_min)) / sp.h;
    let hi = (v3(sp.wall_max) - p) / sp.h;
    let mut phi: f32 = (0..3)
        .map(|k| kernel::wall_phi(lo[k]) + kernel::wall_phi(hi[k]))
        .sum();
    for c in colliders {
        phi += kernel::wall_phi(collider_surface(sp, c, p).0 / sp.h);
    }
    phi
}

/// `wall_sum_gradient`: the gradient of [`wall_sum_fraction`].
pub fn wall_sum_gradient(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> Vec3 {
    let lo = (p - v3(sp.wall_min)) / sp.h;
    let hi = (v3(sp.wall_max) - p) / sp.h;
    let k = 2.0 / sp.h;
    let mut g = k * Vec3::new(
        kernel::wall_g(hi.x) - kernel::wall_g(lo.x),
        kernel::wall_g(hi.y) - kernel::wall_g(lo.y),
        kernel::wall_g(hi.z) - kernel::wall_g(lo.z),
    );
    for c in colliders {
        let (dist, n) = collider_surface(sp, c, p);
        g -= k * kernel::wall_g(dist / sp.h) * n;
    }
    g
}

/// `WallTerms` in `shaders/sph/common.wgsl`.
#[derive(Clone, Copy, Debug)]
pub struct WallTerms {
    /// The union's gradient (points into the walls).
    pub gradient: Vec3,
    /// Σ_k v_k · (wall k's share of the gradient).
    pub moving: f32,
    /// The union's volume fraction 1 − Π_k (1 − φ_k).
    pub fraction: f32,
    /// How squarely the solids face each other where a dynamic body is one
    /// of them: 1 − 2 |Σ g_k| / Σ |g_k| clamped to 0 ..= 1 (0 at one wall,
    /// an edge or a corner, or without a body; 1 where their pushes cancel).
    pub squeeze: f32,
}

/// `wall_terms` in `shaders/sph/common.wgsl`: the union's gradient, its sum
/// weighted by each wall's velocity, its volume fraction and the squeeze,
/// in one pass over the walls.
pub fn wall_terms(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> WallTerms {
    let lo = (p - v3(sp.wall_min)) / sp.h;
    let hi = (v3(sp.wall_max) - p) / sp.h;
    let k = 2.0 / sp.h;
    let mut empty = 1.0;
    let mut sum = Vec3::ZERO;
    let mut size = 0.0;
    let mut moving = 0.0;
    let mut body = false;
    for a in 0..3 {
        let (phi_lo, phi_hi) = (kernel::wall_phi(lo[a]), kernel::wall_phi(hi[a]));
        empty *= (1.0 - phi_lo) * (1.0 - phi_hi);
        let g_lo = k * kernel::wall_g(lo[a]) / (1.0 - phi_lo);
        let g_hi = k * kernel::wall_g(hi[a]) / (1.0 - phi_hi);
        sum += (g_hi - g_lo) * Vec3::AXES[a];
        size += g_lo + g_hi;
    }
    for (index, c) in colliders.iter().enumerate() {
        let (dist, n) = collider_surface(sp, c, p);
        let delta = dist / sp.h;
        let phi = kernel::wall_phi(delta);
        empty *= 1.0 - phi;
        let size_c = k * kernel::wall_g(delta) / (1.0 - phi);
        let g = -size_c * n;
        sum += g;
        size += size_c;
        moving += collider_point_velocity(sp, c, p).dot(g);
        body |= (index as u32) < sp.num_bodies && size_c > 0.0;
    }
    let squeeze = if body && size > 0.0 {
        (1.0 - 2.0 * sum.length() / size).clamp(0.0, 1.0)
    } else {
        0.0
    };
    WallTerms {
        gradient: empty * sum,
        moving: empty * moving,
        fraction: 1.0 - empty,
        squeeze,
    }
}
