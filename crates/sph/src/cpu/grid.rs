//! The twin of the grid passes: cell keys (`sph::hash`), the sort, cell
//! ranges (`sph::ranges`) and the neighbour walk over the cells within 2h.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use glam::{IVec3, Vec3, Vec4};
use rayon::prelude::*;

use crate::gpu_types::SimParams;

/// `sph::reorder`: `src` in sorted order.
pub(crate) fn gather<T: Copy>(order: &[u32], src: &[T]) -> Vec<T> {
    order.iter().map(|&i| src[i as usize]).collect()
}

pub(crate) fn v3(a: [f32; 3]) -> Vec3 {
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

/// Cells each side of a particle's own that the support 2h reaches (the
/// kernels' `cell_reach`).
pub fn cell_reach(sp: &SimParams) -> i32 {
    (2.0 * sp.h / sp.cell_size).round() as i32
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

/// The sort and the ranges at once, by counting: the same stable order
/// as [`sort_pairs`] and the same starts as [`ranges`], in O(N + cells).
pub fn counting_sort(keys: &[u32], num_cells: u32) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; num_cells as usize + 1];
    for &k in keys {
        start[k as usize + 1] += 1;
    }
    for c in 0..num_cells as usize {
        start[c + 1] += start[c];
    }
    let mut next = start.clone();
    let mut sorted = vec![0u32; keys.len()];
    let mut order = vec![0u32; keys.len()];
    for (i, &k) in keys.iter().enumerate() {
        let slot = next[k as usize] as usize;
        next[k as usize] += 1;
        sorted[slot] = k;
        order[slot] = i as u32;
    }
    (sorted, order, start)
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
    /// Calls `f(j)` for every sorted slot in the cells within 2h of `p`'s,
    /// in the kernels' order: (2 reach + 1)² runs of 2 reach + 1
    /// consecutive cells (z, then y), each a contiguous range of slots.
    pub fn for_neighbours(&self, p: Vec3, mut f: impl FnMut(usize)) {
        let c = cell_of(self.sp, p);
        let d = self.sp.grid_dims.map(|v| v as i32);
        let reach = cell_reach(self.sp);
        for dz in -reach..=reach {
            for dy in -reach..=reach {
                let (y, z) = (c.y + dy, c.z + dz);
                if y < 0 || y >= d[1] || z < 0 || z >= d[2] {
                    continue;
                }
                let x0 = (c.x - reach).max(0);
                let x1 = (c.x + reach).min(d[0] - 1);
                let first = cell_key(self.sp, IVec3::new(x0, y, z)) as usize;
                let last = cell_key(self.sp, IVec3::new(x1, y, z)) as usize;
                (self.start[first]..self.start[last + 1]).for_each(|j| f(j as usize));
            }
        }
    }
}
