// dfsph::dispatch_args — the particle passes' indirect dispatch for this
// sub-step: one thread a living particle (sph::ranges has just counted
// them). A thread past the living still costs lavapipe nearly a living
// one's time on its way to the bound (the passes at 25 % more slots than
// particles ran 25 % longer, BENCHMARKS.md 2026-12-23 eighth session).

@compute @workgroup_size(1)
fn main() {
    set_dispatch(8u, groups_for(alive()));
}
