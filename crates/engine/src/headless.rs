//! Runs a level's fluid without a window (`onde --headless`): PLY export
//! and JSON-lines statistics. The fluid is built by [`crate::fluid::build`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use onde_sph::export::{Summary, write_ply_file};
use onde_sph::output::OutputPath;
use onde_sph::{Aabb, Face, Fluid, FluidError, Population, SolverStats};

use crate::bodies::{BodyState, BodyWorld};
use crate::fluid::FluidOptions;

/// One line of `--stats`.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameStats {
    pub frame: u32,
    pub time: f64,
    pub summary: Summary,
    pub ms_per_step: f64,
    pub substeps: u32,
    /// DFSPH: what the solves of this frame did (a read-back of the frame
    /// itself: headless runs wait for each frame anyway).
    pub solver: Option<SolverStats>,
    /// Every dynamic body at the end of the frame.
    pub bodies: Vec<BodyState>,
    /// Particles alive, emitted and removed since the start.
    pub population: Population,
}

impl FrameStats {
    /// A JSON object on one line.
    pub fn json(&self) -> String {
        let s = &self.summary;
        format!(
            "{{\"frame\":{},\"time\":{:.6},\"particles\":{},\"mean_density_error\":{:.6e},\"max_density_error\":{:.6e},\"max_speed\":{:.6},\"kinetic_energy\":{:.6e},\"mean_pressure\":{:.3},\"max_pressure\":{:.3},\"emitted\":{},\"removed\":{},\"substeps\":{},{}\"ms_per_step\":{:.3},\"bodies\":[{}]}}",
            self.frame,
            self.time,
            s.count,
            s.mean_density_error,
            s.max_density_error,
            s.max_speed,
            s.kinetic_energy,
            s.mean_pressure,
            s.max_pressure,
            self.population.emitted,
            self.population.removed,
            self.substeps,
            self.solver.map_or(String::new(), |v| {
                let it = v.mean_iterations();
                format!(
                    "\"divergence_iterations\":{:.2},\"density_iterations\":{:.2},\"divergence_error\":{:.3e},\"density_solve_error\":{:.3e},",
                    it[0], it[1], v.max_error[0], v.max_error[1]
                )
            }),
            self.ms_per_step,
            self.bodies
                .iter()
                .map(BodyState::json)
                .collect::<Vec<_>>()
                .join(",")
        )
    }
}

/// What `--headless` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct HeadlessOptions {
    pub frames: u32,
    /// Simulated seconds per frame.
    pub frame_dt: f32,
    pub export_dir: Option<PathBuf>,
    pub export_every: u32,
    pub stats: Option<PathBuf>,
    pub fluid: FluidOptions,
}

/// The closing line of a headless run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunSummary {
    pub frames: u32,
    pub particles: usize,
    pub simulated: f64,
    pub wall: f64,
    pub mean_ms_per_frame: f64,
    pub mean_density_error: f64,
    pub max_density_error: f64,
    pub exported: u32,
    pub substeps: u64,
    /// DFSPH: iterations summed over the run, [divergence, density].
    pub iterations: [u64; 2],
    /// Particles alive at the end, emitted and removed over the run.
    pub population: Population,
}

impl RunSummary {
    /// Adds what a step's solves did (DFSPH; nothing for WCSPH).
    fn add_iterations(&mut self, stats: Option<SolverStats>) {
        if let Some(v) = stats {
            self.iterations[0] += v.iterations[0] as u64;
            self.iterations[1] += v.iterations[1] as u64;
        }
    }
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} frames, {} particles, {:.3} s simulated in {:.2} s wall ({:.1} s wall per simulated s), {:.2} ms/frame, {:.1} sub-steps/frame",
            self.frames,
            self.particles,
            self.simulated,
            self.wall,
            self.wall / self.simulated.max(1e-9),
            self.mean_ms_per_frame,
            self.substeps as f64 / self.frames.max(1) as f64,
        )?;
        if self.iterations != [0, 0] {
            let per = |i: u64| i as f64 / self.substeps.max(1) as f64;
            write!(
                f,
                ", iterations/sub-step divergence {:.2} density {:.2}",
                per(self.iterations[0]),
                per(self.iterations[1])
            )?;
        }
        let p = self.population;
        if p.emitted + p.removed > 0 {
            write!(
                f,
                ", {} particles at the end ({} emitted, {} removed)",
                p.alive, p.emitted, p.removed
            )?;
        }
        write!(
            f,
            ", density error mean {:.3} % max {:.3} %, {} PLY files",
            100.0 * self.mean_density_error,
            100.0 * self.max_density_error,
            self.exported
        )
    }
}

