//! salva's dam break (tank 1.6 × 0.8 × 0.6 m, a column 0.4 m wide and
//! 0.8 m tall over the full depth) for one simulated second, in frames of
//! 1/60 s, by salva3d 0.11's DFSPH (fixed sub-steps, rayon on every
//! core) and by Onde's DFSPH on the GPU path and on the CPU backend (which
//! `auto`, Onde's default, picks on a software rasterizer), one after the
//! other in this process: wall seconds per simulated second, the
//! ratios, sub-steps per frame, Onde's iterations and compression, and the
//! particles that left the tank. Set-up (and Onde's relaxation of the
//! lattice) is not timed. salva's fluid has the viscosity its own examples
//! use (`ArtificialViscosity::new(1.0, 0.0)`), one layer of boundary
//! particles on the floor and walls (the tank open at the top, as salva's
//! examples are), run twice: a spacing apart (fast, some water leaks
//! through) and a particle radius apart (holds it); kernel radius 4r = 2
//! spacings. The ratios are against the faster. Onde runs its defaults (a
//! closed container). `escaped`: particles through the floor or a wall
//! (salva's splashes over the open top are not counted).
//!
//! `cargo run --release --manifest-path benches/peers/Cargo.toml`;
//! `ONDE_PEERS_SECONDS` (default 1), `ONDE_PEERS_CELLS` (particles across
//! the column, default "14,22": 8 232 and 31 944 particles),
//! `ONDE_PEERS_RUNS` (default "salva,salva-r,gpu,cpu"), `ONDE_PEERS_CFL`
//! (Onde's λ; default its own, 0.4).

use std::time::Instant;

use glam::Vec3;
use nalgebra::Vector3;
use onde_sph::export::Summary;
use onde_sph::setup::salva_dam_break;
use onde_sph::{Fluid, FluidParams, Particle, ParticleState, Sim, SolverStats};
use salva3d::LiquidWorld;
use salva3d::object::interaction_groups::InteractionGroups;
use salva3d::object::{Boundary, Fluid as SalvaFluid};
use salva3d::solver::{ArtificialViscosity, DFSPHSolver};

const FRAME: f32 = 1.0 / 60.0;

/// What one run did over the simulated time.
#[derive(Default)]
struct Run {
    wall: f64,
    simulated: f64,
    frames: u32,
    substeps: u64,
    iterations: [u64; 2],
    /// Onde's mean and max compression, worst frame (salva's is not read).
    compression: Option<(f64, f64)>,
    escaped: usize,
    /// Onde: the fastest particle at the end of any sub-step (m/s).
    v_max: f32,
    /// Onde: milliseconds per stage summed over the run's sub-steps, and
    /// the stages' names.
    stages: Vec<f64>,
    stage_names: &'static [&'static str],
}

impl Run {
    fn frame(&mut self, ps: &[ParticleState], stats: Option<SolverStats>) {
        self.frames += 1;
        // the first frame's densities are those its first sub-step started from
        if self.frames > 1 {
            let s = Summary::of(ps, 0.0, 1000.0);
            let (mean, max) = self.compression.unwrap_or_default();
            self.compression = Some((mean.max(s.mean_density_error), max.max(s.max_density_error)));
        }
        if let Some(s) = stats {
            self.v_max = self.v_max.max(s.max_speed);
            self.iterations[0] += s.iterations[0] as u64;
            self.iterations[1] += s.iterations[1] as u64;
        }
    }

    fn per_second(&self) -> f64 {
        self.wall / self.simulated
    }
}

fn outside(params: &FluidParams, p: Vec3) -> bool {
    !(p.is_finite() && params.container.contains(p))
}

