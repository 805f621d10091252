//! The CPU twin of `dfsph::normals` and `dfsph::surface_tension`: Akinci,
//! Akinci & Teschner 2013's cohesion, curvature and adhesion, added to the
//! non-pressure accelerations before the density solve.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::Vec3;
use rayon::prelude::*;

use super::dfsph::Pass;
use super::grid::v3;
use super::walls::collider_surface;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::kernel;

impl Pass<'_> {
    /// `dfsph::normals`: Akinci's surface normal n_i = H Σ_j (m / ρ_j) ∇W_ij
    /// (H = 2h, the cohesion's reach): zero inside the water, of length
    /// about 1 at its surface, pointing into it (∇W_ij points from i to j).
    pub fn normals(&self, state: &[[f32; 2]]) -> Vec<Vec3> {
        let sp = self.sp;
        (0..self.len())
            .into_par_iter()
            .map(|i| {
                let mut n = Vec3::ZERO;
                self.lists.each(i, |j, grad| n += grad / state[j][0]);
                2.0 * sp.h * sp.mass * n
            })
            .collect()
    }

    /// `dfsph::surface_tension`: adds to `accel` the cohesion and curvature
    /// of each pair, K_ij = 2ρ0 / (ρ_i + ρ_j) times −γ (m C(r) x̂_ij +
    /// n_i − n_j), and the walls' adhesion.
    pub fn surface_tension(&self, state: &[[f32; 2]], normals: &[Vec3], accel: &mut [Vec3]) {
        let sp = self.sp;
        let reach = 2.0 * sp.h;
        accel.par_iter_mut().enumerate().for_each(|(i, a)| {
            let p = self.at(i);
            let rho_i = state[i][0];
            let mut f = Vec3::ZERO;
            self.lists.each_with_distance(i, |j, _, r| {
                if r > 1e-9 * sp.h {
                    let d = p - self.at(j);
                    let k = 2.0 * sp.rest_density / (rho_i + state[j][0]);
                    let cohesion = sp.mass * kernel::cohesion(r, reach) / r * d;
                    f -= k * (cohesion + normals[i] - normals[j]);
                }
            });
            *a += sp.cohesion * f + wall_adhesion(sp, self.colliders, p);
        });
    }
}

/// `wall_adhesion` in `shaders/sph/common.wgsl`: the acceleration the
/// container's faces and the colliders pull slot p towards them with, each
/// as a plane wall of rest density: β ρ0 G_A(d) along the way to it.
pub fn wall_adhesion(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> Vec3 {
    if sp.adhesion <= 0.0 {
        return Vec3::ZERO;
    }
    let reach = 2.0 * sp.h;
    let pull = |d: f32| sp.adhesion * sp.rest_density * kernel::wall_adhesion(d.max(0.0), reach);
    let (lo, hi) = (p - v3(sp.wall_min), v3(sp.wall_max) - p);
    let mut a = Vec3::ZERO;
    for axis in 0..3 {
        a += (pull(hi[axis]) - pull(lo[axis])) * Vec3::AXES[axis];
    }
    for c in colliders {
        a += collider_adhesion(sp, c, p);
    }
    a
}

/// One collider's share of [`wall_adhesion`] (what a body pulls the water
/// with, and takes back: `body_forces`).
pub fn collider_adhesion(sp: &SimParams, c: &GpuCollider, p: Vec3) -> Vec3 {
    if sp.adhesion <= 0.0 {
        return Vec3::ZERO;
    }
    let (dist, n) = collider_surface(sp, c, p);
    let g = kernel::wall_adhesion(dist.max(0.0), 2.0 * sp.h);
    -sp.adhesion * sp.rest_density * g * n
}
