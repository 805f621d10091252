// Shared by the dfsph::* kernels and sph::neighbours, composed after
// sph/common.wgsl: the neighbour lists, the solver's per-particle state and
// its GPU-side control block. Mirrors crates/sph/src/cpu_dfsph.rs.

// Largest speed and iteration counts of the frame, cleared at each step.
struct FrameStats {
    vmax: atomic<u32>,              // f32 bits; a speed >= 0 orders like its bits
    substeps: u32,
    iterations: array<u32, 2>,      // summed over the frame; 0 divergence, 1 density
    max_iterations: array<u32, 2>,  // most in one sub-step
    max_error: array<f32, 2>,       // largest error a solve stopped at
}

// One per solve, reset by its warm start.
struct SolverCtl {
    iterations: u32,
    done: u32,
    error: f32,                     // mean error at the last check
    _pad: u32,
}

struct Solver {
    frame: FrameStats,
    ctl: array<SolverCtl, 2>,
    partials: array<vec2<f32>>,     // per workgroup of an error pass: error sum, largest error
}

@group(0) @binding(12) var<storage, read_write> warm: array<vec4<f32>>;          // per particle: kappa divergence, kappa density
// counts in [0, N); the k-th neighbour of slot i at N (1 + k) + i, so a
// workgroup's reads of the k-th neighbours are contiguous
@group(0) @binding(13) var<storage, read_write> neighbours: array<u32>;
@group(0) @binding(14) var<storage, read_write> sorted_solver: array<vec4<f32>>; // alpha, this iteration's kappa, kappa sums (divergence, density)
@group(0) @binding(15) var<storage, read_write> solver: Solver;

fn neighbour_count(i: u32) -> u32 {
    return neighbours[i];
}

fn neighbour(i: u32, k: u32) -> u32 {
    return neighbours[params.num_particles * (1u + k) + i];
}

// Gradient of K(|d|) with respect to x_i, d = x_i - x_j (zero at d = 0).
fn grad_w(d: vec3<f32>) -> vec3<f32> {
    let r = length(d);
    if r <= 1e-9 * params.h {
        return vec3<f32>(0.0);
    }
    return kernel_dw(r, params.h) / r * d;
}

// The walls' share of D rho_i / Dt: rho0 sum_k (v_i - v_k) . grad phi_k
// (each wall's share of the union's gradient), with each wall's velocity:
// the container rests, colliders move.
fn wall_rate(p: vec3<f32>, v: vec3<f32>) -> f32 {
    let t = wall_terms(p);
    return params.rest_density * (dot(v, t.gradient) - t.moving);
}

// A solve stops only once no particle's error exceeds this many times the
// tolerance: the mean alone let one particle of a dam break's impact sit at
// 5 % compression while the mean read 0.02 %.
const MAX_ERROR_FACTOR: f32 = 20.0;

// A particle with too few neighbours (a splash, the free surface) gets no
// divergence solve: its velocity divergence is not meaningful there.
const FULL_FRACTION: f32 = 0.8;

fn workgroup_index(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.x + wid.y * nwg.x;
}

// D rho_i / Dt of the current velocities: sum_j m (v_i - v_j) . grad K_ij
// plus the walls' share. Both error passes start from it.
fn compression_rate(i: u32) -> f32 {
    let p = sorted_pos[i].xyz;
    let v = sorted_vel[i].xyz;
    var rate = wall_rate(p, v);
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let j = neighbour(i, k);
        rate += params.mass * dot(v - sorted_vel[j].xyz, grad_w(p - sorted_pos[j].xyz));
    }
    return rate;
}

var<workgroup> error_sums: array<vec2<f32>, 64>;

// The workgroup's error sum and largest error into its slot of
// solver.partials, for dfsph::solver_check. Every invocation of the
// workgroup must call it.
fn store_error_sum(err: f32, lid: u32, wid: vec3<u32>, nwg: vec3<u32>) {
    error_sums[lid] = vec2<f32>(err, err);
    for (var s = 32u; s > 0u; s >>= 1u) {
        workgroupBarrier();
        if lid < s {
            let a = error_sums[lid];
            let b = error_sums[lid + s];
            error_sums[lid] = vec2<f32>(a.x + b.x, max(a.y, b.y));
        }
    }
    if lid == 0u {
        solver.partials[workgroup_index(wid, nwg)] = error_sums[0];
    }
}

fn error_groups() -> u32 {
    return (steer.num_particles + WG - 1u) / WG;
}