#[derive(Debug, thiserror::Error)]
pub enum HeadlessError {
    #[error("{0}")]
    Fluid(#[from] FluidError),
    #[error("--export-dir {}: {error}", path.display())]
    ExportDir {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("--stats: {error}")]
    Stats {
        path: PathBuf,
        error: std::io::Error,
    },
    /// `error` names the file.
    #[error("writing a PLY file: {error}")]
    Export {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("--export-every must be at least 1")]
    ExportEvery,
    #[error("interrupted at frame {frame}")]
    Interrupted { frame: u32 },
    #[error("the simulation produced a non-finite value at frame {frame}")]
    NotFinite { frame: u32 },
}

/// Checks the export folder can be written, before any work.
fn prepare_dir(dir: &Path) -> Result<(), HeadlessError> {
    let err = |error| HeadlessError::ExportDir {
        path: dir.to_path_buf(),
        error,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(".onde-write-test");
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)
}

/// Checks, before any work, that the run can write what it is asked to:
/// the export folder (made if missing) and the stats file's path, which it
/// returns checked.
pub fn check_outputs(opts: &HeadlessOptions) -> Result<Option<OutputPath>, HeadlessError> {
    if let Some(dir) = &opts.export_dir {
        if opts.export_every == 0 {
            return Err(HeadlessError::ExportEvery);
        }
        prepare_dir(dir)?;
    }
    opts.stats
        .as_ref()
        .map(|path| OutputPath::check(path).map_err(stats_error(path)))
        .transpose()
}

/// `--stats`' error for `path`.
fn stats_error(path: &Path) -> impl Fn(std::io::Error) -> HeadlessError {
    let path = path.to_path_buf();
    move |error| HeadlessError::Stats {
        path: path.clone(),
        error,
    }
}

/// Simulates `frame_dt` seconds: one `step`, or more where the sub-step
/// cap stops a step short (each capped step's statistics are waited for,
/// since they set the next one's time step). Returns the sub-steps taken;
/// the statistics of all but the last step are added to `summary`.
fn step_frame(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    fluid: &mut Fluid,
    world: &mut BodyWorld,
    frame_dt: f32,
    summary: &mut RunSummary,
) -> Result<u32, FluidError> {
    let mut left = frame_dt;
    let mut substeps = 0;
    loop {
        let plan = world.advance(fluid, left)?;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("headless frame"),
        });
        let report = fluid.step_planned(&mut encoder, plan);
        queue.submit([encoder.finish()]);
        fluid.fetch_timings();
        substeps += report.substeps;
        summary.substeps += report.substeps as u64;
        left -= report.simulated;
        // round-off leaves a sliver; a frame never needs a step for it
        if report.substeps == 0 || left <= 1e-4 * frame_dt {
            return Ok(substeps);
        }
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        summary.add_iterations(fluid.solver_stats());
    }
}

/// Runs `fluid` for `opts.frames` frames of `opts.frame_dt` simulated
/// seconds each (a frame takes as many `step`s as the sub-step cap needs);
/// `on_frame` sees every frame. The stats file is written safely
/// ([`onde_sph::output`]): a failed run leaves no partial file.
pub fn run_headless(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    fluid: &mut Fluid,
    world: &mut BodyWorld,
    opts: &HeadlessOptions,
    mut on_frame: impl FnMut(&FrameStats),
) -> Result<RunSummary, HeadlessError> {
    // checked and opened before any work; a regular file appears only
    // when the run completes
    let mut stats = match (check_outputs(opts)?, &opts.stats) {
        (Some(out), Some(path)) => Some(out.create().map_err(stats_error(path))?),
        _ => None,
    };
    let result = (|| {
        let params = *fluid.params();
        let mass = fluid.derived().mass;
        let start = Instant::now();
        let mut summary = RunSummary {
            particles: fluid.len(),
            ..Default::default()
        };
        let mut error_sum = 0.0;
        for frame in 1..=opts.frames {
            if onde_sph::output::interrupted() {
                return Err(HeadlessError::Interrupted { frame });
            }
            let t = Instant::now();
            let substeps = step_frame(device, queue, fluid, world, opts.frame_dt, &mut summary)?;
            // the read-back waits for the frame, so its statistics are in
            let particles = fluid.read_particles()?;
            let solver = fluid.solver_stats();
            let population = fluid.read_population()?;
            summary.population = population;
            summary.add_iterations(solver);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let s = Summary::of(&particles, mass, params.rest_density);
            if !(s.kinetic_energy.is_finite() && s.mean_density_error.is_finite()) {
                return Err(HeadlessError::NotFinite { frame });
            }
            let line = FrameStats {
                frame,
                time: fluid.time(),
                summary: s,
                ms_per_step: ms,
                substeps,
                solver,
                bodies: world.states(),
                population,
            };
            if let (Some(w), Some(path)) = (stats.as_mut(), &opts.stats) {
                writeln!(w, "{}", line.json()).map_err(stats_error(path))?;
            }
            if let Some(dir) = &opts.export_dir
                && frame % opts.export_every == 0
            {
                let path = dir.join(format!("frame_{frame:06}.ply"));
                write_ply_file(&path, &particles, fluid.time())
                    .map_err(|error| HeadlessError::Export { path, error })?;
                summary.exported += 1;
            }
            error_sum += s.mean_density_error;
            summary.max_density_error = summary.max_density_error.max(s.max_density_error);
            on_frame(&line);
        }
        summary.frames = opts.frames;
        summary.simulated = fluid.time();
        summary.wall = start.elapsed().as_secs_f64();
        summary.mean_ms_per_frame = 1e3 * summary.wall / opts.frames.max(1) as f64;
        summary.mean_density_error = error_sum / opts.frames.max(1) as f64;
        Ok(summary)
    })();
    let summary = result?;
    if let (Some(out), Some(path)) = (stats, &opts.stats) {
        out.commit().map_err(stats_error(path))?;
    }
    Ok(summary)
}

