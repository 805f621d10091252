// Shared by the three radix-sort kernels (sort::count, sort::scan, sort::scatter).
// Reduce-then-scan LSD radix sort, 4-bit digits, key + value, stable.
// No subgroup operations and no inter-workgroup spinning: every workgroup only
// waits on barriers inside itself, so it runs on any adapter.

struct SortParams {
    shift: u32,     // bit offset of the digit sorted by this pass
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// How many pairs this sort takes: in a buffer, not the uniform, so a GPU pass
// can set it (a fluid that flows sorts the slots that may be alive, not its
// capacity) and the count and scatter passes dispatch indirectly from it.
struct SortDims {
    n: u32,         // number of (key, value) pairs
    num_tiles: u32, // ceil(n / TILE)
    groups: vec3<u32>, // at byte 16: (num_tiles, 1, 1), the indirect dispatch
}

const WG: u32 = 256u;
const TILE: u32 = 1024u; // WG * 4 elements per workgroup
const RADIX: u32 = 16u;

@group(0) @binding(0) var<uniform> sp: SortParams;
@group(0) @binding(1) var<storage, read> keys_in: array<u32>;
@group(0) @binding(2) var<storage, read> vals_in: array<u32>;
@group(0) @binding(3) var<storage, read_write> keys_out: array<u32>;
@group(0) @binding(4) var<storage, read_write> vals_out: array<u32>;
// counts[digit * num_tiles + tile]: digit-major so one exclusive scan
// gives every (digit, tile) its first output slot, in stable order.
@group(0) @binding(5) var<storage, read_write> counts: array<u32>;
@group(0) @binding(6) var<storage, read> dims: SortDims;

fn digit_of(key: u32) -> u32 {
    return (key >> sp.shift) & (RADIX - 1u);
}
