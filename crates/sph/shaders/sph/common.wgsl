// Shared by every sph::* kernel: the step parameters, the bindings, the
// cubic-spline kernel and the analytic wall terms. Mirrors crates/sph/src/cpu.

struct SimParams {
    box_min: vec3<f32>,
    cell_size: f32,         // 2h / reach: a search covers reach cells each side
    box_max: vec3<f32>,
    h: f32,
    gravity: vec3<f32>,
    dt: f32,
    grid_dims: vec3<u32>,
    num_particles: u32,
    mass: f32,
    rest_density: f32,
    stiffness: f32,
    viscosity: f32,
    restitution: f32,
    friction: f32,
    max_speed: f32,
    num_colliders: u32,
    pointer_origin: vec3<f32>,
    pointer_radius: f32,
    pointer_dir: vec3<f32>,
    pointer_strength: f32,  // m/s², > 0 pushes away from the ray, < 0 pulls
    substep_alpha: f32,     // where this sub-step ends inside the frame, (0, 1]
    spacing: f32,
    min_iterations: u32,    // DFSPH: each solve runs at least this many
    max_neighbours: u32,    // DFSPH: slots per neighbour list
    density_tolerance: f32, // DFSPH: mean (rho* - rho0) / rho0 to stop at
    divergence_tolerance: f32, // DFSPH: mean (Drho/Dt) dt / rho0 to stop at
    warm_density: f32,      // share of last sub-step's pressure to start from
    warm_divergence: f32,
    max_iterations: u32,    // DFSPH: the divergence solve runs at most this many
    max_iterations_density: u32, // and the density solve this many
    wall_union: u32,        // 1: walls combine as a union (DFSPH), 0: as a sum (WCSPH)
    num_bodies: u32,        // the first num_bodies colliders are dynamic bodies
    alpha_denom_floor: f32, // DFSPH: the least denominator of alpha (DerivedParams)
    cohesion: f32,          // Akinci's gamma (DerivedParams::cohesion), 0: no surface tension
    adhesion: f32,          // Akinci's beta against plane walls, 0: no adhesion
    num_sinks: u32,         // sink boxes, in colliders[] after the num_colliders solids
    wall_min: vec3<f32>,    // the container's planes as walls: an open face lies far out
    emit_first: u32,        // this sub-step's emitter points in sph::emit's candidates
    wall_max: vec3<f32>,
    emit_count: u32,
    compact: u32,           // 1: dead slots sort last, integrate writes sorted order
    _pad1: u32,
    _pad2: u32,
    _pad3: u32,
}

struct Collider {
    center: vec3<f32>,
    kind: u32,              // 0 = oriented box, 1 = sphere
    half_extents: vec3<f32>,// box half sizes; sphere radius in .x
    _pad0: u32,
    rotation: vec4<f32>,    // unit quaternion (x, y, z, w), local → world
    prev_center: vec3<f32>, // centre at the start of the frame (sub-steps interpolate)
    _pad1: u32,
    velocity: vec3<f32>,
    _pad2: u32,
    angular_velocity: vec3<f32>, // rad/s, world frame
    _pad3: u32,
}

@group(0) @binding(0) var<uniform> params: SimParams;
@group(0) @binding(1) var<storage, read_write> positions: array<vec4<f32>>;   // xyz, w = density
@group(0) @binding(2) var<storage, read_write> velocities: array<vec4<f32>>;  // xyz, w = pressure
@group(0) @binding(3) var<storage, read_write> ext_forces: array<vec4<f32>>;  // N, per particle
@group(0) @binding(4) var<storage, read_write> keys: array<u32>;
@group(0) @binding(5) var<storage, read_write> order: array<u32>;             // sorted slot → particle
@group(0) @binding(6) var<storage, read_write> sorted_pos: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> sorted_vel: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> sorted_state: array<vec2<f32>>; // density, pressure
@group(0) @binding(9) var<storage, read_write> sorted_accel: array<vec4<f32>>;
// cell_start[c] = first sorted slot whose key is >= c (num_cells + 1 entries),
// so cells a..=b hold the slots cell_start[a] .. cell_start[b + 1].
@group(0) @binding(10) var<storage, read_write> cell_start: array<u32>;
// A uniform, not storage: the solver's control passes then bind 15 storage
// buffers, within OpenGL's 16. MAX_COLLIDERS matches crates/sph/src/particle.rs.
const MAX_COLLIDERS: u32 = 64u;
@group(0) @binding(11) var<uniform> colliders: array<Collider, MAX_COLLIDERS>;
// The same block bound again as read-only storage, read where a value ends a
// loop or picks a branch. Mesa 22's lavapipe folds uniforms that steer
// control flow into the kernel and, with no cache, compiles it again at every
// bind (a dispatch 40-60 % slower, 6 MB a frame more; BENCHMARKS.md).
// tests/uniform_branches.rs checks every shader for such a branch.
@group(0) @binding(15) var<storage, read> steer: SimParams;