/// What a soak run found (`onde --headless --soak`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoakSummary {
    pub level: String,
    pub particles: usize,
    pub substeps: u64,
    pub frames: u32,
    pub simulated: f64,
    pub wall: f64,
    /// Particles with a non-finite position or velocity, most at one check.
    pub nan: usize,
    /// Finite particles outside the container, most at one check.
    pub escaped: usize,
    /// Fewest particles counted finite and inside at one check.
    pub min_count: usize,
    /// Worst mean and max compression seen at a check (fractions of ρ0).
    pub worst_mean_density_error: f64,
    pub worst_max_density_error: f64,
    pub checks: u32,
    /// Dynamic bodies non-finite or outside the container, most at one check.
    pub body_faults: usize,
    /// Whether particles come and go (emitters, sinks, open faces): the
    /// count is then checked against the living count, and for steadiness.
    pub flows: bool,
    /// Living particles not counted finite and inside, most at one check.
    pub uncounted: usize,
    /// The living count at each check.
    pub alive: Vec<u32>,
    /// Emitted and removed since the start, at the last check.
    pub emitted: u32,
    pub removed: u32,
    /// Resident memory (kB) at each check, where the system tells it.
    pub resident_kb: Vec<u64>,
}

/// How far the living count may stray from its mean over a soak's last
/// half (fraction).
pub const STEADY_WITHIN: f64 = 0.10;
/// How much the resident memory may grow over a soak's last half (kB).
pub const MEMORY_GROWTH_KB: u64 = 16 * 1024;

/// This process's resident memory (kB), from `/proc/self/status`.
pub fn resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

impl SoakSummary {
    /// Whether the run stayed sound: nothing non-finite, nothing outside,
    /// every particle counted at every check.
    pub fn sound(&self) -> bool {
        let counted = if self.flows {
            self.uncounted == 0
                && self
                    .steadiness()
                    .is_none_or(|(_, _, off)| off <= STEADY_WITHIN)
        } else {
            self.min_count == self.particles
        };
        self.nan == 0 && self.escaped == 0 && counted && self.body_faults == 0 && self.memory_flat()
    }

    /// The living count over the last half of the checks: (mean, least and
    /// most, the largest share off the mean).
    pub fn steadiness(&self) -> Option<(f64, (u32, u32), f64)> {
        let half = &self.alive[self.alive.len() / 2..];
        if half.is_empty() {
            return None;
        }
        let mean = half.iter().map(|&a| a as f64).sum::<f64>() / half.len() as f64;
        let (lo, hi) = (*half.iter().min()?, *half.iter().max()?);
        let off = ((hi as f64 - mean).max(mean - lo as f64)) / mean.max(1.0);
        Some((mean, (lo, hi), off))
    }

    /// Resident memory at the middle check and the last (kB).
    pub fn memory(&self) -> Option<(u64, u64)> {
        let mid = *self.resident_kb.get(self.resident_kb.len() / 2)?;
        Some((mid, *self.resident_kb.last()?))
    }

    /// Whether the memory grew by at most [`MEMORY_GROWTH_KB`] over the last half.
    pub fn memory_flat(&self) -> bool {
        self.memory()
            .is_none_or(|(mid, end)| end <= mid + MEMORY_GROWTH_KB)
    }
}

