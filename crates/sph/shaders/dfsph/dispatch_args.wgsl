// dfsph::dispatch_args — the particle passes' indirect dispatch for this
// sub-step: one thread a living particle (sph::ranges has just counted
// them). A thread past the living still costs lavapipe nearly a living
// one's time on its way to the bound (the passes at 25 % more slots than
// particles ran 25 % longer, BENCHMARKS.md 2026-12-23 eighth session).

@group(2) @binding(0) var<storage, read_write> args: array<u32>;

@compute @workgroup_size(1)
fn main() {
    let groups = max((alive() + WG - 1u) / WG, 1u);
    let x = min(groups, 65535u);
    args[8u] = x;
    args[9u] = (groups + x - 1u) / x;
    args[10u] = 1u;
}
