// sph::ranges — first and one-past-last sorted slot of every occupied cell.
// Empty cells keep the cleared 0..0 range.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    let n = params.num_particles;
    if i >= n {
        return;
    }
    let key = keys[i];
    if i == 0u || keys[i - 1u] != key {
        cell_start[key] = i;
    }
    if i == n - 1u || keys[i + 1u] != key {
        cell_end[key] = i + 1u;
    }
}
