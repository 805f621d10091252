// sph::hash — each particle's cell key, and the identity order to be sorted.
// A fluid that flows (params.compact) also retires particles here: a slot past
// the living count, or a particle outside the container (only an open face lets
// one out) or inside a sink, takes key num_cells, which the sort puts last and
// the ranges leave out of every cell (twin: cpu::hash_flowing).

// Whether the particle at p leaves the fluid (twin: flow::leaves).
fn leaves(p: vec3<f32>) -> bool {
    if any(p < params.box_min) || any(p > params.box_max) {
        return true;
    }
    let first = steer.num_colliders;
    let last = first + steer.num_sinks;
    for (var k = first; k < last; k++) {
        let s = colliders[k];
        if all(abs(p - s.center) <= s.half_extents) {
            return true;
        }
    }
    return false;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= params.num_particles {
        return;
    }
    order[i] = i;
    let p = positions[i].xyz;
    if steer.compact != 0u {
        // the last sort's living count plus what sph::emit added since
        // (dfsph::sort_args dispatched about that many threads)
        let nc = num_cells();
        if i >= cell_start[nc + 4u] || leaves(p) {
            keys[i] = nc;
            return;
        }
    }
    keys[i] = cell_key(cell_of(p));
}
