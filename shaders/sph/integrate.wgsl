// sph::integrate — semi-implicit Euler, the pointer and external forces, then
// the hard constraints: the container box and the solid colliders, with
// restitution on the normal velocity and friction on the tangential one.
// Results go back to the particle's own slot, so its identity never changes.

fn collide(v: vec3<f32>, n: vec3<f32>, wall_velocity: vec3<f32>) -> vec3<f32> {
    let rel = v - wall_velocity;
    let vn = dot(rel, n);
    if vn >= 0.0 {
        return v; // already leaving the surface
    }
    let tangential = rel - vn * n;
    return wall_velocity + (1.0 - params.friction) * tangential - params.restitution * vn * n;
}

fn pointer_accel(p: vec3<f32>) -> vec3<f32> {
    if params.pointer_strength == 0.0 {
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

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = particle_index(gid, nwg);
    if i >= params.num_particles {
        return;
    }
    let id = order[i];
    let dt = params.dt;
    var p = sorted_pos[i].xyz;
    var a = sorted_accel[i].xyz + ext_forces[id].xyz / params.mass + pointer_accel(p);
    var v = sorted_vel[i].xyz + a * dt;
    let speed = length(v);
    if speed > params.max_speed {
        v *= params.max_speed / speed; // keeps every sub-step inside the CFL bound
    }
    p += v * dt;

    for (var c = 0u; c < params.num_colliders; c++) {
        let col = colliders[c];
        let s = collider_surface(col, p);
        if s.dist < 0.0 {
            p -= s.dist * s.normal;
            v = collide(v, s.normal, col.velocity);
        }
    }
    // the container last: whatever the colliders did, nothing leaves the box
    for (var k = 0; k < 3; k++) {
        if p[k] < params.box_min[k] {
            p[k] = params.box_min[k];
            var n = vec3<f32>(0.0);
            n[k] = 1.0;
            v = collide(v, n, vec3<f32>(0.0));
        }
        if p[k] > params.box_max[k] {
            p[k] = params.box_max[k];
            var n = vec3<f32>(0.0);
            n[k] = -1.0;
            v = collide(v, n, vec3<f32>(0.0));
        }
    }
    let state = sorted_state[i];
    positions[id] = vec4<f32>(p, state.x);
    velocities[id] = vec4<f32>(v, state.y);
}
