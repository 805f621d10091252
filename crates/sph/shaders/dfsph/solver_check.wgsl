// dfsph::solver_check — one workgroup: reduces the error pass's partials to
// the mean and the largest error; once the mean is below the tolerance and
// the largest below MAX_ERROR_FACTOR times it (after the minimum number of
// iterations), or the iteration cap is reached, it sets the solve's indirect
// dispatch to zero workgroups, so the remaining recorded iterations cost
// almost nothing, and adds the solve to the frame's statistics.

override SOLVER: u32 = 0u;

var<workgroup> sums: array<vec2<f32>, 256>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32) {
    let groups = error_groups();
    var s = vec2<f32>(0.0);
    for (var g = lid; g < groups; g += 256u) {
        let part = solver.partials[g];
        s = vec2<f32>(s.x + part.x, max(s.y, part.y));
    }
    sums[lid] = s;
    for (var k = 128u; k > 0u; k >>= 1u) {
        workgroupBarrier();
        if lid < k {
            let a = sums[lid];
            let b = sums[lid + k];
            sums[lid] = vec2<f32>(a.x + b.x, max(a.y, b.y));
        }
    }
    if lid != 0u || solver.ctl[SOLVER].done != 0u {
        return;
    }
    let err = sums[0].x / f32(max(alive(), 1u));
    let tol = select(params.divergence_tolerance, params.density_tolerance, SOLVER == 1u);
    let iterations = solver.ctl[SOLVER].iterations;
    solver.ctl[SOLVER].error = err;
    let converged = iterations >= params.min_iterations && err <= tol
        && sums[0].y <= MAX_ERROR_FACTOR * tol;
    let cap = select(params.max_iterations, params.max_iterations_density, SOLVER == 1u);
    if converged || iterations >= cap {
        solver.ctl[SOLVER].done = 1u;
        args[4u * SOLVER] = 0u;
        args[4u * SOLVER + 1u] = 0u;
        args[4u * SOLVER + 2u] = 0u;
        solver.frame.iterations[SOLVER] += iterations;
        solver.frame.max_iterations[SOLVER] = max(solver.frame.max_iterations[SOLVER], iterations);
        solver.frame.max_error[SOLVER] = max(solver.frame.max_error[SOLVER], err);
    } else {
        solver.ctl[SOLVER].iterations = iterations + 1u;
    }
}
