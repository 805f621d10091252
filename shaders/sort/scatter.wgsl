// sort::scatter — writes each pair to its sorted slot for the current digit.
// The tile is read in 4 rounds of 256; within a round, a thread's rank among
// equal digits comes from a workgroup scan of one-hot counters packed four
// digits per u32 (8 bits each: an exclusive rank is at most 255, so it never
// carries; the inclusive total may, which is why totals use excl + own).

var<workgroup> scan: array<vec4<u32>, 256>;
var<workgroup> digit_base: array<u32, 16>;
var<workgroup> round_total: array<u32, 16>;

fn field(packed: vec4<u32>, d: u32) -> u32 {
    return (packed[d >> 2u] >> ((d & 3u) * 8u)) & 0xffu;
}

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    if lid < RADIX {
        digit_base[lid] = counts[lid * sp.num_tiles + wid.x];
    }
    let base = wid.x * TILE;
    for (var r = 0u; r < TILE / WG; r++) {
        let i = base + r * WG + lid;
        let valid = i < sp.n;
        var key = 0u;
        var val = 0u;
        var d = 0u;
        var own = vec4<u32>(0u);
        if valid {
            key = keys_in[i];
            val = vals_in[i];
            d = digit_of(key);
            own[d >> 2u] = 1u << ((d & 3u) * 8u);
        }
        scan[lid] = own;
        workgroupBarrier();
        for (var off = 1u; off < WG; off <<= 1u) {
            var v = scan[lid];
            if lid >= off {
                v += scan[lid - off];
            }
            workgroupBarrier();
            scan[lid] = v;
            workgroupBarrier();
        }
        let excl = scan[lid] - own;
        if valid {
            let dst = digit_base[d] + field(excl, d);
            keys_out[dst] = key;
            vals_out[dst] = val;
        }
        if lid == WG - 1u {
            for (var k = 0u; k < RADIX; k++) {
                round_total[k] = field(excl, k) + field(own, k);
            }
        }
        workgroupBarrier();
        if lid < RADIX {
            digit_base[lid] += round_total[lid];
        }
        workgroupBarrier();
    }
}
