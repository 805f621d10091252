// dfsph::density_error — the density the current velocities would lead to,
// rho*_i = rho_i + dt D rho_i / Dt, the pressure kappa_i = alpha_i (rho* -
// rho0)^+ / dt^2 that would bring it back to rho0, and the mean compression
// (rho* - rho0)^+ / rho0, summed per workgroup for dfsph::solver_check.
// Only compression is corrected, so the solve never pulls.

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
        let dt = params.dt;
        let excess = max(sorted_state[i].x + dt * compression_rate(i) - params.rest_density, 0.0);
        sorted_solver[i].y = sorted_solver[i].x * excess / (dt * dt);
        err = excess / params.rest_density;
    }
    store_error_sum(err, lid, wid, nwg);
}
