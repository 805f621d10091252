// sort::count — per-tile histogram of the current 4-bit digit.

var<workgroup> hist: array<atomic<u32>, 16>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    if lid < RADIX {
        atomicStore(&hist[lid], 0u);
    }
    workgroupBarrier();
    let base = wid.x * TILE;
    for (var r = 0u; r < TILE / WG; r++) {
        let i = base + r * WG + lid;
        if i < dims.n {
            atomicAdd(&hist[digit_of(keys_in[i])], 1u);
        }
    }
    workgroupBarrier();
    if lid < RADIX {
        counts[lid * dims.num_tiles + wid.x] = atomicLoad(&hist[lid]);
    }
}
