// sph::foam_spawn — diffuse particles (Ihmsen et al. 2012, "Unified spray,
// foam and bubbles for particle-based fluids") are born where the fluid
// traps air and moves fast. Per fluid particle (sorted slot), the
// trapped-air potential Σ_j |v_ij| (1 − v̂_ij · x̂_ij) (1 − r_ij / 2h) is
// large where neighbours close in on each other (a breaking front, an
// impact); it and the kinetic energy per unit mass, each clamped and mapped
// to [0, 1], set how many are born this frame, rounded at random. They
// start in a cube of side h around the particle with its velocity, in the
// next slots of a ring, so the oldest give way when the ring is full. The
// paper's wave-crest potential is left out: it needs surface normals that
// no pass computes.

const MAX_BORN: u32 = 4u;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let x = sorted_pos[i].xyz;
    let v = sorted_vel[i].xyz;
    let support = 2.0 * params.h;
    let c = cell_of(x);
    var trapped = 0.0;
    let rows = neighbour_rows();
    for (var row = 0u; row < rows; row++) {
        let run = neighbour_run(c, row);
        for (var j = run.start; j < run.end; j++) {
            let xij = x - sorted_pos[j].xyz;
            let r = length(xij);
            let vij = v - sorted_vel[j].xyz;
            let speed = length(vij);
            if j == i || r >= support || r < 1e-9 || speed < 1e-9 {
                continue;
            }
            trapped += speed * (1.0 - dot(vij, xij) / (speed * r)) * (1.0 - r / support);
        }
    }
    let potential = clamp_map(trapped, foam.trapped_air.x, foam.trapped_air.y)
        * clamp_map(0.5 * dot(v, v), foam.kinetic.x, foam.kinetic.y);
    let expected = foam.rate * potential * foam.dt;
    let born = min(u32(floor(expected + random(i, 0u))), MAX_BORN);
    for (var k = 0u; k < born; k++) {
        let slot = atomicAdd(&foam_head[0], 1u) % foam.capacity;
        let s = 4u * k + 1u;
        let offset = vec3<f32>(random(i, s), random(i, s + 1u), random(i, s + 2u)) - 0.5;
        let life = foam.lifetime * (0.5 + 0.5 * random(i, s + 3u));
        foam_pos[slot] = vec4<f32>(x + offset * params.h, life);
        foam_vel[slot] = vec4<f32>(v, 0.0);
    }
}
