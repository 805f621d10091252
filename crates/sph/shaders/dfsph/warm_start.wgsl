// dfsph::warm_start — starts a solve (SOLVER 0: divergence, 1: density)
// from a share of the pressure the particle ended its last sub-step with,
// and resets the solve's control block and indirect dispatch. Before the
// density solve it also applies the non-pressure accelerations: v* = v + dt a.

override SOLVER: u32 = 0u;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i == 0u {
        solver.ctl[SOLVER] = SolverCtl(0u, 0u, 0.0, 0u);
        set_dispatch(4u * SOLVER, error_groups());
    }
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    var v = sorted_vel[i].xyz;
    if SOLVER == 1u {
        v += params.dt * sorted_accel[i].xyz;
    }
    // the share of its old pressure each slot starts from, set by
    // dfsph::density (which says which particles get one)
    let k_i = sorted_solver[i][2u + SOLVER];
    var dv = vec3<f32>(0.0);
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let j = neighbour(i, k);
        dv -= params.mass * (k_i + gather_warm(j, SOLVER)) * grad_w(p - gather_pos(j));
    }
    dv -= k_i * params.rest_density * wall_density_gradient(p);
    // sorted_solver[i][2 + SOLVER] already holds k_i: the solve sums onto it
    store_vel(i, v + params.dt * dv);
}