const WG: u32 = 64u;
const PI: f32 = 3.14159265358979;

// 2D dispatch so more than 65535 * 64 particles fit the dispatch limits.
fn particle_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}

fn cell_of(p: vec3<f32>) -> vec3<i32> {
    let c = vec3<i32>(floor((p - params.box_min) / params.cell_size));
    return clamp(c, vec3<i32>(0), vec3<i32>(params.grid_dims) - 1);
}

// Collision-free hash: the container bounds the domain, so the linear cell
// index is a perfect hash and neighbouring cells never alias.
fn cell_key(c: vec3<i32>) -> u32 {
    let d = params.grid_dims;
    return u32(c.x) + d.x * (u32(c.y) + d.y * u32(c.z));
}

// How many cells each side of a particle's own a search covers: the support
// 2h is that many cells (1 for cells of side 2h, 2 for side h). From
// `steer`, since it ends the search loops.
fn cell_reach() -> i32 {
    return i32(round(2.0 * steer.h / steer.cell_size));
}

// Particles alive in this sub-step's sorted order: the dead and the unused
// slots take key num_cells, so the sort puts them last and the ranges'
// first slot of that key is their count (cell_start's tail, sph::ranges).
fn num_cells() -> u32 {
    return params.grid_dims.x * params.grid_dims.y * params.grid_dims.z;
}

fn alive() -> u32 {
    return cell_start[num_cells()];
}

// Runs of cells a search walks: (2 reach + 1)^2.
fn neighbour_rows() -> u32 {
    let w = u32(2 * cell_reach() + 1);
    return w * w;
}

// The cells around c as runs of consecutive keys (x varies fastest), so
// each run (one row in y and z) is one contiguous range of sorted slots.
struct Run {
    start: u32,
    end: u32,
}

fn neighbour_run(c: vec3<i32>, row: u32) -> Run {
    let dims = vec3<i32>(steer.grid_dims);
    let reach = cell_reach();
    let w = u32(2 * reach + 1);
    let y = c.y + i32(row % w) - reach;
    let z = c.z + i32(row / w) - reach;
    if y < 0 || y >= dims.y || z < 0 || z >= dims.z {
        return Run(0u, 0u);
    }
    let x0 = max(c.x - reach, 0);
    let x1 = min(c.x + reach, dims.x - 1);
    return Run(cell_start[cell_key(vec3<i32>(x0, y, z))], cell_start[cell_key(vec3<i32>(x1, y, z)) + 1u]);
}

// Cubic spline, support 2h, normalised in 3D by 1/(pi h^3).
fn kernel_w(r: f32, h: f32) -> f32 {
    let q = r / h;
    let s = 1.0 / (PI * h * h * h);
    if q < 1.0 {
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    }
    if q < 2.0 {
        let t = 2.0 - q;
        return s * 0.25 * t * t * t;
    }
    return 0.0;
}

// K(0, h), the particle's own share, with no branch: kernel_w(0.0, h)'s
// q < 1 test reads only a uniform, and Mesa 22's lavapipe compiles a kernel
// with such a test again at every bind (with `steer` below, the last of the
// 8 compiles a frame it made where the container did not start at 0;
// BENCHMARKS.md).
fn kernel_w_self(h: f32) -> f32 {
    return 1.0 / (PI * h * h * h);
}

// dK/dr for the pressure force, with the slope held at its q = 2/3 value
// below 2/3 (Thomas & Couchman): the true slope vanishes at r -> 0, which
// lets close pairs clump; the held slope keeps them apart.
fn kernel_dw_pressure(r: f32, h: f32) -> f32 {
    if r < 2.0 / 3.0 * h {
        return -1.0 / (PI * h * h * h * h);
    }
    return kernel_dw(r, h);
}

