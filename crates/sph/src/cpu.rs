//! The CPU twin: the same sub-step as the WGSL kernels, function by
//! function, from the same [`SimParams`], in f32, with rayon. Tests check
//! every GPU stage against it; the benchmark uses it as the baseline.

use glam::{IVec3, Vec3, Vec4};
use rayon::prelude::*;

use crate::cpu_dfsph::{self, Lists, Pass, SolveReport};
use crate::fluid::recorded_iterations;
use crate::fluid::{validate_colliders, validate_forces, validate_particles, validate_pointer};
use crate::gpu_types::MAX_NEIGHBOURS;
use crate::gpu_types::{GpuCollider, SimParams};
use crate::kernel;
use crate::params::substeps;
use crate::{
    Collider, DerivedParams, FluidError, FluidParams, Particle, ParticleState, Pointer, Solver,
    SolverStats,
};

/// The internal arrays of the last sub-step, as [`crate::DebugState`] has them.
#[derive(Clone, Debug, Default)]
pub struct CpuStages {
    pub keys: Vec<u32>,
    pub order: Vec<u32>,
    pub cell_start: Vec<u32>,
    pub sorted_state: Vec<[f32; 2]>,
    pub sorted_accel: Vec<Vec3>,
    /// DFSPH: the lists, (α, source, κ divergence, κ density) per slot, the
    /// velocities after the density solve, and what each solve did.
    pub neighbours: Vec<u32>,
    pub sorted_solver: Vec<[f32; 4]>,
    pub sorted_vel: Vec<Vec3>,
    pub solves: [SolveReport; 2],
}

pub struct CpuFluid {
    params: FluidParams,
    derived: DerivedParams,
    pos: Vec<Vec4>,
    vel: Vec<Vec4>,
    ext: Vec<Vec3>,
    colliders: Vec<Collider>,
    pointer: Option<Pointer>,
    time: f64,
    /// DFSPH: κ of both solves per particle, for the warm start.
    warm: Vec<[f32; 2]>,
    /// DFSPH: the largest speed the next frame's dt is chosen from.
    v_max: f32,
    /// DFSPH: what the last frame's solves did.
    stats: Option<SolverStats>,
    /// Arrays of the last sub-step.
    pub stages: CpuStages,
}

impl CpuFluid {
    pub fn new(params: FluidParams, particles: &[Particle]) -> Result<Self, FluidError> {
        let derived = params.derive()?;
        validate_particles(&params, particles)?;
        Ok(Self {
            params,
            derived,
            pos: particles.iter().map(|p| p.position.extend(0.0)).collect(),
            vel: particles.iter().map(|p| p.velocity.extend(0.0)).collect(),
            ext: vec![Vec3::ZERO; particles.len()],
            colliders: Vec::new(),
            pointer: None,
            time: 0.0,
            warm: vec![[0.0; 2]; particles.len()],
            v_max: particles
                .iter()
                .map(|p| p.velocity.length())
                .fold(0.0, f32::max),
            stats: None,
            stages: CpuStages::default(),
        })
    }

