//! What surface tension costs a sub-step: a dam break of 8 000 particles
//! (`setup::dam_break(8_232)`) with σ = 0 and with water's σ = 0.0728 N/m and adhesion 0.3,
//! one sub-step at a time from the same start, on the GPU path and on the
//! CPU backend, with each backend's stage timers (GPU timestamps where the
//! adapter has them; the CPU backend's wall clock). `ONDE_BENCH_SIZES`
//! picks the sizes.

use std::time::{Duration, Instant};

mod common;

use common::{sizes, substep};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use onde_sph::device::{self, Gpu};
use onde_sph::setup::dam_break;
use onde_sph::{DFSPH_STAGES, Fluid, FluidParams, Particle, Sim};

fn with_tension(params: FluidParams, on: bool) -> FluidParams {
    FluidParams {
        surface_tension: if on { 0.0728 } else { 0.0 },
        adhesion: if on { 0.3 } else { 0.0 },
        ..params
    }
}

/// Mean ms of a sub-step over `runs` after a first, and the stages' ms of
/// the last timed one.
fn measure(gpu: &Gpu, params: FluidParams, particles: &[Particle], sim: Sim) -> (f64, Vec<f32>) {
    let mut fluid = Fluid::with_sim(&gpu.device, &gpu.queue, params, particles, sim).unwrap();
    // lavapipe compiles a kernel at its first dispatches: not the cost
    for _ in 0..5 {
        substep(gpu, &mut fluid);
    }
    let runs = 10;
    let t = Instant::now();
    for _ in 0..runs {
        substep(gpu, &mut fluid);
    }
    let ms = t.elapsed().as_secs_f64() * 1e3 / runs as f64;
    // the timestamps of a recorded frame come back a frame or two late
    for _ in 0..3 {
        substep(gpu, &mut fluid);
    }
    (ms, fluid.stage_timings().unwrap_or_default())
}

fn bench(c: &mut Criterion) {
    let gpu = device::headless().expect("benchmarks need an adapter");
    let mut group = c.benchmark_group("surface_tension");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut rows = Vec::new();
    for n in sizes() {
        let (params, particles) = dam_break(n);
        let count = particles.len();
        for (sim, backend) in [(Sim::Gpu, "gpu"), (Sim::Cpu, "cpu")] {
            for on in [false, true] {
                let p = with_tension(params, on);
                let label = format!("{backend}/{}", if on { "sigma" } else { "off" });
                let mut fluid =
                    Fluid::with_sim(&gpu.device, &gpu.queue, p, &particles, sim).unwrap();
                group.bench_with_input(BenchmarkId::new(label, count), &count, |b, _| {
                    b.iter(|| substep(&gpu, &mut fluid))
                });
                let (ms, stages) = measure(&gpu, p, &particles, sim);
                rows.push((count, backend, on, ms, stages));
            }
        }
    }
    group.finish();
    println!(
        "\nadapter: {}; one 2 ms sub-step of a dam break, mean of 10",
        gpu.describe()
    );
    println!(
        "| N | backend | σ (N/m), adhesion | ms/sub-step | stages (ms) | surface tension | over the other stages | wall vs off |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut off = 0.0;
    for (n, backend, on, ms, stages) in rows {
        if !on {
            off = ms;
        }
        let parts: Vec<String> = DFSPH_STAGES
            .iter()
            .zip(&stages)
            .map(|(s, t)| format!("{s} {t:.2}"))
            .collect();
        let st = DFSPH_STAGES
            .iter()
            .position(|s| *s == "surface_tension")
            .and_then(|k| stages.get(k))
            .copied()
            .unwrap_or(0.0);
        let rest: f32 = stages.iter().sum::<f32>() - st;
        println!(
            "| {n} | {backend} | {} | {ms:.2} | {} | {st:.2} | {:+.1} % | {:+.1} % |",
            if on { "0.0728, 0.3" } else { "0, 0" },
            parts.join(", "),
            100.0 * st / rest.max(1e-6),
            100.0 * (ms / off - 1.0)
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
