// sph::hash — each particle's cell key, and the identity order to be sorted.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= params.num_particles {
        return;
    }
    keys[i] = cell_key(cell_of(positions[i].xyz));
    order[i] = i;
}
