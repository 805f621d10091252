// sph::reorder — gathers positions and velocities into cell order, so the
// neighbour loops of density and forces read memory that is close together.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let src = order[i];
    sorted_pos[i] = positions[src];
    sorted_vel[i] = velocities[src];
}
