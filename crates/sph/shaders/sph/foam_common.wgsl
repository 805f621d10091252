// sph/foam_common.wgsl — the prelude of the diffuse-particle kernels
// (sph::foam_advect, sph::foam_spawn), after sph/common.wgsl: their
// parameters (`FoamParams` in crates/sph/src/foam.rs), buffers and random
// numbers. The CPU twin is crates/sph/src/cpu/foam.rs.

struct FoamParams {
    gravity: vec3<f32>,
    dt: f32,                // the frame's simulated time (s)
    capacity: u32,          // slots in the ring of diffuse particles
    seed: u32,              // changes every frame
    lifetime: f32,          // s, at most
    rate: f32,              // born per fluid particle per second at full potentials
    trapped_air: vec2<f32>, // the trapped-air potential's clamp range (m/s)
    kinetic: vec2<f32>,     // kinetic energy per unit mass's clamp range (J/kg)
    buoyancy: f32,          // bubbles rise at this many g
    drag: f32,              // share of the fluid's velocity a bubble takes per frame
    spray_below: u32,       // fewer fluid neighbours than this: spray
    bubble_above: u32,      // more than this: a bubble; else foam
}

@group(0) @binding(20) var<uniform> foam: FoamParams;
// xyz, w = life left (s); <= 0: a free slot
@group(0) @binding(21) var<storage, read_write> foam_pos: array<vec4<f32>>;
// xyz, w = kind (0 spray, 1 foam, 2 bubble)
@group(0) @binding(22) var<storage, read_write> foam_vel: array<vec4<f32>>;
// diffuse particles ever born (the ring's head)
@group(0) @binding(23) var<storage, read_write> foam_head: array<atomic<u32>, 1>;

// PCG's output permutation (RXS-M-XS) as a hash: cheap and well mixed.
fn hash_u32(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Uniform in [0, 1), the same for the same (i, stream, seed).
fn random(i: u32, stream: u32) -> f32 {
    return f32(hash_u32(hash_u32(i ^ (foam.seed * 2654435769u)) + stream) >> 8u) * (1.0 / 16777216.0);
}

// Ihmsen et al.'s Φ: v clamped to [lo, hi], mapped to [0, 1].
fn clamp_map(v: f32, lo: f32, hi: f32) -> f32 {
    return (min(v, hi) - min(v, lo)) / (hi - lo);
}