// dK/dr, the true slope.
fn kernel_dw(r: f32, h: f32) -> f32 {
    let q = r / h;
    let s = 1.0 / (PI * h * h * h * h);
    if q < 1.0 {
        return s * (-3.0 * q + 2.25 * q * q);
    }
    if q < 2.0 {
        let t = 2.0 - q;
        return s * (-0.75 * t * t);
    }
    return 0.0;
}

// Discrete SPH Laplacian weight -2 (dK/dr) / r, >= 0 everywhere, so the
// viscous term only ever pulls velocities together (never pumps energy in,
// unlike the cubic spline's own Laplacian, which is negative for q < 1).
fn kernel_lap(r: f32, h: f32) -> f32 {
    let q = r / h;
    let s = 1.0 / (PI * h * h * h * h * h);
    if q < 1.0 {
        return -2.0 * s * (-3.0 + 2.25 * q);
    }
    if q < 2.0 {
        let t = 2.0 - q;
        return 2.0 * s * 0.75 * t * t / q;
    }
    return 0.0;
}

// Akinci et al. 2013's cohesion spline C(r), support `reach` (their h, our
// 2h): attraction between reach/2 and reach, repulsion below. Twin:
// kernel::cohesion.
fn kernel_cohesion(r: f32, reach: f32) -> f32 {
    if r >= reach || r <= 0.0 {
        return 0.0;
    }
    let r3 = reach * reach * reach;
    let s = 32.0 / (PI * r3 * r3 * r3);
    let t = (reach - r) * (reach - r) * (reach - r) * r * r * r;
    if 2.0 * r > reach {
        return s * t;
    }
    return s * (2.0 * t - r3 * r3 / 64.0);
}

// Akinci et al. 2013's adhesion spline A(r): attraction between reach/2
// and reach only. Twin: kernel::adhesion.
fn kernel_adhesion(r: f32, reach: f32) -> f32 {
    if r >= reach || 2.0 * r <= reach {
        return 0.0;
    }
    let x = 2.0 * (2.0 * r - reach) * (reach - r) / reach;
    return 0.007 / pow(reach, 3.25) * sqrt(sqrt(x));
}

// What a plane wall of rest density pulls a particle at distance d with, per
// unit beta rho0: pi * integral over [max(d, reach/2), reach] of A(r) (r^2 -
// d^2) dr, by 8-point Gauss-Legendre (twin: kernel::wall_adhesion).
const GAUSS_X = array<f32, 4>(0.18343464, 0.5255324, 0.7966665, 0.9602899);
const GAUSS_W = array<f32, 4>(0.3626838, 0.31370665, 0.22238103, 0.10122854);

fn wall_adhesion_g(d: f32, reach: f32) -> f32 {
    let lo = max(d, 0.5 * reach);
    if lo >= reach {
        return 0.0;
    }
    let mid = 0.5 * (reach + lo);
    let half = 0.5 * (reach - lo);
    var sum = 0.0;
    for (var m = 0u; m < 4u; m++) {
        let r_in = mid - half * GAUSS_X[m];
        let r_out = mid + half * GAUSS_X[m];
        sum += GAUSS_W[m] * (kernel_adhesion(r_in, reach) * (r_in * r_in - d * d)
            + kernel_adhesion(r_out, reach) * (r_out * r_out - d * d));
    }
    return PI * half * sum;
}

// Volume fraction of the kernel that lies beyond a plane at distance d
// (delta = d / h): the density a wall of rest fluid would add, / rest density.
fn wall_phi(delta: f32) -> f32 {
    let x = max(delta, 0.0);
    let x2 = x * x;
    let x3 = x2 * x;
    if x < 1.0 {
        return x3 * x3 / 20.0 - 3.0 * x2 * x3 / 20.0 + x3 / 3.0 - 0.7 * x + 0.5;
    }
    if x < 2.0 {
        // in t = 2 - delta: the expanded polynomial's O(6) terms cancel in f32
        let t = 2.0 - x;
        let t5 = t * t * t * t * t;
        return t5 * (3.0 - t) / 60.0;
    }
    return 0.0;
}

