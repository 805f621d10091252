// dfsph::solver_error — the error of a solve's current velocities and the
// pressure that would remove it, summed per workgroup for
// dfsph::solver_check. Only compression is corrected, so a solve never
// pulls particles together.
// - SOLVER 0, divergence: the compression rate D rho_i / Dt (particles with
//   enough neighbours only), kappa_i = alpha_i rate^+ / dt, error rate^+ dt / rho0.
// - SOLVER 1, density: the density the velocities lead to, rho*_i = rho_i +
//   dt D rho_i / Dt, kappa_i = alpha_i (rho* - target)^+ / dt^2, error
//   (rho* - target)^+ / rho0. The target (dfsph::density) is rho0, except
//   for a particle squeezed between solids, whose own share and the walls'
//   exceed it.
// SOLVER is a pipeline constant, so the select costs nothing and both
// pipelines share one file.

override SOLVER: u32 = 0u;

@compute @workgroup_size(64)
fn main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
) {
    let i = particle_index(gid, nwg);
    var err = 0.0;
    if i < alive() {
        let dt = params.dt;
        let rate = compression_rate(i);
        let alpha = sorted_solver[i].x;
        // divergence: the positive rate, where the particle is full
        let full = sorted_state[i].x >= FULL_FRACTION * params.rest_density;
        let positive = select(0.0, max(rate, 0.0), full);
        // density: the predicted excess over the target
        let excess = max(sorted_state[i].x + dt * rate - sorted_state[i].y, 0.0);
        let density = SOLVER == 1u;
        let kappa = select(alpha * positive / dt, alpha * excess / (dt * dt), density);
        sorted_solver[i].y = kappa;
        textureStore(kappa_out, texel(i), vec4<f32>(kappa));
        err = select(positive * dt, excess, density) / params.rest_density;
    }
    store_error_sum(err, lid, wid, nwg);
}