/// Onde's `Fluid` stepped where `sim` says, frame by frame as a game does
/// (on the CPU backend, the renderers' buffers are written each frame).
fn onde(params: FluidParams, particles: &[Particle], seconds: f64, sim: Sim) -> Run {
    let gpu = onde_sph::device::headless().expect("an adapter (mesa-vulkan-drivers without a GPU)");
    let mut fluid = Fluid::with_sim(&gpu.device, &gpu.queue, params, particles, sim).unwrap();
    fluid.relax();
    fluid.read_particles().unwrap();
    let mut run = Run::default();
    let mut last = Vec::new();
    while fluid.time() < seconds {
        let start = Instant::now();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let substeps = fluid.step(&mut encoder, FRAME).substeps;
        run.substeps += substeps as u64;
        gpu.queue.submit([encoder.finish()]);
        fluid.fetch_timings();
        // the frame's work, finished
        let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
        run.wall += start.elapsed().as_secs_f64();
        // the statistics' read-back, not timed (a game does not stall on one)
        last = fluid.read_particles().unwrap();
        run.frame(&last, fluid.solver_stats());
        // GPU: one timed sub-step a frame; CPU: the frame's mean sub-step
        if let Some(ms) = fluid.stage_timings() {
            run.stages.resize(ms.len(), 0.0);
            for (sum, t) in run.stages.iter_mut().zip(ms) {
                *sum += t as f64 * substeps as f64;
            }
        }
    }
    run.simulated = fluid.time();
    run.stage_names = fluid.stages();
    run.escaped = last.iter().filter(|p| outside(&params, p.position)).count();
    run
}

/// One layer of boundary particles `r` apart on the floor and walls of the
/// tank, open at the top as salva's own examples are.
fn tank_boundary(size: Vec3, r: f32) -> Vec<Vector3<f32>> {
    let n = (size / r).round().as_uvec3();
    let mut out = Vec::new();
    let mut face = |axis: usize, at: f32| {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        for i in 0..=n[a] {
            for j in 0..=n[b] {
                let mut p = Vec3::ZERO;
                p[axis] = at;
                p[a] = size[a] * i as f32 / n[a] as f32;
                p[b] = size[b] * j as f32 / n[b] as f32;
                out.push(Vector3::new(p.x, p.y, p.z));
            }
        }
    };
    for axis in 0..3 {
        face(axis, 0.0);
        if axis != 1 {
            face(axis, size[axis]);
        }
    }
    out
}

fn salva(params: FluidParams, particles: &[Particle], seconds: f64, apart: f32) -> Run {
    // salva's particle radius is half the spacing; its kernel radius 2 × 2r
    let r = 0.5 * params.particle_spacing;
    let mut world = LiquidWorld::new(
        DFSPHSolver::<salva3d::kernel::CubicSplineKernel>::new(),
        r,
        2.0,
        1.0,
    );
    let points = particles
        .iter()
        .map(|p| Vector3::new(p.position.x, p.position.y, p.position.z))
        .collect();
    let mut fluid = SalvaFluid::new(points, r, params.rest_density, InteractionGroups::default());
    // as salva's own examples set it (basic3, harness_basic3)
    fluid
        .nonpressure_forces
        .push(Box::new(ArtificialViscosity::new(1.0, 0.0)));
    let handle = world.add_fluid(fluid);
    let size = params.container.size();
    // boundary particles `apart` particle radii apart (salva weighs each by
    // the volume its neighbours leave)
    world.add_boundary(Boundary::new(
        tank_boundary(size, apart * r),
        InteractionGroups::default(),
    ));
    let g = params.gravity;
    let gravity = Vector3::new(g.x, g.y, g.z);
    // salva's CFL rule is off in 0.11 (a step is one sub-step), so it is
    // stepped in fixed sub-steps: λ s / v with λ = 0.4 and v = 5.5 m/s, the
    // dam break's speed at the first impact (8 at 8 232 particles, 13 at
    // 31 944); ONDE_PEERS_SALVA_SUBSTEPS overrides
    let substeps = std::env::var("ONDE_PEERS_SALVA_SUBSTEPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| {
            (FRAME * 5.5 / (0.4 * params.particle_spacing))
                .round()
                .max(1.0) as u32
        });
    let mut run = Run::default();
    let start = Instant::now();
    while run.simulated < seconds {
        for _ in 0..substeps {
            world.step(FRAME / substeps as f32, &gravity);
            run.substeps += world.counters.nsubsteps as u64;
        }
        run.frames += 1;
        run.simulated += FRAME as f64;
    }
    run.wall = start.elapsed().as_secs_f64();
    let fluid = &world.fluids()[handle];
    let (lo, hi) = (params.container.min, params.container.max);
    // through the floor or a wall: the top is open, so splashes over it
    // (still above the tank's footprint) do not count
    run.escaped = fluid
        .positions
        .iter()
        .map(|p| Vec3::new(p.x, p.y, p.z))
        .filter(|&p| {
            let over = p.y > hi.y && p.x >= lo.x && p.x <= hi.x && p.z >= lo.z && p.z <= hi.z;
            outside(&params, p) && !over
        })
        .count();
    run
}

