//! The CPU twin of the DFSPH passes (`shaders/dfsph/`, `sph/neighbours`):
//! the same arithmetic, pass by pass, in f32 with rayon, from the same
//! [`SimParams`]. [`crate::cpu::CpuFluid`] runs them in the GPU's order.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use crate::cpu::{
    Grid, WallTerms, constrain, pointer_accel, v3, wall_density_gradient, wall_terms,
};
use crate::gpu_types::{GpuCollider, SimParams};
use crate::kernel;

/// `FULL_FRACTION` in `shaders/dfsph/common.wgsl`.
pub const FULL_FRACTION: f32 = 0.8;
/// `MAX_ERROR_FACTOR` in `shaders/dfsph/common.wgsl`.
pub const MAX_ERROR_FACTOR: f32 = 20.0;

/// Neighbour lists in cell order, a row of `max` slots per particle, with
/// each pair's kernel gradient ∇W(x_i − x_j): computed once a sub-step,
/// read by the density pass and by every iteration of both solves (the
/// GPU recomputes it from the positions each time; the values are the
/// same).
#[derive(Clone, Debug, Default)]
pub struct Lists {
    pub max: usize,
    pub count: Vec<u32>,
    /// Row i holds slot i's neighbours in its first `count[i]` entries.
    pub index: Vec<u32>,
    /// ∇W of each entry of `index`.
    pub grad: Vec<Vec3>,
    /// |x_i − x_j| of each entry of `index`.
    pub dist: Vec<f32>,
}

impl Lists {
    pub fn len(&self) -> usize {
        self.count.len()
    }
    pub fn is_empty(&self) -> bool {
        self.count.is_empty()
    }
    pub fn count(&self, i: usize) -> usize {
        self.count[i] as usize
    }
    pub fn get(&self, i: usize, k: usize) -> usize {
        self.index[i * self.max + k] as usize
    }
    /// `f(j, ∇W_ij)` for each neighbour j of slot i, in list order.
    pub(crate) fn each(&self, i: usize, mut f: impl FnMut(usize, Vec3)) {
        let row = i * self.max..i * self.max + self.count(i);
        for (j, g) in self.index[row.clone()].iter().zip(&self.grad[row]) {
            f(*j as usize, *g);
        }
    }

    /// `f(j, ∇W_ij, r_ij)` for each neighbour j of slot i, in list order.
    pub(crate) fn each_with_distance(&self, i: usize, mut f: impl FnMut(usize, Vec3, f32)) {
        let row = i * self.max..i * self.max + self.count(i);
        let entries = self.index[row.clone()].iter().zip(&self.grad[row.clone()]);
        for ((j, g), r) in entries.zip(&self.dist[row]) {
            f(*j as usize, *g, *r);
        }
    }

    /// The GPU's layout (`shaders/dfsph/common.wgsl`): counts in [0, N),
    /// the k-th neighbour of slot i at N (1 + k) + i.
    pub fn gpu_layout(&self) -> Vec<u32> {
        let n = self.len();
        let mut data = vec![0u32; n * (1 + self.max)];
        for i in 0..n {
            data[i] = self.count[i];
            for k in 0..self.count(i) {
                data[n * (1 + k) + i] = self.get(i, k) as u32;
            }
        }
        data
    }
}

/// `sph::neighbours`, into `lists` (its rows reused from the last
/// sub-step where the count allows), with each pair's ∇W.
pub fn neighbours_into(grid: &Grid, max: u32, lists: &mut Lists) {
    let n = grid.pos.len();
    let max = max as usize;
    let h = grid.sp.h;
    lists.max = max;
    lists.count.resize(n, 0);
    lists.index.resize(n * max, 0);
    lists.grad.resize(n * max, Vec3::ZERO);
    lists.dist.resize(n * max, 0.0);
    lists
        .count
        .par_iter_mut()
        .zip(lists.index.par_chunks_mut(max))
        .zip(lists.grad.par_chunks_mut(max))
        .zip(lists.dist.par_chunks_mut(max))
        .enumerate()
        .for_each(|(i, (((count, index), grad), dist))| {
            let p = grid.pos[i].truncate();
            let mut k = 0;
            grid.for_neighbours(p, |j| {
                let d = p - grid.pos[j].truncate();
                let r2 = d.length_squared();
                if j != i && r2 < 4.0 * h * h && k < max {
                    // grad_w's arithmetic, its length taken once
                    let r = r2.sqrt();
                    index[k] = j as u32;
                    dist[k] = r;
                    grad[k] = if r <= 1e-9 * h {
                        Vec3::ZERO
                    } else {
                        kernel::dw(r, h) / r * d
                    };
                    k += 1;
                }
            });
            *count = k as u32;
        });
}

