// sort::scatter — writes each pair to its sorted slot for the current digit.
// Each thread owns 4 consecutive pairs of the tile. A thread's rank among
// equal digits is (equal digits in earlier threads) + (equal digits earlier
// in its own four): the first term comes from one workgroup scan of per-thread
// digit counts, packed two 16-bit counters per u32 (16 digits = 8 u32 = two
// vec4), which cannot carry since a tile holds 1024 pairs.

const PER_THREAD: u32 = 4u;

var<workgroup> scan_lo: array<vec4<u32>, 256>; // digits 0..7
var<workgroup> scan_hi: array<vec4<u32>, 256>; // digits 8..15
var<workgroup> digit_base: array<u32, 16>;

fn one_hot(d: u32) -> array<vec4<u32>, 2> {
    var v = array<vec4<u32>, 2>(vec4<u32>(0u), vec4<u32>(0u));
    let word = d >> 1u;           // 0..7
    v[word >> 2u][word & 3u] = 1u << ((d & 1u) * 16u);
    return v;
}

fn count_of(lo: vec4<u32>, hi: vec4<u32>, d: u32) -> u32 {
    let word = d >> 1u;
    var w: u32;
    if word < 4u {
        w = lo[word];
    } else {
        w = hi[word - 4u];
    }
    return (w >> ((d & 1u) * 16u)) & 0xffffu;
}

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    if lid < RADIX {
        digit_base[lid] = counts[lid * dims.num_tiles + wid.x];
    }
    let first = wid.x * TILE + lid * PER_THREAD;
    var keys: array<u32, 4>;
    var vals: array<u32, 4>;
    var local_rank: array<u32, 4>;
    var lo = vec4<u32>(0u);
    var hi = vec4<u32>(0u);
    for (var e = 0u; e < PER_THREAD; e++) {
        let i = first + e;
        if i < dims.n {
            keys[e] = keys_in[i];
            vals[e] = vals_in[i];
            let d = digit_of(keys[e]);
            local_rank[e] = count_of(lo, hi, d);
            let h = one_hot(d);
            lo += h[0];
            hi += h[1];
        }
    }
    let own_lo = lo;
    let own_hi = hi;
    scan_lo[lid] = lo;
    scan_hi[lid] = hi;
    workgroupBarrier();
    for (var off = 1u; off < WG; off <<= 1u) {
        var a = scan_lo[lid];
        var b = scan_hi[lid];
        if lid >= off {
            a += scan_lo[lid - off];
            b += scan_hi[lid - off];
        }
        workgroupBarrier();
        scan_lo[lid] = a;
        scan_hi[lid] = b;
        workgroupBarrier();
    }
    let excl_lo = scan_lo[lid] - own_lo;
    let excl_hi = scan_hi[lid] - own_hi;
    for (var e = 0u; e < PER_THREAD; e++) {
        let i = first + e;
        if i < dims.n {
            let d = digit_of(keys[e]);
            let dst = digit_base[d] + count_of(excl_lo, excl_hi, d) + local_rank[e];
            keys_out[dst] = keys[e];
            vals_out[dst] = vals[e];
        }
    }
}