// -d(phi)/d(delta) / 2: the kernel mass on the plane at distance delta.
fn wall_g(delta: f32) -> f32 {
    let x = max(delta, 0.0);
    let x2 = x * x;
    if x < 1.0 {
        return -0.15 * x2 * x2 * x + 0.375 * x2 * x2 - 0.5 * x2 + 0.35;
    }
    if x < 2.0 {
        let t = 2.0 - x;
        return t * t * t * t * (5.0 - 2.0 * t) / 40.0;
    }
    return 0.0;
}

fn quat_rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

fn quat_conj(q: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(-q.xyz, q.w);
}

struct Surface {
    dist: f32,          // signed distance, < 0 inside the solid
    normal: vec3<f32>,  // outward unit normal at the closest surface point
}

fn collider_center(c: Collider) -> vec3<f32> {
    return mix(c.prev_center, c.center, params.substep_alpha);
}

// Whether p is beyond every term of collider c: farther than 2h from its
// bounding sphere, where wall_phi, wall_g and the constraint are all exactly
// zero, so skipping it changes no bit. With many bodies most of a particle's
// colliders are far, and the full surface distance (a quaternion rotation for
// a box) was most of a pass's cost.
fn collider_far(c: Collider, p: vec3<f32>) -> bool {
    var bound = c.half_extents.x;
    if c.kind == 0u {
        bound = length(c.half_extents);
    }
    let d = p - collider_center(c);
    let reach = bound + 2.0 * params.h;
    return dot(d, d) > reach * reach;
}

// The solid's velocity at x: its centre's plus the spin's.
fn collider_point_velocity(c: Collider, x: vec3<f32>) -> vec3<f32> {
    return c.velocity + cross(c.angular_velocity, x - collider_center(c));
}

fn collider_surface(c: Collider, p: vec3<f32>) -> Surface {
    let center = collider_center(c);
    if c.kind == 1u {
        let d = p - center;
        let len = length(d);
        var n = vec3<f32>(0.0, 1.0, 0.0);
        if len > 1e-12 {
            n = d / len;
        }
        return Surface(len - c.half_extents.x, n);
    }
    let local = quat_rotate(quat_conj(c.rotation), p - center);
    let q = abs(local) - c.half_extents;
    var n_local: vec3<f32>;
    var dist: f32;
    if any(q > vec3<f32>(0.0)) {
        let outside = max(q, vec3<f32>(0.0));
        dist = length(outside);
        n_local = sign(local) * outside / dist;
    } else {
        // inside: leave through the nearest face
        dist = max(q.x, max(q.y, q.z));
        if q.x >= q.y && q.x >= q.z {
            n_local = vec3<f32>(select(-1.0, 1.0, local.x >= 0.0), 0.0, 0.0);
        } else if q.y >= q.z {
            n_local = vec3<f32>(0.0, select(-1.0, 1.0, local.y >= 0.0), 0.0);
        } else {
            n_local = vec3<f32>(0.0, 0.0, select(-1.0, 1.0, local.z >= 0.0));
        }
    }
    return Surface(dist, quat_rotate(c.rotation, n_local));
}

// Density from the container walls and solid colliders, each treated
// locally as a plane of rest fluid (a mirrored half-space), in units of rest
// density. DFSPH combines the walls as a union, 1 - prod(1 - phi_k): a sum
// counts the kernel volume beyond two walls twice, and overfilled the box's
// edges by 9.5 % and its corners by 17 % on a rest lattice (union: 6 % and
// 7 %; the 4 % at a flat wall is the lattice against the continuum). WCSPH
// keeps the seed's sum: with the union its resting column's pairs nearer
// than 0.7 s doubled (49 -> 102 of 2 000 on OpenGL), past its clumping test.
fn wall_density_fraction(p: vec3<f32>) -> f32 {
    if steer.wall_union == 0u {
        return wall_sum_fraction(p);
    }
    let h = params.h;
    let lo = (p - params.wall_min) / h;
    let hi = (params.wall_max - p) / h;
    var empty = (1.0 - wall_phi(lo.x)) * (1.0 - wall_phi(lo.y)) * (1.0 - wall_phi(lo.z))
              * (1.0 - wall_phi(hi.x)) * (1.0 - wall_phi(hi.y)) * (1.0 - wall_phi(hi.z));
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        if collider_far(colliders[c], p) {
            continue;
        }
        let s = collider_surface(colliders[c], p);
        empty *= 1.0 - wall_phi(s.dist / h);
    }
    return 1.0 - empty;
}

