// sph::forces — Müller's symmetric pressure and the viscous term, divided by
// rho_i, plus gravity and the walls' pressure: the acceleration of each particle.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= params.num_particles {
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
    for (var dz = -1; dz <= 1; dz++) {
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let nc = c + vec3<i32>(dx, dy, dz);
                if !in_grid(nc) {
                    continue;
                }
                let key = cell_key(nc);
                let end = cell_end[key];
                for (var j = cell_start[key]; j < end; j++) {
                    let d = p - sorted_pos[j].xyz;
                    let r2 = dot(d, d);
                    if r2 >= support2 || r2 <= 0.0 {
                        continue; // out of reach, or i itself (or a coincident twin)
                    }
                    let r = sqrt(r2);
                    let sj = sorted_state[j];
                    let grad = kernel_dw_pressure(r, h) / r * d;
                    f_pressure -= (p_i + sj.y) / (2.0 * sj.x) * grad;
                    f_viscous += (sorted_vel[j].xyz - v) / sj.x * kernel_lap(r, h);
                }
            }
        }
    }
    let f = params.mass * (f_pressure + params.viscosity * f_viscous);
    let walls = -p_i * wall_density_gradient(p);
    sorted_accel[i] = vec4<f32>((f + walls) / rho_i + params.gravity, 0.0);
}
