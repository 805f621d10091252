// dfsph::sort_args — how many slots this sub-step's grid takes, for a fluid
// that flows: the last sort's living count plus what dfsph::emit has just
// added. Every slot past them is dead, so sph::hash, the sort, sph::ranges'
// search and sph::reorder stop there instead of at the capacity (sorting the
// capacity cost a flowing dam break 3.3 ms of 74, BENCHMARKS.md 2026-12-23).
// Writes cell_start's fifth tail word, the hash and reorder passes' indirect
// dispatch (args[12..15]) and the sort's SortDims at byte 256 of args (twin:
// sort::dims_words).

const SORT_TILE: u32 = 1024u;
const SORT_DIMS: u32 = 64u; // SORT_DIMS_AT / 4

@compute @workgroup_size(1)
fn main() {
    let nc = num_cells();
    let slots = cell_start[nc] + cell_start[nc + 1u];
    cell_start[nc + 4u] = slots;
    set_dispatch(12u, groups_for(slots));
    let tiles = (slots + SORT_TILE - 1u) / SORT_TILE;
    args[SORT_DIMS] = slots;
    args[SORT_DIMS + 1u] = tiles;
    args[SORT_DIMS + 4u] = tiles;
    args[SORT_DIMS + 5u] = 1u;
    args[SORT_DIMS + 6u] = 1u;
}
