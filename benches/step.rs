//! One full simulation step (hash, sort, ranges, reorder, density, forces,
//! integrate) of a dam break, on the GPU path and on the CPU twin, at
//! several sizes. `ONDE_BENCH_SIZES=16384,65536` picks the sizes.

use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use onde_sph::Fluid;
use onde_sph::cpu::CpuFluid;
use onde_sph::device::{self, Gpu};
use onde_sph::setup::dam_break;

fn sizes() -> Vec<usize> {
    std::env::var("ONDE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![16_384, 65_536, 262_144])
}

fn gpu_step(gpu: &Gpu, fluid: &mut Fluid) {
    let dt = fluid.derived().max_dt;
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    fluid.step(&mut enc, dt);
    gpu.queue.submit([enc.finish()]);
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
}

fn mean_ms(runs: u32, mut f: impl FnMut()) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..runs {
        f();
    }
    t.elapsed().as_secs_f64() * 1e3 / runs as f64
}

fn bench(c: &mut Criterion) {
    let gpu = device::headless().expect("benchmarks need an adapter");
    let adapter = gpu.describe();
    let mut group = c.benchmark_group("step");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut table = Vec::new();
    let mut stages = Vec::new();
    for n in sizes() {
        let (params, particles) = dam_break(n);
        let count = particles.len();
        let mut fluid = Fluid::new(&gpu.device, &gpu.queue, params, &particles).unwrap();
        let mut twin = CpuFluid::new(params, &particles).unwrap();
        let dt = twin.derived().max_dt;
        group.bench_with_input(BenchmarkId::new("gpu", count), &count, |b, _| {
            b.iter(|| gpu_step(&gpu, &mut fluid))
        });
        group.bench_with_input(BenchmarkId::new("cpu", count), &count, |b, _| {
            b.iter(|| twin.step(dt))
        });
        let g = mean_ms(5, || gpu_step(&gpu, &mut fluid));
        let c = mean_ms(5, || {
            twin.step(dt);
        });
        // per-stage GPU time of one sub-step, where the adapter has timestamps
        for _ in 0..3 {
            gpu_step(&gpu, &mut fluid);
            fluid.fetch_timings();
            gpu.device
                .poll(wgpu::PollType::wait_indefinitely())
                .unwrap();
        }
        if let Some(ms) = fluid.stage_timings() {
            let parts: Vec<String> = onde_sph::STAGES
                .iter()
                .zip(ms)
                .map(|(s, t)| format!("{s} {t:.2}"))
                .collect();
            stages.push(format!("N = {count}: {} (ms)", parts.join(", ")));
        }
        table.push((count, g, c));
    }
    group.finish();
    println!("\nadapter: {adapter}; one sub-step of a dam break, mean of 5");
    println!(
        "| N | GPU ms/step | GPU ns/particle-step | CPU twin ms/step | CPU ns/particle-step | CPU/GPU |"
    );
    println!("|---|---|---|---|---|---|");
    for (n, g, c) in table {
        println!(
            "| {n} | {g:.2} | {:.1} | {c:.2} | {:.1} | {:.2} |",
            g * 1e6 / n as f64,
            c * 1e6 / n as f64,
            c / g
        );
    }
    for line in stages {
        println!("stages, {line}");
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
