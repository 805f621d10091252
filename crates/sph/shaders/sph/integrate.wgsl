// sph::integrate — semi-implicit Euler, the pointer and external forces, then
// the hard constraints (common.wgsl's constrain): the container box and the
// solid colliders, with restitution on the normal velocity and friction on
// the tangential one. Results go back to the particle's own slot, so its
// identity never changes.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let id = order[i];
    let dt = params.dt;
    var p = sorted_pos[i].xyz;
    var a = sorted_accel[i].xyz + ext_forces[id].xyz / params.mass + pointer_accel(p);
    var v = sorted_vel[i].xyz + a * dt;
    let speed = length(v);
    if speed > params.max_speed {
        v *= params.max_speed / speed; // keeps every sub-step inside the CFL bound
    }
    let moved = constrain(p + v * dt, v);
    let state = sorted_state[i];
    positions[id] = vec4<f32>(moved.p, state.x);
    velocities[id] = vec4<f32>(moved.v, state.y);
}
