// dfsph::density — rho_i (the particle, its neighbours and the walls' share)
// and the DFSPH factor alpha_i = 1 / (|sum_j m grad K_ij + rho0 grad phi_i|^2
// + sum_j |m grad K_ij|^2): how much rho_i answers a pressure of its own.
// The walls rest, so they enter the first sum only. It also sets the
// density solve's target (rho0, more only for a particle squeezed against a
// body) and each slot's warm-start kappa for both solves (dfsph::warm_start
// reads them).

// Only a particle at or above rest density starts the density solve from
// its old pressure (the divergence solve: one with enough neighbours). The
// solves only ever add pressure, so without this a particle that has left
// the bulk would keep pushing its neighbours away.
fn warm_kappa(slot: u32, rho: f32, solve: u32) -> f32 {
    let w = warm[order[slot]];
    if solve == 1u {
        return select(0.0, params.warm_density * w.y, rho >= params.rest_density);
    }
    return select(0.0, params.warm_divergence * w.x, rho >= FULL_FRACTION * params.rest_density);
}

// The density solve's target: rho0, raised, for a particle squeezed
// between solids that face each other (WallTerms.squeeze), towards what it
// and the walls alone give. A static wedge (the pool's rock on the floor)
// takes whatever pressure its particles get, but a body would be thrown. Caught between a sinking body and the floor, no motion of the fluid
// can bring such a particle to rho0 (its own push cancels), and chasing it
// grew its pressure without bound: 2.4 MPa under the harbour's landing
// crate, which it threw out of the water at 39 m/s. Edges and corners keep
// rho0, since a particle there can always leave them.
fn density_target(squeeze: f32, walls: f32) -> f32 {
    let alone = params.mass * kernel_w_self(params.h) + params.rest_density * walls;
    return params.rest_density + squeeze * max(alone - params.rest_density, 0.0);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let h = params.h;
    let m = params.mass;
    var sum = kernel_w_self(h);
    var grad_sum = vec3<f32>(0.0);
    var grad_sq = 0.0;
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let d = p - gather_pos(neighbour(i, k));
        sum += kernel_w(length(d), h);
        let g = m * grad_w(d);
        grad_sum += g;
        grad_sq += dot(g, g);
    }
    // the walls' share, gradient and squeeze in one pass over them
    let walls = wall_terms(p);
    let rho = m * sum + params.rest_density * walls.fraction;
    grad_sum += params.rest_density * walls.gradient;
    let denom = dot(grad_sum, grad_sum) + grad_sq;
    let floor = 1e-6 * (params.rest_density / h) * (params.rest_density / h);
    // squeezed, the walls' pushes on it cancel and its denominator is
    // small: unbounded, its alpha let its pressure grow without bound
    let alpha = select(0.0, 1.0 / max(denom, walls.squeeze * params.alpha_denom_floor), denom > floor);
    sorted_state[i] = vec2<f32>(rho, density_target(walls.squeeze, walls.fraction));
    // both solves' warm-start pressures, which dfsph::warm_start reads for
    // every neighbour (one load instead of the old pressure, its slot's
    // particle and the density), mirrored for the gathers; each solve then
    // sums onto its own
    let warm_start = vec2<f32>(warm_kappa(i, rho, 0u), warm_kappa(i, rho, 1u));
    sorted_solver[i] = vec4<f32>(alpha, 0.0, warm_start);
    textureStore(warm_out, texel(i), vec4<f32>(warm_start, rho, 0.0));
}
