//! The twin of the WCSPH particle passes: density (`sph::density`), forces
//! (`sph::forces`), integration and the constraints every solver shares
//! (`sph::integrate`), the pointer.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use super::grid::{Grid, v3};
use super::walls::*;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::kernel;

/// `sph::density`: (density, pressure) per sorted slot.
pub fn density(grid: &Grid, colliders: &[GpuCollider]) -> Vec<[f32; 2]> {
    let sp = grid.sp;
    let h = sp.h;
    grid.pos
        .par_iter()
        .map(|pi| {
            let p = pi.truncate();
            let mut sum = 0.0;
            grid.for_neighbours(p, |j| {
                let r2 = (p - grid.pos[j].truncate()).length_squared();
                if r2 < 4.0 * h * h {
                    sum += kernel::w(r2.sqrt(), h);
                }
            });
            let rho = sp.mass * sum + sp.rest_density * wall_density_fraction(sp, colliders, p);
            [rho, sp.stiffness * (rho - sp.rest_density).max(0.0)]
        })
        .collect()
}

/// `sph::forces`: acceleration per sorted slot (external forces excluded).
pub fn forces(
    grid: &Grid,
    vel: &[Vec4],
    state: &[[f32; 2]],
    colliders: &[GpuCollider],
) -> Vec<Vec3> {
    let sp = grid.sp;
    let h = sp.h;
    (0..grid.pos.len())
        .into_par_iter()
        .map(|i| {
            let p = grid.pos[i].truncate();
            let v = vel[i].truncate();
            let [rho_i, p_i] = state[i];
            let mut f_pressure = Vec3::ZERO;
            let mut f_viscous = Vec3::ZERO;
            grid.for_neighbours(p, |j| {
                let d = p - grid.pos[j].truncate();
                let r2 = d.length_squared();
                if r2 >= 4.0 * h * h || r2 <= 0.0 {
                    return;
                }
                let r = r2.sqrt();
                let [rho_j, p_j] = state[j];
                let grad = kernel::dw_pressure(r, h) / r * d;
                f_pressure -= (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j)) * grad;
                f_viscous += (vel[j].truncate() - v) / rho_j * kernel::lap(r, h);
            });
            let walls =
                -p_i * sp.rest_density / (rho_i * rho_i) * wall_density_gradient(sp, colliders, p);
            sp.mass * (f_pressure + sp.viscosity * f_viscous / rho_i) + walls + v3(sp.gravity)
        })
        .collect()
}

/// `sph::integrate` for one particle: new position and velocity.
pub fn integrate(
    sp: &SimParams,
    colliders: &[GpuCollider],
    p: Vec3,
    v: Vec3,
    accel: Vec3,
) -> (Vec3, Vec3) {
    let a = accel + pointer_accel(sp, p);
    let mut v = v + a * sp.dt;
    let speed = v.length();
    if speed > sp.max_speed {
        v *= sp.max_speed / speed;
    }
    constrain(sp, colliders, p + v * sp.dt, v)
}

/// `constrain` in `shaders/sph/common.wgsl`: colliders, then the container.
pub fn constrain(sp: &SimParams, colliders: &[GpuCollider], p: Vec3, v: Vec3) -> (Vec3, Vec3) {
    let (p, v, _) = constrain_watching(sp, colliders, p, v, None);
    (p, v)
}

/// `constrain_watching`: [`constrain`], and the velocity change collider
/// `watched` gave.
pub fn constrain_watching(
    sp: &SimParams,
    colliders: &[GpuCollider],
    p: Vec3,
    v: Vec3,
    watched: Option<usize>,
) -> (Vec3, Vec3, Vec3) {
    let (mut p, mut v, mut dv) = (p, v, Vec3::ZERO);
    for (i, c) in colliders.iter().enumerate() {
        let s = collider_surface(sp, c, p);
        if s.0 < 0.0 {
            p -= s.0 * s.1;
            let after = collide(sp, v, s.1, collider_point_velocity(sp, c, p));
            if watched == Some(i) {
                dv += after - v;
            }
            v = after;
        }
    }
    let (lo, hi) = (v3(sp.wall_min), v3(sp.wall_max));
    for k in 0..3 {
        if p[k] < lo[k] {
            p[k] = lo[k];
            v = collide(sp, v, Vec3::AXES[k], Vec3::ZERO);
        }
        if p[k] > hi[k] {
            p[k] = hi[k];
            v = collide(sp, v, -Vec3::AXES[k], Vec3::ZERO);
        }
    }
    (p, v, dv)
}

fn collide(sp: &SimParams, v: Vec3, n: Vec3, wall_velocity: Vec3) -> Vec3 {
    let rel = v - wall_velocity;
    let vn = rel.dot(n);
    if vn >= 0.0 {
        return v;
    }
    let tangential = rel - vn * n;
    wall_velocity + (1.0 - sp.friction) * tangential - sp.restitution * vn * n
}

pub fn pointer_accel(sp: &SimParams, p: Vec3) -> Vec3 {
    if sp.pointer_strength == 0.0 {
        return Vec3::ZERO;
    }
    let dir = v3(sp.pointer_dir);
    let rel = p - v3(sp.pointer_origin);
    let along = rel.dot(dir).max(0.0);
    let radial = rel - along * dir;
    let dist = radial.length();
    if dist >= sp.pointer_radius || dist < 1e-6 {
        return Vec3::ZERO;
    }
    sp.pointer_strength * (1.0 - dist / sp.pointer_radius) * (radial / dist)
}
