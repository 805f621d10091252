// dfsph::surface_tension — Akinci et al. 2013's surface tension, added to
// the non-pressure accelerations dfsph::viscosity wrote: per neighbour,
// K_ij = 2 rho0 / (rho_i + rho_j) times -gamma (m C(r) x_ij / r + n_i - n_j)
// (cohesion and curvature), then the walls' adhesion. Recorded only where
// surface tension or adhesion is on. Twin: cpu::Pass::surface_tension.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let rho_i = sorted_state[i].x;
    let n_i = gather_normal(i);
    let reach = 2.0 * params.h;
    var f = vec3<f32>(0.0);
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let j = neighbour(i, k);
        let d = p - gather_pos(j);
        let r = length(d);
        if r > 1e-9 * params.h {
            let k_ij = 2.0 * params.rest_density / (rho_i + gather_density(j));
            let cohesion = params.mass * kernel_cohesion(r, reach) / r * d;
            f -= k_ij * (cohesion + n_i - gather_normal(j));
        }
    }
    var a = params.cohesion * f;
    if steer.adhesion > 0.0 {
        a += wall_adhesion(p);
    }
    sorted_accel[i] = sorted_accel[i] + vec4<f32>(a, 0.0);
}
