// sort::scan — exclusive prefix sum of counts, in place, by one workgroup.
// Each thread sums a contiguous run, the 256 run sums are scanned in
// workgroup memory, then each thread rewrites its run.

var<workgroup> sums: array<u32, 256>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32) {
    let m = RADIX * dims.num_tiles;
    let per = (m + WG - 1u) / WG;
    let begin = min(lid * per, m);
    let end = min(begin + per, m);
    var s = 0u;
    for (var i = begin; i < end; i++) {
        s += counts[i];
    }
    sums[lid] = s;
    workgroupBarrier();
    for (var off = 1u; off < WG; off <<= 1u) {
        var v = sums[lid];
        if lid >= off {
            v += sums[lid - off];
        }
        workgroupBarrier();
        sums[lid] = v;
        workgroupBarrier();
    }
    var run = sums[lid] - s; // inclusive minus own = exclusive
    for (var i = begin; i < end; i++) {
        let c = counts[i];
        counts[i] = run;
        run += c;
    }
}
