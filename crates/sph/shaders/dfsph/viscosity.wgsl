// dfsph::viscosity — the non-pressure accelerations: Müller's viscosity with
// the positive Laplacian (as sph::forces), gravity, the pointer and the
// external forces. dfsph::warm_start (density) applies them.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let v = sorted_vel[i].xyz;
    var f = vec3<f32>(0.0);
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let j = neighbour(i, k);
        let d = p - gather_pos(j);
        let r = length(d);
        if r > 0.0 {
            f += (gather_vel(j) - v) / gather_density(j) * kernel_lap(r, params.h);
        }
    }
    let rho_i = sorted_state[i].x;
    let a = params.mass * params.viscosity * f / rho_i + params.gravity
        + ext_forces[order[i]].xyz / params.mass + pointer_accel(p);
    sorted_accel[i] = vec4<f32>(a, 0.0);
}
