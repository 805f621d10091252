// sph::ranges — for every cell key c (and one past the last), the first
// sorted slot whose key is >= c, by binary search in the sorted keys. Empty
// cells get an empty range for free, and no clearing is needed.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = particle_index(gid, nwg);
    let cells = params.grid_dims.x * params.grid_dims.y * params.grid_dims.z;
    if c > cells {
        return;
    }
    var lo = 0u;
    var hi = params.num_particles;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if keys[mid] < c {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    cell_start[c] = lo;
}