// Gradient of the wall volume fraction (points into the walls).
fn wall_density_gradient(p: vec3<f32>) -> vec3<f32> {
    if steer.wall_union == 0u {
        return wall_sum_gradient(p);
    }
    return wall_terms(p).gradient;
}

// The seed's sum, sum_k phi_k, and its gradient (WCSPH).
fn wall_sum_fraction(p: vec3<f32>) -> f32 {
    let h = params.h;
    let lo = (p - params.wall_min) / h;
    let hi = (params.wall_max - p) / h;
    var phi = wall_phi(lo.x) + wall_phi(lo.y) + wall_phi(lo.z)
            + wall_phi(hi.x) + wall_phi(hi.y) + wall_phi(hi.z);
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        if collider_far(colliders[c], p) {
            continue;
        }
        let s = collider_surface(colliders[c], p);
        phi += wall_phi(s.dist / h);
    }
    return phi;
}

fn wall_sum_gradient(p: vec3<f32>) -> vec3<f32> {
    let h = params.h;
    let lo = (p - params.wall_min) / h;
    let hi = (params.wall_max - p) / h;
    let k = 2.0 / h;
    var g = k * vec3<f32>(wall_g(hi.x) - wall_g(lo.x), wall_g(hi.y) - wall_g(lo.y), wall_g(hi.z) - wall_g(lo.z));
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        if collider_far(colliders[c], p) {
            continue;
        }
        let s = collider_surface(colliders[c], p);
        g -= k * wall_g(s.dist / h) * s.normal;
    }
    return g;
}

// The union's gradient in one pass over the walls: grad phi_k prod_{l != k}
// (1 - phi_l) = empty * grad phi_k / (1 - phi_k), and phi_k <= 1/2, so the
// division is safe. `moving` is the same sum dotted with each wall's
// velocity (the container rests), for the walls' share of D rho / Dt.
struct WallTerms {
    gradient: vec3<f32>,  // grad of the union (points into the walls)
    moving: f32,          // sum_k v_k . (share of the gradient from wall k)
    fraction: f32,        // the union's volume fraction, 1 - prod_k (1 - phi_k)
    // How squarely the solids face each other where a dynamic body is one of
    // them, 0 ..= 1: 1 - 2 |sum g_k| / sum |g_k| over the walls' terms. A
    // single wall, an edge (0.71) or a corner (0.58) read 0; two solids
    // facing each other within 60 degrees read more, and 1 when their pushes
    // cancel. Without a body it is 0 (dfsph::density says why).
    squeeze: f32,
}

fn wall_terms(p: vec3<f32>) -> WallTerms {
    let h = params.h;
    let lo = (p - params.wall_min) / h;
    let hi = (params.wall_max - p) / h;
    let k = 2.0 / h;
    var empty = 1.0;
    var sum = vec3<f32>(0.0);
    var size = 0.0;
    var moving = 0.0;
    var body = false;
    for (var a = 0; a < 3; a++) {
        var n = vec3<f32>(0.0);
        n[a] = 1.0;
        // grad phi points into the wall: -axis for the low plane, +axis for the high
        let phi_lo = wall_phi(lo[a]);
        let phi_hi = wall_phi(hi[a]);
        empty *= (1.0 - phi_lo) * (1.0 - phi_hi);
        let g_lo = k * wall_g(lo[a]) / (1.0 - phi_lo);
        let g_hi = k * wall_g(hi[a]) / (1.0 - phi_hi);
        sum += (g_hi - g_lo) * n;
        size += g_lo + g_hi;
    }
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        let col = colliders[c];
        if collider_far(col, p) {
            continue;
        }
        let s = collider_surface(col, p);
        let delta = s.dist / h;
        let phi = wall_phi(delta);
        empty *= 1.0 - phi;
        let size_c = k * wall_g(delta) / (1.0 - phi);
        let g = -size_c * s.normal;
        sum += g;
        size += size_c;
        moving += dot(collider_point_velocity(col, p), g);
        body = body || (c < params.num_bodies && size_c > 0.0);
    }
    var squeeze = 0.0;
    if body && size > 0.0 {
        squeeze = clamp(1.0 - 2.0 * length(sum) / size, 0.0, 1.0);
    }
    return WallTerms(empty * sum, empty * moving, 1.0 - empty, squeeze);
}

