// sph::density — rho_i = sum_j m K(r_ij, h) over the cells within 2h of i (the
// particle itself included), plus the walls' share; p = k max(rho - rho0, 0).
// Pressure is clamped at zero: a free surface lacks neighbours, and negative
// pressure there would pull particles into clumps.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let h = params.h;
    let support2 = 4.0 * h * h;
    let c = cell_of(p);
    var sum = 0.0;
    let rows = neighbour_rows();
    for (var row = 0u; row < rows; row++) {
        let run = neighbour_run(c, row);
        for (var j = run.start; j < run.end; j++) {
            let d = p - sorted_pos[j].xyz;
            let r2 = dot(d, d);
            if r2 < support2 {
                sum += kernel_w(sqrt(r2), h);
            }
        }
    }
    let rho = params.mass * sum + params.rest_density * wall_density_fraction(p);
    let pressure = params.stiffness * max(rho - params.rest_density, 0.0);
    sorted_state[i] = vec2<f32>(rho, pressure);
}
