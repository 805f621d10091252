// sph::body_sum — adds each body's sph::body_forces partials to its impulse
// for the frame (cleared when the frame starts), one workgroup per body, in
// a fixed order so a run repeats exactly.

const BODY_GROUPS: u32 = 32u;

@group(0) @binding(17) var<storage, read_write> body_partials: array<vec4<f32>>;
// per body: impulse (N s), angular impulse (N m s), summed over the frame's sub-steps
@group(0) @binding(18) var<storage, read_write> body_impulses: array<vec4<f32>>;

var<workgroup> impulse_sums: array<vec3<f32>, 32>;
var<workgroup> angular_sums: array<vec3<f32>, 32>;

@compute @workgroup_size(32)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let b = wid.x;
    let slot = 2u * (b * BODY_GROUPS + lid);
    impulse_sums[lid] = body_partials[slot].xyz;
    angular_sums[lid] = body_partials[slot + 1u].xyz;
    for (var s = 16u; s > 0u; s >>= 1u) {
        workgroupBarrier();
        if lid < s {
            impulse_sums[lid] += impulse_sums[lid + s];
            angular_sums[lid] += angular_sums[lid + s];
        }
    }
    if lid == 0u {
        body_impulses[2u * b] += vec4<f32>(impulse_sums[0], 0.0);
        body_impulses[2u * b + 1u] += vec4<f32>(angular_sums[0], 0.0);
    }
}
