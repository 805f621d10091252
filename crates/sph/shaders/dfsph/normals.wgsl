// dfsph::normals — Akinci et al. 2013's surface normal of each slot,
// n_i = H sum_j (m / rho_j) grad W_ij with H = 2h the cohesion's reach: zero
// inside the water, of length about 1 at its surface, pointing into it.
// dfsph::surface_tension reads it for the curvature term. Twin:
// cpu::Pass::normals.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    var n = vec3<f32>(0.0);
    let count = neighbour_count(i);
    for (var k = 0u; k < count; k++) {
        let j = neighbour(i, k);
        n += grad_w(p - gather_pos(j)) / gather_density(j);
    }
    textureStore(normal_out, texel(i), vec4<f32>(2.0 * params.h * params.mass * n, 0.0));
}