/// `sph::neighbours`: the lists, newly allocated.
pub fn neighbours(grid: &Grid, max: u32) -> Lists {
    let mut lists = Lists::default();
    neighbours_into(grid, max, &mut lists);
    lists
}

/// `grad_w` in `shaders/dfsph/common.wgsl`.
pub fn grad_w(sp: &SimParams, d: Vec3) -> Vec3 {
    let r = d.length();
    if r <= 1e-9 * sp.h {
        return Vec3::ZERO;
    }
    kernel::dw(r, sp.h) / r * d
}

/// `density_target` in `shaders/dfsph/density.wgsl`: ρ0, raised for a
/// particle squeezed between solids that face each other
/// ([`crate::cpu::WallTerms::squeeze`]) towards what it and the walls alone
/// (`walls`, their union's volume fraction) give.
pub fn density_target(sp: &SimParams, squeeze: f32, walls: f32) -> f32 {
    let alone = sp.mass * kernel::w(0.0, sp.h) + sp.rest_density * walls;
    sp.rest_density + squeeze * (alone - sp.rest_density).max(0.0)
}

/// `wall_rate` in `shaders/dfsph/common.wgsl`.
pub fn wall_rate(sp: &SimParams, colliders: &[GpuCollider], p: Vec3, v: Vec3) -> f32 {
    let t = wall_terms(sp, colliders, p);
    sp.rest_density * (v.dot(t.gradient) - t.moving)
}

/// What the walls give a slot, fixed for a sub-step (they depend on its
/// position only): computed once, read by every pass and iteration.
#[derive(Clone, Copy, Debug)]
pub struct WallCache {
    /// `wall_terms` at the slot.
    pub terms: WallTerms,
    /// `wall_density_gradient` at the slot (the pressure's wall term).
    pub push: Vec3,
}

/// What every DFSPH pass reads: the sub-step's parameters, the sorted
/// positions, their neighbour lists, the colliders and what the walls
/// give each slot.
pub struct Pass<'a> {
    pub sp: &'a SimParams,
    pub pos: &'a [Vec4],
    pub lists: &'a Lists,
    pub colliders: &'a [GpuCollider],
    walls: Vec<WallCache>,
}

