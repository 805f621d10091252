//! What water that comes and goes costs a sub-step: a dam break of 8 000
//! particles (`setup::dam_break(8_232)`) closed (each particle in its own
//! slot, as before emitters existed), with room to grow (a quarter more
//! slots: what the engine gives a level without emitters, for the pour
//! key) and flowing (an emitter pouring into the tank, a drain in its far
//! corner, its far face open), one 2 ms sub-step at a time, on the GPU path
//! and on the CPU backend, with each backend's stage timers averaged over
//! 12 sub-steps (the emitter offers a layer only every few).
//! `ONDE_BENCH_SIZES` picks the sizes.

use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::Vec3;
use onde_sph::device::{self, Gpu};
use onde_sph::setup::dam_break;
use onde_sph::{Aabb, DFSPH_STAGES, Emitter, Face, Fluid, FluidParams, OpenFaces, Particle, Sim};

fn sizes() -> Vec<usize> {
    std::env::var("ONDE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![8_232])
}

/// One sub-step of 2 ms, submitted and waited for.
fn substep(gpu: &Gpu, fluid: &mut Fluid) {
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    fluid.step(&mut enc, 2e-3);
    gpu.queue.submit([enc.finish()]);
    fluid.fetch_timings();
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
}

#[derive(Clone, Copy, PartialEq)]
enum Case {
    Closed,
    Room,
    Flowing,
}

impl Case {
    fn label(self) -> &'static str {
        match self {
            Case::Closed => "closed",
            Case::Room => "room",
            Case::Flowing => "flowing",
        }
    }
}

fn build(gpu: &Gpu, params: FluidParams, particles: &[Particle], sim: Sim, case: Case) -> Fluid {
    let n = particles.len() as u32;
    let s = params.particle_spacing;
    let params = match case {
        Case::Closed => params,
        Case::Room => FluidParams {
            max_particles: n + n / 4,
            ..params
        },
        Case::Flowing => FluidParams {
            max_particles: n + n / 2,
            open: OpenFaces::new(&[Face::MaxX]),
            ..params
        },
    };
    let mut fluid = Fluid::with_sim(&gpu.device, &gpu.queue, params, particles, sim).unwrap();
    if case == Case::Flowing {
        let c = params.container;
        fluid
            .set_emitters(&[Emitter {
                position: Vec3::new(1.2, 1.0, 0.4),
                direction: Vec3::NEG_Y,
                radius: 3.0 * s,
                speed: 1.5,
                start: 0.0,
                stop: None,
            }])
            .unwrap();
        fluid
            .set_sinks(&[Aabb::new(
                Vec3::new(c.max.x - 0.2, 0.0, 0.0),
                Vec3::new(c.max.x, 0.1, 0.2),
            )])
            .unwrap();
    }
    fluid
}

/// Mean ms of a sub-step over 12 after a first few, and each stage's mean
/// ms over them.
fn measure(gpu: &Gpu, fluid: &mut Fluid) -> (f64, Vec<f32>) {
    // lavapipe compiles a kernel at its first dispatches: not the cost
    for _ in 0..5 {
        substep(gpu, fluid);
    }
    let runs = 12;
    let mut stages = vec![0.0f32; DFSPH_STAGES.len()];
    let mut wall = 0.0;
    for _ in 0..runs {
        let t = Instant::now();
        substep(gpu, fluid);
        wall += t.elapsed().as_secs_f64() * 1e3;
        // the GPU's timestamps come back a frame or two late: the mean is
        // over 12 sub-steps all the same
        if let Some(ms) = fluid.stage_timings() {
            stages
                .iter_mut()
                .zip(ms)
                .for_each(|(a, m)| *a += m / runs as f32);
        }
    }
    (wall / runs as f64, stages)
}

fn bench(c: &mut Criterion) {
    let gpu = device::headless().expect("benchmarks need an adapter");
    let mut group = c.benchmark_group("flow");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut rows = Vec::new();
    for n in sizes() {
        let (params, particles) = dam_break(n);
        let count = particles.len();
        for (sim, backend) in [(Sim::Gpu, "gpu"), (Sim::Cpu, "cpu")] {
            for case in [Case::Closed, Case::Room, Case::Flowing] {
                let mut fluid = build(&gpu, params, &particles, sim, case);
                let label = format!("{backend}/{}", case.label());
                group.bench_with_input(BenchmarkId::new(label, count), &count, |b, _| {
                    b.iter(|| substep(&gpu, &mut fluid))
                });
                let mut fresh = build(&gpu, params, &particles, sim, case);
                let (ms, stages) = measure(&gpu, &mut fresh);
                let alive = fresh.read_population().unwrap().alive;
                rows.push((count, backend, case, ms, stages, alive));
            }
        }
    }
    group.finish();
    println!(
        "\nadapter: {}; one 2 ms sub-step of a dam break, mean of 12",
        gpu.describe()
    );
    println!(
        "| N | backend | case | alive after | ms/sub-step | stages (ms) | emit + hash + sort + ranges | their change against closed, of closed's sub-step |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let grid = |stages: &[f32]| -> f32 {
        ["emit", "hash", "sort", "ranges"]
            .iter()
            .filter_map(|s| DFSPH_STAGES.iter().position(|d| d == s))
            .map(|k| stages.get(k).copied().unwrap_or(0.0))
            .sum()
    };
    let mut closed = (0.0f32, 0.0f32);
    for (n, backend, case, ms, stages, alive) in rows {
        let total: f32 = stages.iter().sum();
        if case == Case::Closed {
            closed = (grid(&stages), total);
        }
        let parts: Vec<String> = DFSPH_STAGES
            .iter()
            .zip(&stages)
            .map(|(s, t)| format!("{s} {t:.2}"))
            .collect();
        println!(
            "| {n} | {backend} | {} | {alive} | {ms:.2} | {} | {:.2} | {:+.1} % |",
            case.label(),
            parts.join(", "),
            grid(&stages),
            100.0 * (grid(&stages) - closed.0) / closed.1.max(1e-6),
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
