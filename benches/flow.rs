//! What water that comes and goes costs a sub-step: a dam break of 8 000
//! particles (`setup::dam_break(8_232)`) closed (each particle in its own
//! slot, as before emitters existed), with room to grow (a quarter more
//! slots: what the engine gives a level without emitters, for the pour
//! key) and flowing (an emitter pouring into the tank, a drain in its far
//! corner, its far face open), one 2 ms sub-step at a time, on the GPU path
//! and on the CPU backend, the three cases stepped in turn, with each
//! backend's stage timers averaged over 24 sub-steps each (the emitter
//! offers a layer only every few).
//! `ONDE_BENCH_SIZES` picks the sizes.

use std::time::{Duration, Instant};

mod common;

use common::{sizes, substep};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::Vec3;
use onde_sph::device::{self, Gpu};
use onde_sph::setup::dam_break;
use onde_sph::{Aabb, DFSPH_STAGES, Emitter, Face, Fluid, FluidParams, OpenFaces, Particle, Sim};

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

/// The three cases' fluids stepped in turn, a sub-step each, 24 rounds
/// after 5 (so the machine's drift and the flow's own evolution fall on all
/// three alike): each case's mean ms of a sub-step and of each stage.
fn measure(gpu: &Gpu, fluids: &mut [Fluid]) -> Vec<(f64, Vec<f32>)> {
    // lavapipe compiles a kernel at its first dispatches: not the cost
    for _ in 0..5 {
        fluids.iter_mut().for_each(|f| substep(gpu, f));
    }
    let rounds = 24;
    let mut out = vec![(0.0, vec![0.0f32; DFSPH_STAGES.len()]); fluids.len()];
    for _ in 0..rounds {
        for (f, (wall, stages)) in fluids.iter_mut().zip(out.iter_mut()) {
            let t = Instant::now();
            substep(gpu, f);
            *wall += t.elapsed().as_secs_f64() * 1e3 / rounds as f64;
            // the GPU's timestamps come back a frame or two late: the mean
            // is over 24 sub-steps all the same
            if let Some(ms) = f.stage_timings() {
                stages
                    .iter_mut()
                    .zip(ms)
                    .for_each(|(a, m)| *a += m / rounds as f32);
            }
        }
    }
    out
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
            }
            let cases = [Case::Closed, Case::Room, Case::Flowing];
            let mut fresh: Vec<Fluid> = cases
                .iter()
                .map(|&c| build(&gpu, params, &particles, sim, c))
                .collect();
            for ((ms, stages), (case, f)) in measure(&gpu, &mut fresh)
                .into_iter()
                .zip(cases.iter().zip(&fresh))
            {
                let alive = f.read_population().unwrap().alive;
                rows.push((count, backend, *case, ms, stages, alive));
            }
        }
    }
    group.finish();
    println!(
        "\nadapter: {}; one 2 ms sub-step of a dam break, the three cases in turn, mean of 24",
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
