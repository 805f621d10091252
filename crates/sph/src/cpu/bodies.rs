//! The twin of `sph::body_forces` and `sph::body_sum`: what the fluid gave
//! each coupled collider in one sub-step, from the sub-step's sorted arrays.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::Vec3;

use super::grid::v3;
use super::passes::{constrain_watching, pointer_accel};
use super::surface::collider_adhesion;
use super::walls::{collider_surface, wall_density_fraction};
use crate::BodyImpulse;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::kernel;

/// A sub-step's sorted arrays, as the passes after integrate see them.
pub struct BodyInputs<'a> {
    pub pos: &'a [Vec3],
    pub vel: &'a [Vec3],
    /// (density, pressure) per slot.
    pub state: &'a [[f32; 2]],
    /// WCSPH: the acceleration per slot, and the external force per slot
    /// (N); DFSPH ignores both (`vel` is already integrated).
    pub accel: &'a [Vec3],
    pub ext: &'a [Vec3],
    pub pre_integrated: bool,
}

/// Body `b`'s share of the walls' gradient at `p` (points into the body).
fn body_share(sp: &SimParams, colliders: &[GpuCollider], b: usize, p: Vec3) -> Vec3 {
    let (dist, n) = collider_surface(sp, &colliders[b], p);
    let g = -(2.0 / sp.h) * kernel::wall_g(dist / sp.h) * n;
    if sp.wall_union == 0 {
        return g;
    }
    let empty = 1.0 - wall_density_fraction(sp, colliders, p);
    empty * g / (1.0 - kernel::wall_phi(dist / sp.h))
}

/// The velocity change body `b`'s constraint gave slot `i`: integrate's
/// constraints replayed from the same velocity.
fn constraint_dv(
    sp: &SimParams,
    colliders: &[GpuCollider],
    b: usize,
    input: &BodyInputs,
    i: usize,
) -> Vec3 {
    let p0 = input.pos[i];
    let mut v = input.vel[i];
    if !input.pre_integrated {
        let a = input.accel[i] + input.ext[i] / sp.mass + pointer_accel(sp, p0);
        v += a * sp.dt;
    }
    let speed = v.length();
    if speed > sp.max_speed {
        v *= sp.max_speed / speed;
    }
    constrain_watching(sp, colliders, p0 + v * sp.dt, v, Some(b)).2
}

/// The impulse and angular impulse (about each body's centre) the fluid
/// gave each of the first `sp.num_bodies` colliders in the sub-step.
pub fn body_impulses(
    sp: &SimParams,
    colliders: &[GpuCollider],
    input: &BodyInputs,
) -> Vec<BodyImpulse> {
    (0..sp.num_bodies as usize)
        .map(|b| {
            let c = &colliders[b];
            let center = v3(c.prev_center).lerp(v3(c.center), sp.substep_alpha);
            let mut out = BodyImpulse::default();
            for i in 0..input.pos.len() {
                let p = input.pos[i];
                if collider_surface(sp, c, p).0 > 4.0 * sp.h {
                    continue;
                }
                let [rho, pressure] = input.state[i];
                let kappa = pressure / (rho * rho);
                let dv = -sp.dt * kappa * sp.rest_density * body_share(sp, colliders, b, p)
                    + constraint_dv(sp, colliders, b, input, i)
                    + sp.dt * collider_adhesion(sp, c, p);
                let j = -sp.mass * dv;
                out.impulse += j;
                out.angular_impulse += (p - center).cross(j);
            }
            out
        })
        .collect()
}