    pub fn derived(&self) -> &DerivedParams {
        &self.derived
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    /// DFSPH: what the last frame's solves did (exact, no read-back lag);
    /// `None` before the first frame and for WCSPH.
    pub fn solver_stats(&self) -> Option<SolverStats> {
        self.stats
    }

    /// Sub-steps and their length for a frame of `dt`, as
    /// [`crate::Fluid::substeps_for`] chooses them.
    pub fn substeps_for(&self, dt: f32) -> (u32, f32) {
        let bound = self.derived.substep_bound(self.v_max, dt);
        substeps(dt, bound, self.params.max_substeps)
    }

    pub fn set_colliders(&mut self, colliders: &[Collider]) -> Result<(), FluidError> {
        validate_colliders(colliders)?;
        self.colliders = colliders.to_vec();
        Ok(())
    }

    pub fn set_pointer(&mut self, pointer: Option<Pointer>) -> Result<(), FluidError> {
        validate_pointer(&pointer)?;
        self.pointer = pointer;
        Ok(())
    }

    pub fn set_external_forces(&mut self, forces: &[Vec3]) -> Result<(), FluidError> {
        validate_forces(forces, self.pos.len())?;
        if forces.is_empty() {
            self.ext.fill(Vec3::ZERO);
        } else {
            self.ext.copy_from_slice(forces);
        }
        Ok(())
    }

    pub fn particles(&self) -> Vec<ParticleState> {
        self.pos
            .iter()
            .zip(&self.vel)
            .map(|(p, v)| ParticleState {
                position: p.truncate(),
                velocity: v.truncate(),
                density: p.w,
                pressure: v.w,
            })
            .collect()
    }

    /// One frame of `dt` seconds, split into sub-steps exactly as
    /// [`crate::Fluid::step`] splits it.
    pub fn step(&mut self, dt: f32) -> u32 {
        let (count, sub_dt) = self.substeps_for(dt);
        let gpu: Vec<GpuCollider> = self.colliders.iter().map(GpuCollider::from).collect();
        let mut stats = SolverStats::default();
        let recorded = recorded_iterations(self.stats.as_ref(), &self.params);
        for s in 0..count {
            let mut sp = SimParams::new(
                &self.params,
                &self.derived,
                self.pos.len() as u32,
                gpu.len() as u32,
                self.pointer,
            );
            sp.dt = sub_dt;
            sp.max_speed = self.derived.speed_cap(sub_dt);
            sp.substep_alpha = (s + 1) as f32 / count as f32;
            sp.max_iterations = recorded[0];
            sp.max_iterations_density = recorded[1];
            match self.params.solver {
                Solver::Wcsph => self.substep(&sp, &gpu),
                Solver::Dfsph => {
                    self.dfsph_substep(&sp, &gpu);
                    stats.substeps += 1;
                    for (k, r) in self.stages.solves.iter().enumerate() {
                        stats.iterations[k] += r.iterations;
                        stats.max_iterations[k] = stats.max_iterations[k].max(r.iterations);
                        stats.max_error[k] = stats.max_error[k].max(r.error);
                    }
                    let fastest = self.vel.iter().map(|v| v.truncate().length());
                    stats.max_speed = stats.max_speed.max(fastest.fold(0.0, f32::max));
                }
            }
        }
        if self.params.solver == Solver::Dfsph && count > 0 {
            self.v_max = stats.max_speed;
            self.stats = Some(stats);
        }
        for c in &mut self.colliders {
            c.prev_center = c.center;
            c.velocity = Vec3::ZERO;
        }
        self.time += (count as f32 * sub_dt) as f64;
        count
    }

    /// The DFSPH sub-step in the GPU's order: hash → sort → ranges →
    /// reorder → neighbours → density (ρ, α) → divergence solve → viscosity
    /// → density solve → integrate.
    pub fn dfsph_substep(&mut self, sp: &SimParams, colliders: &[GpuCollider]) {
        let (keys, order, start) = cell_order(sp, &self.pos);
        let pos = gather(&order, &self.pos);
        let mut vel: Vec<Vec3> = gather(&order, &self.vel)
            .iter()
            .map(|v| v.truncate())
            .collect();
        let warm = gather(&order, &self.warm);
        let ext = gather(&order, &self.ext);
        let grid = Grid {
            sp,
            start: &start,
            pos: &pos,
        };
        let data = cpu_dfsph::neighbours(&grid, MAX_NEIGHBOURS);
        let pass = Pass {
            sp,
            pos: &pos,
            lists: Lists {
                n: pos.len(),
                data: &data,
            },
            colliders,
        };
        let (mut state, alpha) = pass.density();
        let (kappa_div, div) = pass.solve(0, &mut vel, &[], &state, &alpha, &warm);
        let accel = pass.viscosity(&vel, &state, &ext);
        let (kappa_dens, dens) = pass.solve(1, &mut vel, &accel, &state, &alpha, &warm);
        for (i, &id) in order.iter().enumerate() {
            let id = id as usize;
            let rho = state[i][0];
            let pressure = (kappa_div[i] + kappa_dens[i]) * rho * rho;
            state[i][1] = pressure;
            let (p, v) = cpu_dfsph::integrate(sp, colliders, pos[i].truncate(), vel[i]);
            self.pos[id] = p.extend(rho);
            self.vel[id] = v.extend(pressure);
            self.warm[id] = [kappa_div[i], kappa_dens[i]];
        }
        self.stages = CpuStages {
            keys,
            order,
            cell_start: start,
            sorted_state: state,
            sorted_accel: accel,
            sorted_solver: (0..pos.len())
                .map(|i| [alpha[i], 0.0, kappa_div[i], kappa_dens[i]])
                .collect(),
            neighbours: data,
            sorted_vel: vel,
            solves: [div, dens],
        };
    }

    /// hash → sort → ranges → reorder → density → forces → integrate.
    pub fn substep(&mut self, sp: &SimParams, colliders: &[GpuCollider]) {
        let (keys, order, start) = cell_order(sp, &self.pos);
        let sorted_pos = gather(&order, &self.pos);
        let sorted_vel = gather(&order, &self.vel);
        let grid = Grid {
            sp,
            start: &start,
            pos: &sorted_pos,
        };
        let state = density(&grid, colliders);
        let accel = forces(&grid, &sorted_vel, &state, colliders);
        let updated: Vec<(Vec4, Vec4)> = (0..sorted_pos.len())
            .into_par_iter()
            .map(|i| {
                let id = order[i] as usize;
                let (p, v) = integrate(
                    sp,
                    colliders,
                    sorted_pos[i].truncate(),
                    sorted_vel[i].truncate(),
                    accel[i] + self.ext[id] / sp.mass,
                );
                (p.extend(state[i][0]), v.extend(state[i][1]))
            })
            .collect();
        for (i, (p, v)) in updated.into_iter().enumerate() {
            let id = order[i] as usize;
            self.pos[id] = p;
            self.vel[id] = v;
        }
        self.stages = CpuStages {
            keys,
            order,
            cell_start: start,
            sorted_state: state,
            sorted_accel: accel,
            ..Default::default()
        };
    }
}

/// hash → sort → ranges: sorted keys, the particle in each sorted slot,
/// and each cell's first slot.
fn cell_order(sp: &SimParams, pos: &[Vec4]) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let (keys, order) = sort_pairs(&hash(sp, pos));
    let start = ranges(&keys, sp.grid_dims.iter().product());
    (keys, order, start)
}

