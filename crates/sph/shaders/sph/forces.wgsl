// sph::forces — the acceleration of each particle: symmetric pressure, Müller's
// viscosity with a positive Laplacian, the walls' pressure, gravity.
// Pressure uses -sum m (p_i/rho_i^2 + p_j/rho_j^2) grad K rather than Müller's
// -sum m (p_i + p_j)/(2 rho_j) grad K / rho_i: both are pairwise symmetric, but
// Müller's halves the bulk gradient (p_i sum V grad K -> 0) and, with walls,
// is not the derivative of any energy, so resting fluid near walls boiled.
// This form is, so together with the wall term below no energy is created.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= alive() {
        return;
    }
    let p = sorted_pos[i].xyz;
    let v = sorted_vel[i].xyz;
    let state = sorted_state[i];
    let rho_i = state.x;
    let p_i = state.y;
    let h = params.h;
    let support2 = 4.0 * h * h;
    let c = cell_of(p);
    var f_pressure = vec3<f32>(0.0);
    var f_viscous = vec3<f32>(0.0);
    let rows = neighbour_rows();
    for (var row = 0u; row < rows; row++) {
        let run = neighbour_run(c, row);
        for (var j = run.start; j < run.end; j++) {
            let d = p - sorted_pos[j].xyz;
            let r2 = dot(d, d);
            if r2 >= support2 || r2 <= 0.0 {
                continue; // out of reach, or i itself (or a coincident twin)
            }
            let r = sqrt(r2);
            let sj = sorted_state[j];
            let grad = kernel_dw_pressure(r, h) / r * d;
            f_pressure -= (p_i / (rho_i * rho_i) + sj.y / (sj.x * sj.x)) * grad;
            f_viscous += (sorted_vel[j].xyz - v) / sj.x * kernel_lap(r, h);
        }
    }
    // wall term from the same energy: rho_i gains rest_density * phi(x_i)
    let walls = -p_i * params.rest_density / (rho_i * rho_i) * wall_density_gradient(p);
    let a = params.mass * (f_pressure + params.viscosity * f_viscous / rho_i) + walls;
    sorted_accel[i] = vec4<f32>(a + params.gravity, 0.0);
}
