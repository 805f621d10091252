// sph::foam_advect — one frame of each live diffuse particle, by what
// surrounds it (Ihmsen et al. 2012): with few fluid neighbours it is spray
// and falls ballistically; among many it is a bubble, pushed up by
// buoyancy and dragged along by the fluid; in between it is foam and rides
// the fluid's kernel-weighted velocity. All age and die after their
// lifetime, or on leaving the container, so a settled fluid keeps none.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let s = particle_index(gid, nwg);
    if s >= foam.capacity {
        return;
    }
    let p = foam_pos[s];
    if p.w <= 0.0 {
        return;
    }
    let x = p.xyz;
    var v = foam_vel[s].xyz;
    let h = params.h;
    let support2 = 4.0 * h * h;
    let c = cell_of(x);
    var count = 0u;
    var v_sum = vec3<f32>(0.0);
    var w_sum = 0.0;
    let rows = neighbour_rows();
    for (var row = 0u; row < rows; row++) {
        let run = neighbour_run(c, row);
        for (var j = run.start; j < run.end; j++) {
            let d = x - sorted_pos[j].xyz;
            let r2 = dot(d, d);
            if r2 < support2 {
                let w = kernel_w(sqrt(r2), h);
                count += 1u;
                v_sum += w * sorted_vel[j].xyz;
                w_sum += w;
            }
        }
    }
    let dt = foam.dt;
    var kind = 1.0;
    if count < foam.spray_below {
        kind = 0.0;
        v += foam.gravity * dt;
    } else if count > foam.bubble_above {
        kind = 2.0;
        v += -foam.buoyancy * foam.gravity * dt + foam.drag * (v_sum / w_sum - v);
    } else {
        v = v_sum / w_sum;
    }
    let moved = x + v * dt;
    var life = p.w - dt;
    if any(moved < params.box_min) || any(moved > params.box_max) {
        life = 0.0;
    }
    foam_pos[s] = vec4<f32>(moved, life);
    foam_vel[s] = vec4<f32>(v, kind);
}
