// dfsph::emit — the emitters' points of this sub-step (the same schedule on
// both backends, crates/sph/src/flow.rs) become particles where they are
// free: inside the container, half a spacing clear of every solid, and no
// particle closer than EMIT_CLEARANCE spacings, looked up in the last
// sub-step's grid (a fluid that flows keeps its particles in that grid's
// sorted order, and none moved a spacing since). One workgroup, so the kept
// points take the slots after the living in the points' own order, as the
// twin (cpu::emit) places them. Runs before sph::hash, which counts them in.

// crates/sph/src/flow.rs EMIT_CLEARANCE
const EMIT_CLEARANCE: f32 = 0.9;

// Pairs per point: position (w unused), velocity.
@group(1) @binding(16) var<storage, read> candidates: array<vec4<f32>>;

var<workgroup> kept: array<u32, 256>;

fn is_free(p: vec3<f32>) -> bool {
    if any(p < params.box_min) || any(p > params.box_max) {
        return false;
    }
    let num_colliders = steer.num_colliders;
    for (var k = 0u; k < num_colliders; k++) {
        let col = colliders[k];
        if !collider_far(col, p) && collider_surface(col, p).dist < 0.5 * params.spacing {
            return false;
        }
    }
    let clear = EMIT_CLEARANCE * params.spacing;
    let c = cell_of(p);
    let rows = neighbour_rows();
    for (var row = 0u; row < rows; row++) {
        let run = neighbour_run(c, row);
        for (var j = run.start; j < run.end; j++) {
            let d = positions[j].xyz - p;
            if dot(d, d) < clear * clear {
                return false;
            }
        }
    }
    return true;
}

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32) {
    let nc = num_cells();
    let base = cell_start[nc];
    let room = params.num_particles - min(base, params.num_particles);
    let count = steer.emit_count;
    var placed = 0u;
    for (var start = 0u; start < count; start += 256u) {
        let k = start + lid;
        var ok = 0u;
        var p = vec3<f32>(0.0);
        var v = vec3<f32>(0.0);
        if k < count {
            p = candidates[2u * (params.emit_first + k)].xyz;
            v = candidates[2u * (params.emit_first + k) + 1u].xyz;
            ok = select(0u, 1u, is_free(p));
        }
        kept[lid] = ok;
        // inclusive scan of the kept flags (Hillis–Steele)
        for (var off = 1u; off < 256u; off <<= 1u) {
            workgroupBarrier();
            var add = 0u;
            if lid >= off {
                add = kept[lid - off];
            }
            workgroupBarrier();
            kept[lid] += add;
        }
        workgroupBarrier();
        let rank = placed + kept[lid] - ok;
        if ok == 1u && rank < room {
            let slot = base + rank;
            positions[slot] = vec4<f32>(p, params.rest_density);
            velocities[slot] = vec4<f32>(v, 0.0);
            ext_forces[slot] = vec4<f32>(0.0);
            warm[slot] = vec4<f32>(0.0);
        }
        placed += kept[255];
        workgroupBarrier();
    }
    if lid == 0u {
        cell_start[nc + 1u] = min(placed, room);
    }
}