/// `sph::reorder`: `src` in sorted order.
fn gather<T: Copy>(order: &[u32], src: &[T]) -> Vec<T> {
    order.iter().map(|&i| src[i as usize]).collect()
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

pub fn cell_of(sp: &SimParams, p: Vec3) -> IVec3 {
    let c = ((p - v3(sp.box_min)) / sp.cell_size).floor().as_ivec3();
    let dims = IVec3::new(
        sp.grid_dims[0] as i32,
        sp.grid_dims[1] as i32,
        sp.grid_dims[2] as i32,
    );
    c.clamp(IVec3::ZERO, dims - 1)
}

pub fn cell_key(sp: &SimParams, c: IVec3) -> u32 {
    let d = sp.grid_dims;
    c.x as u32 + d[0] * (c.y as u32 + d[1] * c.z as u32)
}

/// `sph::hash`.
pub fn hash(sp: &SimParams, pos: &[Vec4]) -> Vec<u32> {
    pos.par_iter()
        .map(|p| cell_key(sp, cell_of(sp, p.truncate())))
        .collect()
}

/// What `sort::*` computes: pairs (key, index) in key order, stable.
pub fn sort_pairs(keys: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let mut pairs: Vec<(u32, u32)> = keys.iter().copied().zip(0..).collect();
    pairs.par_sort_by_key(|&(k, _)| k); // stable
    pairs.into_iter().unzip()
}

/// `sph::ranges`: for every cell c in 0..=num_cells, the first sorted slot
/// whose key is >= c.
pub fn ranges(sorted_keys: &[u32], num_cells: u32) -> Vec<u32> {
    (0..=num_cells)
        .map(|c| sorted_keys.partition_point(|&k| k < c) as u32)
        .collect()
}

/// The sorted particles and their cell ranges.
pub struct Grid<'a> {
    pub sp: &'a SimParams,
    pub start: &'a [u32],
    pub pos: &'a [Vec4],
}

