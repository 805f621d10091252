// dfsph::density_error — the density the current velocities would lead to,
// rho*_i = rho_i + dt D rho_i / Dt, the pressure kappa_i = alpha_i (rho* -
// rho0)^+ / dt^2 that would bring it back to rho0, and the mean compression
// (rho* - rho0)^+ / rho0, summed per workgroup for dfsph::solver_check.
// Only compression is corrected, so the solve never pulls.

var<workgroup> sums: array<f32, 64>;

@compute @workgroup_size(64)
fn main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
) {
    let i = particle_index(gid, nwg);
    var err = 0.0;
    if i < params.num_particles {
        let p = sorted_pos[i].xyz;
        let v = sorted_vel[i].xyz;
        var rate = wall_rate(p, v);
        let count = neighbour_count(i);
        for (var k = 0u; k < count; k++) {
            let j = neighbour(i, k);
            rate += params.mass * dot(v - sorted_vel[j].xyz, grad_w(p - sorted_pos[j].xyz));
        }
        let dt = params.dt;
        let excess = max(sorted_state[i].x + dt * rate - params.rest_density, 0.0);
        sorted_solver[i].y = sorted_solver[i].x * excess / (dt * dt);
        err = excess / params.rest_density;
    }
    sums[lid] = err;
    for (var s = 32u; s > 0u; s >>= 1u) {
        workgroupBarrier();
        if lid < s {
            sums[lid] += sums[lid + s];
        }
    }
    if lid == 0u {
        solver.partials[workgroup_index(wid, nwg)] = sums[0];
    }
}