// Velocity after touching a solid with outward normal n moving at
// wall_velocity: restitution on the normal part, friction on the tangential.
fn collide(v: vec3<f32>, n: vec3<f32>, wall_velocity: vec3<f32>) -> vec3<f32> {
    let rel = v - wall_velocity;
    let vn = dot(rel, n);
    if vn >= 0.0 {
        return v; // already leaving the surface
    }
    let tangential = rel - vn * n;
    return wall_velocity + (1.0 - params.friction) * tangential - params.restitution * vn * n;
}

// The hard constraints: colliders, then the container last, so whatever the
// colliders did, nothing leaves the box. Returns the new position and
// velocity, and the velocity change collider `watched` gave (sph::body_forces
// replays the constraints to find a body's share; NO_COLLIDER watches none).
struct Constrained {
    p: vec3<f32>,
    v: vec3<f32>,
    watched_dv: vec3<f32>,
}

const NO_COLLIDER: u32 = 0xffffffffu;

fn constrain(p_in: vec3<f32>, v_in: vec3<f32>) -> Constrained {
    return constrain_watching(p_in, v_in, NO_COLLIDER);
}

fn constrain_watching(p_in: vec3<f32>, v_in: vec3<f32>, watched: u32) -> Constrained {
    var p = p_in;
    var v = v_in;
    var dv = vec3<f32>(0.0);
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        let col = colliders[c];
        if collider_far(col, p) {
            continue;
        }
        let s = collider_surface(col, p);
        if s.dist < 0.0 {
            p -= s.dist * s.normal;
            let after = collide(v, s.normal, collider_point_velocity(col, p));
            if c == watched {
                dv += after - v;
            }
            v = after;
        }
    }
    for (var k = 0; k < 3; k++) {
        if p[k] < params.wall_min[k] {
            p[k] = params.wall_min[k];
            var n = vec3<f32>(0.0);
            n[k] = 1.0;
            v = collide(v, n, vec3<f32>(0.0));
        }
        if p[k] > params.wall_max[k] {
            p[k] = params.wall_max[k];
            var n = vec3<f32>(0.0);
            n[k] = -1.0;
            v = collide(v, n, vec3<f32>(0.0));
        }
    }
    return Constrained(p, v, dv);
}

fn pointer_accel(p: vec3<f32>) -> vec3<f32> {
    if steer.pointer_strength == 0.0 {
        return vec3<f32>(0.0);
    }
    let rel = p - params.pointer_origin;
    let along = max(dot(rel, params.pointer_dir), 0.0);
    let radial = rel - along * params.pointer_dir;
    let dist = length(radial);
    if dist >= params.pointer_radius || dist < 1e-6 {
        return vec3<f32>(0.0);
    }
    let falloff = 1.0 - dist / params.pointer_radius;
    return params.pointer_strength * falloff * (radial / dist);
}

// One collider's pull on the water at p, as a plane wall of rest density
// (Akinci et al. 2013's adhesion; twin: cpu::collider_adhesion).
fn collider_adhesion(c: Collider, p: vec3<f32>) -> vec3<f32> {
    let s = collider_surface(c, p);
    let g = wall_adhesion_g(max(s.dist, 0.0), 2.0 * params.h);
    return -params.adhesion * params.rest_density * g * s.normal;
}

// The container's faces' and the colliders' pull on the water at p (twin:
// cpu::wall_adhesion). Call only where steer.adhesion > 0.
fn wall_adhesion(p: vec3<f32>) -> vec3<f32> {
    let reach = 2.0 * params.h;
    let k = params.adhesion * params.rest_density;
    let lo = p - params.wall_min;
    let hi = params.wall_max - p;
    var a = vec3<f32>(0.0);
    for (var axis = 0; axis < 3; axis++) {
        var n = vec3<f32>(0.0);
        n[axis] = 1.0;
        a += k * (wall_adhesion_g(max(hi[axis], 0.0), reach) - wall_adhesion_g(max(lo[axis], 0.0), reach)) * n;
    }
    let num_colliders = steer.num_colliders;
    for (var c = 0u; c < num_colliders; c++) {
        let col = colliders[c];
        if collider_far(col, p) {
            continue;
        }
        a += collider_adhesion(col, p);
    }
    return a;
}