impl<'a> Pass<'a> {
    pub fn new(
        sp: &'a SimParams,
        pos: &'a [Vec4],
        lists: &'a Lists,
        colliders: &'a [GpuCollider],
    ) -> Self {
        let walls = pos
            .par_iter()
            .map(|p| {
                let p = p.truncate();
                let terms = wall_terms(sp, colliders, p);
                // the union's gradient is the terms' own; the seed's sum
                // (WCSPH walls) is another function
                let push = if sp.wall_union != 0 {
                    terms.gradient
                } else {
                    wall_density_gradient(sp, colliders, p)
                };
                WallCache { terms, push }
            })
            .collect();
        Self {
            sp,
            pos,
            lists,
            colliders,
            walls,
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.pos.len()
    }

    pub(crate) fn at(&self, i: usize) -> Vec3 {
        self.pos[i].truncate()
    }

    /// `dfsph::density`: (ρ, the density solve's target) per sorted slot,
    /// and α.
    pub fn density(&self) -> (Vec<[f32; 2]>, Vec<f32>) {
        let (sp, h, m) = (self.sp, self.sp.h, self.sp.mass);
        (0..self.len())
            .into_par_iter()
            .map(|i| {
                let mut sum = kernel::w(0.0, h);
                let mut grad_sum = Vec3::ZERO;
                let mut grad_sq = 0.0;
                self.lists.each_with_distance(i, |_, grad, r| {
                    sum += kernel::w(r, h);
                    let g = m * grad;
                    grad_sum += g;
                    grad_sq += g.dot(g);
                });
                // the walls' share, gradient and squeeze in one pass
                let walls = self.walls[i].terms;
                let rho = m * sum + sp.rest_density * walls.fraction;
                grad_sum += sp.rest_density * walls.gradient;
                let denom = grad_sum.dot(grad_sum) + grad_sq;
                let floor = 1e-6 * (sp.rest_density / h) * (sp.rest_density / h);
                let alpha = if denom > floor {
                    1.0 / denom.max(walls.squeeze * sp.alpha_denom_floor)
                } else {
                    0.0
                };
                (
                    [rho, density_target(sp, walls.squeeze, walls.fraction)],
                    alpha,
                )
            })
            .unzip()
    }

    /// Velocity change of slot i from the pressures `kappa` (p / ρ²):
    /// −dt (Σ_j m (κ_i + κ_j) ∇K_ij + κ_i ρ0 ∇φ_i).
    fn pressure_dv(&self, i: usize, kappa: impl Fn(usize) -> f32) -> Vec3 {
        let sp = self.sp;
        let k_i = kappa(i);
        let mut dv = Vec3::ZERO;
        self.lists.each(i, |j, grad| {
            dv -= sp.mass * (k_i + kappa(j)) * grad;
        });
        dv -= k_i * sp.rest_density * self.walls[i].push;
        sp.dt * dv
    }

    /// Adds each slot's `pressure_dv` to `vel`.
    fn push(&self, vel: &mut [Vec3], kappa: impl Fn(usize) -> f32 + Sync) {
        let dv: Vec<Vec3> = (0..self.len())
            .into_par_iter()
            .map(|i| self.pressure_dv(i, &kappa))
            .collect();
        vel.iter_mut().zip(dv).for_each(|(v, d)| *v += d);
    }

    /// `dfsph::warm_start` for `solve` (0 divergence, 1 density): returns
    /// the kappa each slot starts from; `warm` is per sorted slot. Before
    /// the density solve, `vel` first gains dt `accel`.
    pub fn warm_start(
        &self,
        solve: usize,
        vel: &mut [Vec3],
        accel: &[Vec3],
        state: &[[f32; 2]],
        warm: &[[f32; 2]],
    ) -> Vec<f32> {
        let sp = self.sp;
        let share = if solve == 1 {
            sp.warm_density
        } else {
            sp.warm_divergence
        };
        // only particles at rest density or above (divergence: with enough
        // neighbours) start from their old pressure
        let threshold = if solve == 1 { 1.0 } else { FULL_FRACTION };
        let kappa = |i: usize| {
            if state[i][0] >= threshold * sp.rest_density {
                share * warm[i][solve]
            } else {
                0.0
            }
        };
        // once per slot, as dfsph::density sets them
        let start: Vec<f32> = (0..self.len()).map(kappa).collect();
        if solve == 1 {
            vel.iter_mut()
                .zip(accel)
                .for_each(|(v, a)| *v += sp.dt * *a);
        }
        self.push(vel, |j| start[j]);
        start
    }

    /// The compression rate D ρ_i / Dt of the velocities `vel`.
    fn rate(&self, vel: &[Vec3], i: usize) -> f32 {
        let (sp, v) = (self.sp, vel[i]);
        let t = &self.walls[i].terms;
        // wall_rate, from the cached terms
        let mut rate = sp.rest_density * (v.dot(t.gradient) - t.moving);
        self.lists.each(i, |j, grad| {
            rate += sp.mass * (v - vel[j]).dot(grad);
        });
        rate
    }

    /// `dfsph::solver_error` with SOLVER 0 (divergence) or 1 (density):
    /// this iteration's κ per slot, the mean and the largest error.
    pub fn error(
        &self,
        solve: usize,
        vel: &[Vec3],
        state: &[[f32; 2]],
        alpha: &[f32],
    ) -> (Vec<f32>, f32, f32) {
        let sp = self.sp;
        let (kappa, err): (Vec<f32>, Vec<f32>) = (0..self.len())
            .into_par_iter()
            .map(|i| {
                let r = self.rate(vel, i);
                if solve == 0 {
                    let full = state[i][0] >= FULL_FRACTION * sp.rest_density;
                    let r = if full { r.max(0.0) } else { 0.0 };
                    (alpha[i] * r / sp.dt, r * sp.dt / sp.rest_density)
                } else {
                    let excess = (state[i][0] + sp.dt * r - state[i][1]).max(0.0);
                    (
                        alpha[i] * excess / (sp.dt * sp.dt),
                        excess / sp.rest_density,
                    )
                }
            })
            .unzip();
        let total: f64 = err.iter().map(|&e| e as f64).sum();
        let largest = err.iter().copied().fold(0.0, f32::max);
        (kappa, (total / self.len() as f64) as f32, largest)
    }

    /// `dfsph::pressure_solve`: one iteration with the error pass's κ; adds
    /// each κ_i to `kappa_sum`.
    pub fn pressure_solve(&self, vel: &mut [Vec3], kappa: &[f32], kappa_sum: &mut [f32]) {
        self.push(vel, |i| kappa[i]);
        kappa_sum.iter_mut().zip(kappa).for_each(|(s, k)| *s += k);
    }

    /// A whole solve, with `dfsph::solver_check`'s stopping rule: returns
    /// the κ sums per slot and what it did.
    pub fn solve(
        &self,
        solve: usize,
        vel: &mut [Vec3],
        accel: &[Vec3],
        state: &[[f32; 2]],
        alpha: &[f32],
        warm: &[[f32; 2]],
    ) -> (Vec<f32>, SolveReport) {
        let sp = self.sp;
        let mut kappa_sum = self.warm_start(solve, vel, accel, state, warm);
        let (tol, cap) = if solve == 1 {
            (sp.density_tolerance, sp.max_iterations_density)
        } else {
            (sp.divergence_tolerance, sp.max_iterations)
        };
        let mut iterations = 0;
        loop {
            let (kappa, err, largest) = self.error(solve, vel, state, alpha);
            let converged =
                iterations >= sp.min_iterations && err <= tol && largest <= MAX_ERROR_FACTOR * tol;
            if converged || iterations >= cap {
                let report = SolveReport {
                    iterations,
                    error: err,
                };
                return (kappa_sum, report);
            }
            iterations += 1;
            self.pressure_solve(vel, &kappa, &mut kappa_sum);
        }
    }

    /// `dfsph::viscosity`: the non-pressure accelerations (external forces
    /// are given per sorted slot, in N).
    pub fn viscosity(&self, vel: &[Vec3], state: &[[f32; 2]], ext: &[Vec3]) -> Vec<Vec3> {
        let sp = self.sp;
        (0..self.len())
            .into_par_iter()
            .map(|i| {
                let p = self.at(i);
                let v = vel[i];
                let mut f = Vec3::ZERO;
                self.lists.each_with_distance(i, |j, _, r| {
                    if r > 0.0 {
                        f += (vel[j] - v) / state[j][0] * kernel::lap(r, sp.h);
                    }
                });
                sp.mass * sp.viscosity * f / state[i][0]
                    + v3(sp.gravity)
                    + ext[i] / sp.mass
                    + pointer_accel(sp, p)
            })
            .collect()
    }
}

/// What one solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    pub iterations: u32,
    /// Mean error at the last check (fraction).
    pub error: f32,
}

/// `dfsph::integrate` for one slot: position and velocity after the speed
/// cap and the constraints.
pub fn integrate(sp: &SimParams, colliders: &[GpuCollider], p: Vec3, v: Vec3) -> (Vec3, Vec3) {
    let mut v = v;
    let s = v.length();
    if s > sp.max_speed {
        v *= sp.max_speed / s;
    }
    constrain(sp, colliders, p + v * sp.dt, v)
}
