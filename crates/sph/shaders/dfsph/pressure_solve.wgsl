// dfsph::pressure_solve — one Jacobi iteration of a solve (SOLVER 0:
// divergence, 1: density) with the kappa_i its error pass set:
// v_i -= dt (sum_j m (kappa_i + kappa_j) grad K_ij + kappa_i rho0 grad phi_i).
// The pair term is antisymmetric, so momentum is conserved; kappa_i = p_i /
// rho_i^2 is summed for the next sub-step's warm start and for output.

override SOLVER: u32 = 0u;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let s_i = sorted_solver[i];
    let k_i = s_i.y;
    var dv = vec3<f32>(0.0);
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let j = neighbour(i, k);
        dv -= params.mass * (k_i + gather_kappa(j)) * grad_w(p - gather_pos(j));
    }
    dv -= k_i * params.rest_density * wall_density_gradient(p);
    store_vel(i, sorted_vel[i].xyz + params.dt * dv);
    sorted_solver[i][2u + SOLVER] = s_i[2u + SOLVER] + k_i;
}
