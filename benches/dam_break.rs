//! salva3d's dam break (tank 1.6 × 0.8 × 0.6 m, column 0.4 × 0.8 m over the
//! full depth) at 8 232 and 31 944 particles, DFSPH and WCSPH, GPU path and
//! CPU twin: wall seconds per simulated second, sub-steps per frame,
//! iterations per sub-step, mean and max compression. A plain harness, not
//! criterion: one run is seconds long and its figures are what we record.
//!
//! `cargo bench --bench dam_break`; `ONDE_BENCH_SECONDS` (default 0.25) sets
//! the simulated time, `ONDE_BENCH_CELLS` (default "14,22") the sizes,
//! `ONDE_BENCH_CPU=0` skips the CPU twin,
//! `ONDE_BENCH_SOLVERS=dfsph` picks the solvers, `ONDE_BENCH_CFL` sets
//! DFSPH's λ. The GPU path's time per
//! stage (timestamp queries, where the adapter has them) goes to stderr. The lattice is relaxed first, as
//! a level's is (`Fluid::relax`), outside the timing.

use std::time::Instant;

use onde_sph::cpu::CpuFluid;
use onde_sph::export::Summary;
use onde_sph::setup::salva_dam_break;
use onde_sph::{Fluid, FluidParams, ParticleState, Solver, SolverStats};

#[derive(Default)]
struct Row {
    wall: f64,
    simulated: f64,
    frames: u32,
    substeps: u64,
    iterations: [u64; 2],
    mean: f64,
    max: f64,
    /// GPU time per stage (ms), summed over the timed sub-steps.
    stages: Vec<f64>,
    timed: u32,
}

impl Row {
    /// One frame's particles and solver statistics; the first frame's
    /// densities are those its first sub-step started from and are not
    /// sampled.
    fn frame(&mut self, ps: &[ParticleState], stats: Option<SolverStats>) {
        self.frames += 1;
        if self.frames > 1 {
            let s = Summary::of(ps, 0.0, 1000.0);
            self.mean = self.mean.max(s.mean_density_error);
            self.max = self.max.max(s.max_density_error);
        }
        if let Some(s) = stats {
            self.iterations[0] += s.iterations[0] as u64;
            self.iterations[1] += s.iterations[1] as u64;
        }
    }
    fn print(&self, n: usize, solver: &str, path: &str) {
        let per = |i: u64| i as f64 / self.substeps.max(1) as f64;
        println!(
            "| {n} | {solver} | {path} | {:.1} | {:.1} | {:.2} / {:.2} | {:.3} % | {:.2} % |",
            self.wall / self.simulated,
            self.substeps as f64 / self.frames as f64,
            per(self.iterations[0]),
            per(self.iterations[1]),
            100.0 * self.mean,
            100.0 * self.max
        );
    }
}

fn gpu_run(params: FluidParams, particles: &[onde_sph::Particle], seconds: f64) -> Row {
    let gpu = onde_sph::device::headless().expect("an adapter");
    let mut fluid = Fluid::new(&gpu.device, &gpu.queue, params, particles).unwrap();
    // as a level starts: the lattice relaxed first, not timed (salva3d's
    // set-up is not timed either)
    fluid.relax();
    fluid.read_particles().unwrap();
    let mut row = Row::default();
    let start = Instant::now();
    while fluid.time() < seconds {
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        row.substeps += fluid.step(&mut enc, 1.0 / 60.0).substeps as u64;
        gpu.queue.submit([enc.finish()]);
        fluid.fetch_timings();
        // waits for the frame (and maps its statistics)
        let ps = fluid.read_particles().unwrap();
        row.frame(&ps, fluid.solver_stats());
        if let Some(t) = fluid.stage_timings() {
            row.stages.resize(t.len(), 0.0);
            for (sum, ms) in row.stages.iter_mut().zip(t) {
                *sum += ms as f64;
            }
            row.timed += 1;
        }
    }
    row.wall = start.elapsed().as_secs_f64();
    row.simulated = fluid.time();
    if row.timed > 0 {
        let per: Vec<String> = fluid
            .stages()
            .iter()
            .zip(&row.stages)
            .map(|(name, sum)| format!("{name} {:.2}", sum / row.timed as f64))
            .collect();
        eprintln!("  GPU ms per timed sub-step: {}", per.join(", "));
    }
    row
}

fn cpu_run(params: FluidParams, particles: &[onde_sph::Particle], seconds: f64) -> Row {
    let mut fluid = CpuFluid::new(params, particles).unwrap();
    fluid.relax();
    let mut row = Row::default();
    let start = Instant::now();
    while fluid.time() < seconds {
        row.substeps += fluid.step(1.0 / 60.0) as u64;
        row.frame(&fluid.particles(), fluid.solver_stats());
    }
    row.wall = start.elapsed().as_secs_f64();
    row.simulated = fluid.time();
    row
}

fn main() {
    let seconds: f64 = std::env::var("ONDE_BENCH_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.25);
    let cells: Vec<u32> = std::env::var("ONDE_BENCH_CELLS")
        .unwrap_or_else(|_| "14,22".into())
        .split(',')
        .filter_map(|c| c.trim().parse().ok())
        .collect();
    let cpu = std::env::var("ONDE_BENCH_CPU").map_or(true, |v| v != "0");
    // `ONDE_BENCH_SOLVERS=dfsph` runs one solver only
    let solvers: Vec<Solver> = [Solver::Dfsph, Solver::Wcsph]
        .into_iter()
        .filter(|s| {
            std::env::var("ONDE_BENCH_SOLVERS").map_or(true, |v| {
                v.to_lowercase().contains(&format!("{s:?}").to_lowercase())
            })
        })
        .collect();
    println!("salva3d dam break, {seconds} s simulated, frames of 1/60 s");
    println!(
        "| particles | solver | path | wall s / simulated s | sub-steps / frame | iterations / sub-step (div / density) | mean compression (worst frame) | max compression |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for c in cells {
        for &solver in &solvers {
            let (mut params, particles) = salva_dam_break(c);
            params.solver = solver;
            if let Some(cfl) = std::env::var("ONDE_BENCH_CFL")
                .ok()
                .and_then(|v| v.parse().ok())
            {
                params.cfl = cfl;
            }
            let name = format!("{solver:?}");
            gpu_run(params, &particles, seconds).print(particles.len(), &name, "GPU");
            if cpu {
                cpu_run(params, &particles, seconds).print(particles.len(), &name, "CPU twin");
            }
        }
    }
}
