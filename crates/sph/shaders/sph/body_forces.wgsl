// sph::body_forces — what the fluid gave each dynamic body this sub-step, as
// the reaction to what the body gave the fluid (Newton's third law, exactly):
// minus the momentum its wall-pressure term, its hard constraint and its
// adhesion added to each particle. Row y of workgroups is body y (the first num_bodies
// colliders); BODY_GROUPS workgroups stride over the particles and each
// writes one partial sum, reduced by sph::body_sum.
//
// The wall-pressure term of particle i from body b: the solvers apply
// dv = -dt (p_i / rho_i^2) rho0 grad(phi) with grad(phi) summed over walls;
// body b's share of the gradient is the one wall_terms (union, DFSPH) or
// wall_sum_gradient (sum, WCSPH) adds for it. p_i is what the sub-step's
// integrate wrote: for DFSPH kappa_sum rho^2, the pressure that acted.

override PRE_INTEGRATED: bool = true;  // DFSPH: sorted_vel is v(t + dt) before the constraints

const BODY_GROUPS: u32 = 32u;

// per (body, workgroup): impulse (N s), angular impulse about the centre (N m s)
@group(0) @binding(17) var<storage, read_write> body_partials: array<vec4<f32>>;

var<workgroup> impulse_sums: array<vec3<f32>, 64>;
var<workgroup> angular_sums: array<vec3<f32>, 64>;

// Body b's share of grad(phi) at p (points into the body).
fn body_share(b: u32, p: vec3<f32>) -> vec3<f32> {
    let h = params.h;
    let s = collider_surface(colliders[b], p);
    let g = -(2.0 / h) * wall_g(s.dist / h) * s.normal;
    if steer.wall_union == 0u {
        return g;
    }
    let empty = 1.0 - wall_density_fraction(p);
    return empty * g / (1.0 - wall_phi(s.dist / h));
}

// The velocity integrate hands to the constraints.
fn velocity_before_constraints(i: u32, p: vec3<f32>) -> vec3<f32> {
    var v = sorted_vel[i].xyz;
    if !PRE_INTEGRATED {
        let a = sorted_accel[i].xyz + ext_forces[order[i]].xyz / params.mass + pointer_accel(p);
        v += a * params.dt;
    }
    let speed = length(v);
    if speed > params.max_speed {
        v *= params.max_speed / speed;
    }
    return v;
}

// The velocity change body b's constraint gave slot i: integrate's
// constraints replayed from the same velocity.
fn constraint_dv(b: u32, i: u32, p0: vec3<f32>) -> vec3<f32> {
    let v = velocity_before_constraints(i, p0);
    return constrain_watching(p0 + v * params.dt, v, b).watched_dv;
}

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let b = wid.y;
    let center = collider_center(colliders[b]);
    // a particle moves at most one spacing per sub-step (the speed cap), so
    // beyond 4h neither the wall term (2h) nor a constraint can reach it
    let reach = 4.0 * params.h;
    var impulse = vec3<f32>(0.0);
    var angular = vec3<f32>(0.0);
    let n = alive();
    for (var i = wid.x * 64u + lid; i < n; i += BODY_GROUPS * 64u) {
        let p = sorted_pos[i].xyz;
        if collider_surface(colliders[b], p).dist > reach {
            continue;
        }
        let state = sorted_state[i];
        let kappa = state.y / (state.x * state.x);
        var dv_fluid = -params.dt * kappa * params.rest_density * body_share(b, p)
            + constraint_dv(b, i, p);
        if steer.adhesion > 0.0 {
            // the pull the body gave the water (dfsph::surface_tension)
            dv_fluid += params.dt * collider_adhesion(colliders[b], p);
        }
        let j = -params.mass * dv_fluid;
        impulse += j;
        angular += cross(p - center, j);
    }
    impulse_sums[lid] = impulse;
    angular_sums[lid] = angular;
    for (var s = 32u; s > 0u; s >>= 1u) {
        workgroupBarrier();
        if lid < s {
            impulse_sums[lid] += impulse_sums[lid + s];
            angular_sums[lid] += angular_sums[lid + s];
        }
    }
    if lid == 0u {
        let slot = 2u * (b * BODY_GROUPS + wid.x);
        body_partials[slot] = vec4<f32>(impulse_sums[0], 0.0);
        body_partials[slot + 1u] = vec4<f32>(angular_sums[0], 0.0);
    }
}
