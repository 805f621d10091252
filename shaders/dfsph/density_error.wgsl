// dfsph::density_error — the density the current velocities would lead to,
// rho*_i = rho_i + dt D rho_i / Dt, the pressure kappa_i = alpha_i (rho* -
// target)^+ / dt^2 that would bring it back to its target, and the mean
// compression (rho* - target)^+ / rho0, summed per workgroup for
// dfsph::solver_check. The target (dfsph::density) is rho0, except for a
// particle squeezed between solids, whose own share and the walls' exceed
// it. Only compression is corrected, so the solve never pulls.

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
        let excess = max(sorted_state[i].x + dt * compression_rate(i) - sorted_state[i].y, 0.0);
        let kappa = sorted_solver[i].x * excess / (dt * dt);
        sorted_solver[i].y = kappa;
        textureStore(kappa_out, texel(i), vec4<f32>(kappa));
        err = excess / params.rest_density;
    }
    store_error_sum(err, lid, wid, nwg);
}
