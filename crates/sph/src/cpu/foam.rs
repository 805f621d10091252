//! The twin of the diffuse-particle passes (`sph::foam_advect`, then
//! `sph::foam_spawn`), slot by slot and particle by particle, in f32, from
//! the same parameters and the same random numbers. Newborn particles take
//! the ring's next slots in sorted-particle order; the GPU hands those
//! slots out in whatever order its threads arrive, so tests compare the
//! newborn as a set.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::{Vec3, Vec4, Vec4Swizzles};

use super::grid::{Grid, v3};
use crate::foam::FoamParams;
use crate::gpu_types::SimParams;
use crate::kernel;

/// `MAX_BORN` in `shaders/sph/foam_spawn.wgsl`.
const MAX_BORN: u32 = 4;

/// `hash_u32` in `shaders/sph/foam_common.wgsl`.
pub fn hash_u32(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// `random` in `shaders/sph/foam_common.wgsl`.
pub fn random(seed: u32, i: u32, stream: u32) -> f32 {
    let a = hash_u32(i ^ seed.wrapping_mul(2_654_435_769));
    (hash_u32(a.wrapping_add(stream)) >> 8) as f32 * (1.0 / 16_777_216.0)
}

fn clamp_map(v: f32, lo: f32, hi: f32) -> f32 {
    (v.min(hi) - v.min(lo)) / (hi - lo)
}

/// The fluid as the sub-step left it: sorted positions and velocities and
/// each cell's first slot.
pub struct FoamFluid<'a> {
    pub sp: &'a SimParams,
    pub cell_start: &'a [u32],
    pub sorted_pos: &'a [Vec4],
    pub sorted_vel: &'a [Vec4],
}

/// `sph::foam_advect` on slot `p`, `v` (xyz, w = life; xyz, w = kind).
pub fn advect(f: &FoamFluid, fp: &FoamParams, p: Vec4, v: Vec4) -> (Vec4, Vec4) {
    if p.w <= 0.0 {
        return (p, v);
    }
    let grid = Grid {
        sp: f.sp,
        start: f.cell_start,
        pos: f.sorted_pos,
    };
    let h = f.sp.h;
    let x = p.xyz();
    let mut vel = v.xyz();
    let (mut count, mut v_sum, mut w_sum) = (0u32, Vec3::ZERO, 0.0f32);
    grid.for_neighbours(x, |j| {
        let d = x - f.sorted_pos[j].xyz();
        let r2 = d.dot(d);
        if r2 < 4.0 * h * h {
            let w = kernel::w(r2.sqrt(), h);
            count += 1;
            v_sum += w * f.sorted_vel[j].xyz();
            w_sum += w;
        }
    });
    let dt = fp.dt;
    let g = v3(fp.gravity);
    let kind = if count < fp.spray_below {
        vel += g * dt;
        0.0
    } else if count > fp.bubble_above {
        vel += -fp.buoyancy * g * dt + fp.drag * (v_sum / w_sum - vel);
        2.0
    } else {
        vel = v_sum / w_sum;
        1.0
    };
    let moved = x + vel * dt;
    let mut life = p.w - dt;
    if moved.cmplt(v3(f.sp.box_min)).any() || moved.cmpgt(v3(f.sp.box_max)).any() {
        life = 0.0;
    }
    (moved.extend(life), vel.extend(kind))
}

/// `sph::foam_spawn` for sorted particle `i`: the newborn, as (position
/// and life, velocity and kind), in the order the GPU thread makes them.
pub fn spawn(f: &FoamFluid, fp: &FoamParams, i: usize) -> Vec<(Vec4, Vec4)> {
    let grid = Grid {
        sp: f.sp,
        start: f.cell_start,
        pos: f.sorted_pos,
    };
    let x = f.sorted_pos[i].xyz();
    let v = f.sorted_vel[i].xyz();
    let support = 2.0 * f.sp.h;
    let mut trapped = 0.0f32;
    grid.for_neighbours(x, |j| {
        let xij = x - f.sorted_pos[j].xyz();
        let r = xij.length();
        let vij = v - f.sorted_vel[j].xyz();
        let speed = vij.length();
        if j == i || r >= support || r < 1e-9 || speed < 1e-9 {
            return;
        }
        trapped += speed * (1.0 - vij.dot(xij) / (speed * r)) * (1.0 - r / support);
    });
    let potential = clamp_map(trapped, fp.trapped_air[0], fp.trapped_air[1])
        * clamp_map(0.5 * v.dot(v), fp.kinetic[0], fp.kinetic[1]);
    let expected = fp.rate * potential * fp.dt;
    let i = i as u32;
    let born = ((expected + random(fp.seed, i, 0)).floor() as u32).min(MAX_BORN);
    (0..born)
        .map(|k| {
            let s = 4 * k + 1;
            let r = |n| random(fp.seed, i, s + n);
            let offset = Vec3::new(r(0), r(1), r(2)) - 0.5;
            let life = fp.lifetime * (0.5 + 0.5 * r(3));
            ((x + offset * f.sp.h).extend(life), v.extend(0.0))
        })
        .collect()
}

/// One frame of the ring: every slot advected, then the newborn written
/// into the slots after `head`, which advances by their number.
pub fn foam_frame(
    f: &FoamFluid,
    fp: &FoamParams,
    pos: &mut [Vec4],
    vel: &mut [Vec4],
    head: &mut u32,
) {
    for (p, v) in pos.iter_mut().zip(vel.iter_mut()) {
        (*p, *v) = advect(f, fp, *p, *v);
    }
    for i in 0..f.sorted_pos.len() {
        for (p, v) in spawn(f, fp, i) {
            let slot = (*head % fp.capacity) as usize;
            pos[slot] = p;
            vel[slot] = v;
            *head = head.wrapping_add(1);
        }
    }
}
