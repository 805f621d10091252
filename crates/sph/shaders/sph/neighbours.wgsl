// sph::neighbours — each sorted slot's neighbours within 2h (itself
// excluded), in sorted order, into their texture, read by every later DFSPH pass instead of the
// ~125 candidates of the cells within 2h. At most params.max_neighbours are kept.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    let n = params.num_particles;
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let support2 = 4.0 * params.h * params.h;
    let c = cell_of(p);
    var count = 0u;
    let rows = neighbour_rows();
    for (var row = 0u; row < rows; row++) {
        let run = neighbour_run(c, row);
        for (var j = run.start; j < run.end; j++) {
            let d = p - gather_pos(j);
            if j != i && dot(d, d) < support2 && count < params.max_neighbours {
                textureStore(nbr_out, texel(n * (1u + count) + i), vec4<u32>(j));
                count++;
            }
        }
    }
    textureStore(nbr_out, texel(i), vec4<u32>(count));
}
