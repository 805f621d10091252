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
    population: vec4<u32>,          // copied from cell_start's tail at the frame's end
    partials: array<vec2<f32>>,     // per workgroup of an error pass: error sum, largest error
}

@group(0) @binding(12) var<storage, read_write> warm: array<vec4<f32>>;          // per particle: kappa divergence, kappa density
@group(0) @binding(13) var<storage, read_write> sorted_solver: array<vec4<f32>>; // alpha, this iteration's kappa, kappa sums (divergence, density)
@group(0) @binding(14) var<storage, read_write> solver: Solver;

// What the neighbour loops read of other slots, mirrored into textures
// (group 1, crates/sph/src/fluid/gather.rs): Mesa's llvmpipe turns every
// storage-buffer load into a branchy loop over the SIMD lanes, but gathers
// texels in SIMD, so a loop over the neighbours' positions reads them 3-5x
// faster from a texture (BENCHMARKS.md, 2026-12-17 third session). The
// buffers stay the state: a kernel reads its own slot from them and writes
// both. Texel e of a texture holds entry e, row by row, GATHER_WIDTH a row.
const GATHER_WIDTH: u32 = 8192u;
const GATHER_SHIFT: u32 = 13u;
// The lists: counts in [0, N); the k-th neighbour of slot i at N (1 + k) + i.
@group(1) @binding(0) var nbr_tex: texture_2d<u32>;
@group(1) @binding(1) var pos_tex: texture_2d<f32>;    // sorted_pos, copied after sph::reorder
@group(1) @binding(2) var vel_tex: texture_2d<f32>;    // sorted_vel
@group(1) @binding(3) var kappa_tex: texture_2d<f32>;  // sorted_solver.y: this iteration's kappa
@group(1) @binding(4) var warm_tex: texture_2d<f32>;   // from dfsph::density: sorted_solver.zw, then rho
// The same textures for the kernel that writes one; a pass binds the group
// whose layout has the texture it writes here and the others above.
@group(1) @binding(5) var nbr_out: texture_storage_2d<r32uint, write>;
@group(1) @binding(6) var vel_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(7) var kappa_out: texture_storage_2d<r32float, write>;
@group(1) @binding(8) var warm_out: texture_storage_2d<rgba32float, write>;
// Akinci's surface normals, from dfsph::normals (only where surface tension
// or adhesion is on).
@group(1) @binding(9) var normal_tex: texture_2d<f32>;
@group(1) @binding(10) var normal_out: texture_storage_2d<rgba32float, write>;

fn texel(e: u32) -> vec2<u32> {
    return vec2<u32>(e & (GATHER_WIDTH - 1u), e >> GATHER_SHIFT);
}

fn neighbour_count(i: u32) -> u32 {
    return textureLoad(nbr_tex, texel(i), 0).x;
}

fn neighbour(i: u32, k: u32) -> u32 {
    return textureLoad(nbr_tex, texel(params.num_particles * (1u + k) + i), 0).x;
}

fn gather_pos(j: u32) -> vec3<f32> {
    return textureLoad(pos_tex, texel(j), 0).xyz;
}

fn gather_vel(j: u32) -> vec3<f32> {
    return textureLoad(vel_tex, texel(j), 0).xyz;
}

fn gather_kappa(j: u32) -> f32 {
    return textureLoad(kappa_tex, texel(j), 0).x;
}

// Slot j's warm-start kappa of solve s (0 divergence, 1 density).
fn gather_warm(j: u32, s: u32) -> f32 {
    return textureLoad(warm_tex, texel(j), 0)[s];
}

// Slot j's density this sub-step (sorted_state[j].x).
fn gather_density(j: u32) -> f32 {
    return textureLoad(warm_tex, texel(j), 0).z;
}

// Slot j's surface normal this sub-step (dfsph::normals).
fn gather_normal(j: u32) -> vec3<f32> {
    return textureLoad(normal_tex, texel(j), 0).xyz;
}

// Slot i's new velocity, into its buffer slot and the mirror.
fn store_vel(i: u32, v: vec3<f32>) {
    sorted_vel[i] = vec4<f32>(v, 0.0);
    textureStore(vel_out, texel(i), vec4<f32>(v, 0.0));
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
        rate += params.mass * dot(v - gather_vel(j), grad_w(p - gather_pos(j)));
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

// Workgroups of the solves' error passes: one thread a living particle.
fn error_groups() -> u32 {
    return groups_for(alive());
}

// Workgroups for one thread a slot, at least one.
fn groups_for(threads: u32) -> u32 {
    return max((threads + WG - 1u) / WG, 1u);
}

// The indirect dispatches the control passes write (group 2, bound only by
// them: a pass dispatched from args must not also bind it as storage).
@group(2) @binding(0) var<storage, read_write> args: array<u32>;

// An indirect dispatch of `groups` workgroups at word `at` of args, wrapped
// into y past the dispatch limit (as Fluid::groups on the CPU).
fn set_dispatch(at: u32, groups: u32) {
    let x = min(groups, 65535u);
    args[at] = x;
    args[at + 1u] = (groups + x - 1u) / x;
    args[at + 2u] = 1u;
}