impl Grid<'_> {
    /// Calls `f(j)` for every sorted slot in the 27 cells around `p`, in the
    /// kernels' order: 9 runs of 3 consecutive cells (z, then y), each a
    /// contiguous range of slots.
    pub fn for_neighbours(&self, p: Vec3, mut f: impl FnMut(usize)) {
        let c = cell_of(self.sp, p);
        let d = self.sp.grid_dims.map(|v| v as i32);
        for dz in -1..=1 {
            for dy in -1..=1 {
                let (y, z) = (c.y + dy, c.z + dz);
                if y < 0 || y >= d[1] || z < 0 || z >= d[2] {
                    continue;
                }
                let x0 = (c.x - 1).max(0);
                let x1 = (c.x + 1).min(d[0] - 1);
                let first = cell_key(self.sp, IVec3::new(x0, y, z)) as usize;
                let last = cell_key(self.sp, IVec3::new(x1, y, z)) as usize;
                (self.start[first]..self.start[last + 1]).for_each(|j| f(j as usize));
            }
        }
    }
}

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
    let (mut p, mut v) = (p, v);
    for c in colliders {
        let s = collider_surface(sp, c, p);
        if s.0 < 0.0 {
            p -= s.0 * s.1;
            v = collide(sp, v, s.1, v3(c.velocity));
        }
    }
    let (lo, hi) = (v3(sp.box_min), v3(sp.box_max));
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
    (p, v)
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
    let lo = (p - v3(sp.box_min)) / sp.h;
    let hi = (v3(sp.box_max) - p) / sp.h;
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
    wall_terms(sp, colliders, p).0
}

/// `wall_sum_fraction`: the seed's Σ φ_k.
pub fn wall_sum_fraction(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> f32 {
    let lo = (p - v3(sp.box_min)) / sp.h;
    let hi = (v3(sp.box_max) - p) / sp.h;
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
    let lo = (p - v3(sp.box_min)) / sp.h;
    let hi = (v3(sp.box_max) - p) / sp.h;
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

/// `wall_terms` in `shaders/sph/common.wgsl`: the union's gradient and its
/// sum weighted by each wall's velocity, in one pass over the walls.
pub fn wall_terms(sp: &SimParams, colliders: &[GpuCollider], p: Vec3) -> (Vec3, f32) {
    let lo = (p - v3(sp.box_min)) / sp.h;
    let hi = (v3(sp.box_max) - p) / sp.h;
    let k = 2.0 / sp.h;
    let mut empty = 1.0;
    let mut sum = Vec3::ZERO;
    let mut moving = 0.0;
    for a in 0..3 {
        let (phi_lo, phi_hi) = (kernel::wall_phi(lo[a]), kernel::wall_phi(hi[a]));
        empty *= (1.0 - phi_lo) * (1.0 - phi_hi);
        sum += (k * kernel::wall_g(hi[a]) / (1.0 - phi_hi)
            - k * kernel::wall_g(lo[a]) / (1.0 - phi_lo))
            * Vec3::AXES[a];
    }
    for c in colliders {
        let (dist, n) = collider_surface(sp, c, p);
        let delta = dist / sp.h;
        let phi = kernel::wall_phi(delta);
        empty *= 1.0 - phi;
        let g = -k * kernel::wall_g(delta) / (1.0 - phi) * n;
        sum += g;
        moving += v3(c.velocity).dot(g);
    }
    (empty * sum, empty * moving)
}