fn row(n: usize, name: &str, run: &Run, salva_wall: f64) {
    let per = |i: u64| i as f64 / run.substeps.max(1) as f64;
    let (iterations, compression) = match run.compression {
        Some((mean, max)) => (
            format!(
                "{:.2} / {:.2}",
                per(run.iterations[0]),
                per(run.iterations[1])
            ),
            format!("{:.3} % / {:.2} %", 100.0 * mean, 100.0 * max),
        ),
        None => ("—".into(), "—".into()),
    };
    let v_max = if run.v_max > 0.0 {
        format!("{:.2}", run.v_max)
    } else {
        "—".into()
    };
    println!(
        "| {n} | {name} | {:.1} | {:.2} | {:.1} | {iterations} | {compression} | {v_max} | {} |",
        run.per_second(),
        run.wall / salva_wall,
        run.substeps as f64 / run.frames.max(1) as f64,
        run.escaped
    );
}

/// Whether `ONDE_PEERS_RUNS` (a comma list of salva, salva-r, gpu, cpu;
/// default all) asks for run `name`.
fn wanted(name: &str) -> bool {
    std::env::var("ONDE_PEERS_RUNS").map_or(true, |v| v.split(',').any(|r| r.trim() == name))
}

fn main() {
    let seconds: f64 = std::env::var("ONDE_PEERS_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1.0);
    let cells: Vec<u32> = std::env::var("ONDE_PEERS_CELLS")
        .unwrap_or_else(|_| "14,22".into())
        .split(',')
        .filter_map(|c| c.trim().parse().ok())
        .collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let adapter = onde_sph::device::headless().expect("an adapter");
    let auto = Sim::Auto.resolve(&adapter.device.adapter_info());
    println!(
        "salva's dam break, {seconds} s simulated in frames of 1/60 s, {threads} threads, on {} (auto: {auto})",
        adapter.describe()
    );
    drop(adapter);
    println!(
        "| particles | run | wall s / simulated s | wall / salva's | sub-steps / frame | iterations / sub-step (div / density) | compression, worst frame (mean / max) | fastest (m/s) | escaped |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut stages_after = Vec::new();
    for c in cells {
        let (mut params, particles) = salva_dam_break(c);
        // ONDE_PEERS_CFL sets Onde's Courant number λ (to choose it by
        // measurement)
        if let Some(cfl) = std::env::var("ONDE_PEERS_CFL")
            .ok()
            .and_then(|v| v.parse().ok())
        {
            params.cfl = cfl;
        }
        let n = particles.len();
        // the boundary a spacing apart (fast, but it leaks) and a radius
        // apart (holds the water, costs about twice as much)
        let peer = if wanted("salva") {
            let peer = salva(params, &particles, seconds, 2.0);
            let name = "salva3d 0.11 DFSPH (CPU), boundary 2r apart";
            row(n, name, &peer, peer.wall);
            peer
        } else {
            Run {
                wall: f64::NAN,
                ..Run::default()
            }
        };
        if wanted("salva-r") {
            let dense = salva(params, &particles, seconds, 1.0);
            let name = "salva3d 0.11 DFSPH (CPU), boundary r apart";
            row(n, name, &dense, peer.wall);
        }
        for sim in [Sim::Gpu, Sim::Cpu].into_iter().filter(|s| wanted(s.name())) {
            let name = if sim == auto {
                format!("Onde {sim} (the default here: auto)")
            } else {
                format!("Onde {sim}")
            };
            let run = onde(params, &particles, seconds, sim);
            row(n, &name, &run, peer.wall);
            stages_after.push((n, name, run));
        }
    }
    // where Onde's time goes: wall ms per sub-step and stage (CPU), or one
    // timed sub-step a frame (GPU timestamps)
    for (n, name, run) in stages_after {
        let per = run.substeps.max(1) as f64;
        let parts: Vec<String> = run
            .stage_names
            .iter()
            .zip(&run.stages)
            .map(|(s, ms)| format!("{s} {:.2}", ms / per))
            .collect();
        if !parts.is_empty() {
            println!("{n} {name}, ms per sub-step: {}", parts.join(", "));
        }
    }
}
