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

// How squarely the solids around p face each other where a dynamic body is
// one of them, 0 ..= 1: from each wall's gradient g_k (the union's terms,
// wall_terms), 1 - 2 |sum g_k| / sum |g_k|. A single wall, an edge (0.71)
// or a corner (0.58) read 0; two solids facing each other within 60 degrees
// read more, and 1 when their pushes cancel. Without a body it is 0: a
// static wedge (the pool's rock on the floor) takes whatever pressure its
// particles get, but a body would be thrown by it.
fn wall_squeeze(p: vec3<f32>) -> f32 {
    let h = params.h;
    let lo = (p - params.box_min) / h;
    let hi = (params.box_max - p) / h;
    var sum = vec3<f32>(0.0);
    var size = 0.0;
    for (var a = 0; a < 3; a++) {
        var n = vec3<f32>(0.0);
        n[a] = 1.0;
        let g_lo = wall_g(lo[a]) / (1.0 - wall_phi(lo[a]));
        let g_hi = wall_g(hi[a]) / (1.0 - wall_phi(hi[a]));
        sum += (g_hi - g_lo) * n;
        size += g_lo + g_hi;
    }
    var body = false;
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        if collider_far(colliders[c], p) {
            continue;
        }
        let s = collider_surface(colliders[c], p);
        let g = wall_g(s.dist / h) / (1.0 - wall_phi(s.dist / h));
        sum -= g * s.normal;
        size += g;
        body = body || (c < params.num_bodies && g > 0.0);
    }
    if !body || size <= 0.0 {
        return 0.0;
    }
    return clamp(1.0 - 2.0 * length(sum) / size, 0.0, 1.0);
}

// The density solve's target: rho0, raised, for a particle squeezed
// between solids that face each other, towards what it and the walls alone
// give. Caught between a sinking body and the floor, no motion of the fluid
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
    if i >= params.num_particles {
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
        let d = p - sorted_pos[neighbour(i, k)].xyz;
        sum += kernel_w(length(d), h);
        let g = m * grad_w(d);
        grad_sum += g;
        grad_sq += dot(g, g);
    }
    let walls = wall_density_fraction(p);
    let rho = m * sum + params.rest_density * walls;
    grad_sum += params.rest_density * wall_density_gradient(p);
    let denom = dot(grad_sum, grad_sum) + grad_sq;
    let floor = 1e-6 * (params.rest_density / h) * (params.rest_density / h);
    let squeeze = wall_squeeze(p);
    // squeezed, the walls' pushes on it cancel and its denominator is
    // small: unbounded, its alpha let its pressure grow without bound
    let alpha = select(0.0, 1.0 / max(denom, squeeze * params.alpha_denom_floor), denom > floor);
    sorted_state[i] = vec2<f32>(rho, density_target(squeeze, walls));
    // both solves' warm-start pressures, which dfsph::warm_start reads for
    // every neighbour (one load instead of the old pressure, its slot's
    // particle and the density); each solve then sums onto its own
    sorted_solver[i] = vec4<f32>(alpha, 0.0, warm_kappa(i, rho, 0u), warm_kappa(i, rho, 1u));
}
