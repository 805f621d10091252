// dfsph::integrate — positions from the solved velocities, the speed cap
// (one spacing per sub-step), the hard constraints, then back to the
// particle's own slot (or, where the fluid flows, to its sorted slot) with its density, its pressure p = kappa rho^2 (both
// solves' kappa: the pressure that acted in this sub-step), and both solves' kappa for the next warm start. The
// frame's largest speed is reduced here for the next frame's time step.

var<workgroup> fastest: array<f32, 64>;

@compute @workgroup_size(64)
fn main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
    @builtin(num_workgroups) nwg: vec3<u32>,
) {
    let i = particle_index(gid, nwg);
    var speed = 0.0;
    if i < alive() {
        // a fluid that flows keeps its particles in sorted order, the
        // living first (sph::hash); else each goes back to its own slot
        let id = select(order[i], i, steer.compact != 0u);
        var v = sorted_vel[i].xyz;
        let s = length(v);
        if s > params.max_speed {
            v *= params.max_speed / s;
        }
        let moved = constrain(sorted_pos[i].xyz + v * params.dt, v);
        let rho = sorted_state[i].x;
        let sol = sorted_solver[i];
        let pressure = (sol.z + sol.w) * rho * rho;
        sorted_state[i].y = pressure;
        positions[id] = vec4<f32>(moved.p, rho);
        velocities[id] = vec4<f32>(moved.v, pressure);
        warm[id] = vec4<f32>(sol.z, sol.w, 0.0, 0.0);
        speed = length(moved.v);
    }
    fastest[lid] = speed;
    for (var k = 32u; k > 0u; k >>= 1u) {
        workgroupBarrier();
        if lid < k {
            fastest[lid] = max(fastest[lid], fastest[lid + k]);
        }
    }
    if lid == 0u {
        atomicMax(&solver.frame.vmax, bitcast<u32>(fastest[0]));
        if i == 0u {
            solver.frame.substeps += 1u;
        }
    }
}
