// sph::ranges — for every cell key c (and one past the last), the first
// sorted slot whose key is >= c, by binary search in the sorted keys. Empty
// cells get an empty range for free, and no clearing is needed. Past the
// last cell, cell_start keeps the population (one thread, c = num_cells):
// [nc] the living count (the dead and unused slots' key is nc), [nc + 1]
// what sph::emit added since the last sort (consumed here), [nc + 2] the
// emitted total, [nc + 3] the removed total. A flowing fluid's search stops
// at [nc + 4], the slots its sort took (dfsph::sort_args).

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = particle_index(gid, nwg);
    let cells = num_cells();
    if c > cells {
        return;
    }
    var lo = 0u;
    var hi = params.num_particles;
    if steer.compact != 0u {
        hi = cell_start[cells + 4u]; // the slots sorted (dfsph::sort_args)
    }
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if keys[mid] < c {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    if c == cells {
        let before = cell_start[c] + cell_start[c + 1u];
        cell_start[c + 2u] += cell_start[c + 1u];
        cell_start[c + 3u] += before - lo;
        cell_start[c + 1u] = 0u;
    }
    cell_start[c] = lo;
}
