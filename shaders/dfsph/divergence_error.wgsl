// dfsph::divergence_error — the compression rate D rho_i / Dt of the
// current velocities (particles with enough neighbours only), the pressure
// kappa_i = alpha_i rate^+ / dt that would remove its positive part, and
// the mean of that part times dt / rho0, summed per workgroup for
// dfsph::solver_check. Only compression is corrected, so the solve never
// pulls particles together.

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
        let full = sorted_state[i].x >= FULL_FRACTION * params.rest_density;
        let rate = select(0.0, max(compression_rate(i), 0.0), full);
        let kappa = sorted_solver[i].x * rate / params.dt;
        sorted_solver[i].y = kappa;
        textureStore(kappa_out, texel(i), vec4<f32>(kappa));
        err = rate * params.dt / params.rest_density;
    }
    store_error_sum(err, lid, wid, nwg);
}