impl std::fmt::Display for SoakSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "soak {}: {} particles, {} sub-steps in {} frames, {:.2} s simulated in {:.0} s wall, {} checks: NaN {}, escaped {}, fewest counted {}, bodies lost {}, worst density error mean {:.3} % max {:.2} % — {}",
            crate::level::printable(&self.level),
            self.particles,
            self.substeps,
            self.frames,
            self.simulated,
            self.wall,
            self.checks,
            self.nan,
            self.escaped,
            self.min_count,
            self.body_faults,
            100.0 * self.worst_mean_density_error,
            100.0 * self.worst_max_density_error,
            if self.sound() { "sound" } else { "FAILED" }
        )?;
        if self.flows {
            write!(
                f,
                "; flowing: {} emitted, {} removed, uncounted {}",
                self.emitted, self.removed, self.uncounted
            )?;
            if let Some((mean, (lo, hi), off)) = self.steadiness() {
                write!(
                    f,
                    ", alive over the last half {lo} ..= {hi} about {mean:.0} (±{:.1} %)",
                    100.0 * off
                )?;
            }
        }
        if let Some((mid, end)) = self.memory() {
            write!(
                f,
                "; resident memory {:.1} MB at the middle, {:.1} MB at the end",
                mid as f64 / 1024.0,
                end as f64 / 1024.0
            )?;
        }
        Ok(())
    }
}

/// Runs `fluid` (and the bodies of `world`) in frames of 1/60 s until
/// `substeps` sub-steps have run, reading the particles back every
/// `check_every` frames (and at the end) to count the non-finite, the
/// escaped and the rest, and the compression, and to check the bodies.
/// `on_check` sees the summary so far.
pub fn soak(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    fluid: &mut Fluid,
    world: &mut BodyWorld,
    substeps: u64,
    check_every: u32,
    mut on_check: impl FnMut(&SoakSummary),
) -> Result<SoakSummary, HeadlessError> {
    let params = *fluid.params();
    let (mass, container) = (fluid.derived().mass, params.container);
    // a particle past an open face is removed at the next sub-step: up to
    // a spacing (the speed cap) out is still in the fluid
    let reach = |face: Face| {
        if params.open.contains(face) {
            params.particle_spacing
        } else {
            0.0
        }
    };
    let bounds = Aabb::new(
        container.min - Vec3::new(reach(Face::MinX), reach(Face::MinY), reach(Face::MinZ)),
        container.max + Vec3::new(reach(Face::MaxX), reach(Face::MaxY), reach(Face::MaxZ)),
    );
    let mut s = SoakSummary {
        level: world.scene.name.clone(),
        particles: fluid.len(),
        min_count: fluid.len(),
        flows: fluid.flows(),
        ..Default::default()
    };
    let start = Instant::now();
    let mut run = RunSummary::default();
    while run.substeps < substeps {
        if onde_sph::output::interrupted() {
            return Err(HeadlessError::Interrupted { frame: s.frames });
        }
        step_frame(device, queue, fluid, world, 1.0 / 60.0, &mut run)?;
        s.frames += 1;
        if !s.frames.is_multiple_of(check_every.max(1)) && run.substeps < substeps {
            continue;
        }
        let particles = fluid.read_particles()?;
        let finite: Vec<_> = particles
            .iter()
            .filter(|p| p.position.is_finite() && p.velocity.is_finite())
            .copied()
            .collect();
        let inside = finite
            .iter()
            .filter(|p| bounds.contains(p.position))
            .count();
        s.nan = s.nan.max(particles.len() - finite.len());
        s.escaped = s.escaped.max(finite.len() - inside);
        s.min_count = s.min_count.min(inside);
        let population = fluid.read_population()?;
        s.uncounted = s
            .uncounted
            .max((population.alive as usize).saturating_sub(inside));
        s.alive.push(population.alive);
        (s.emitted, s.removed) = (population.emitted, population.removed);
        s.resident_kb.extend(resident_kb());
        let body_faults = world
            .states()
            .iter()
            .filter(|b| {
                !(b.position.is_finite()
                    && b.velocity.is_finite()
                    && container.contains(b.position))
            })
            .count();
        s.body_faults = s.body_faults.max(body_faults);
        let d = Summary::of(&finite, mass, params.rest_density);
        s.worst_mean_density_error = s.worst_mean_density_error.max(d.mean_density_error);
        s.worst_max_density_error = s.worst_max_density_error.max(d.max_density_error);
        s.checks += 1;
        s.substeps = run.substeps;
        s.simulated = fluid.time();
        s.wall = start.elapsed().as_secs_f64();
        on_check(&s);
    }
    Ok(s)
}
