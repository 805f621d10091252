//! Runs a level's fluid without a window (`onde --headless`): PLY export
//! and JSON-lines statistics. The fluid is built by [`crate::fluid::build`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use onde_sph::export::{Summary, write_ply_file};
use onde_sph::{Fluid, FluidError, SolverStats};

use crate::fluid::SizeOptions;

/// One line of `--stats`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameStats {
    pub frame: u32,
    pub time: f64,
    pub summary: Summary,
    pub ms_per_step: f64,
    pub substeps: u32,
    /// DFSPH: what the solves of this frame did (a read-back of the frame
    /// itself: headless runs wait for each frame anyway).
    pub solver: Option<SolverStats>,
}

impl FrameStats {
    /// A JSON object on one line.
    pub fn json(&self) -> String {
        let s = &self.summary;
        format!(
            "{{\"frame\":{},\"time\":{:.6},\"particles\":{},\"mean_density_error\":{:.6e},\"max_density_error\":{:.6e},\"max_speed\":{:.6},\"kinetic_energy\":{:.6e},\"mean_pressure\":{:.3},\"max_pressure\":{:.3},\"substeps\":{},{}\"ms_per_step\":{:.3}}}",
            self.frame,
            self.time,
            s.count,
            s.mean_density_error,
            s.max_density_error,
            s.max_speed,
            s.kinetic_energy,
            s.mean_pressure,
            s.max_pressure,
            self.substeps,
            self.solver.map_or(String::new(), |v| {
                let it = v.mean_iterations();
                format!(
                    "\"divergence_iterations\":{:.2},\"density_iterations\":{:.2},\"divergence_error\":{:.3e},\"density_solve_error\":{:.3e},",
                    it[0], it[1], v.max_error[0], v.max_error[1]
                )
            }),
            self.ms_per_step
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
    pub size: SizeOptions,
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
    #[error("export folder {path}: {source}")]
    ExportDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("stats file {path}: {source}")]
    Stats {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("writing {path}: {source}")]
    Export {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("--export-every must be at least 1")]
    ExportEvery,
    #[error("the simulation produced a non-finite value at frame {frame}")]
    NotFinite { frame: u32 },
}

/// Checks the export folder can be written, before any work.
fn prepare_dir(dir: &Path) -> Result<(), HeadlessError> {
    let err = |source| HeadlessError::ExportDir {
        path: dir.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(".onde-write-test");
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)
}

/// Runs `fluid` for `opts.frames` frames; `on_frame` sees every frame.
/// The stats file is written under a temporary name and renamed at the
/// end, so a failed run leaves no partial file.
pub fn run_headless(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    fluid: &mut Fluid,
    opts: &HeadlessOptions,
    mut on_frame: impl FnMut(&FrameStats),
) -> Result<RunSummary, HeadlessError> {
    if let Some(dir) = &opts.export_dir {
        if opts.export_every == 0 {
            return Err(HeadlessError::ExportEvery);
        }
        prepare_dir(dir)?;
    }
    let stats_tmp = opts.stats.as_ref().map(|p| p.with_extension("jsonl.part"));
    let mut stats = match (&opts.stats, &stats_tmp) {
        (Some(path), Some(tmp)) => Some(std::io::BufWriter::new(
            std::fs::File::create(tmp).map_err(|source| HeadlessError::Stats {
                path: path.clone(),
                source,
            })?,
        )),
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
            let t = Instant::now();
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("headless frame"),
            });
            let report = fluid.step(&mut encoder, opts.frame_dt);
            queue.submit([encoder.finish()]);
            fluid.fetch_timings();
            // the read-back waits for the frame, so its statistics are in
            let particles = fluid.read_particles()?;
            let solver = fluid.solver_stats();
            summary.substeps += report.substeps as u64;
            if let Some(v) = solver {
                summary.iterations[0] += v.iterations[0] as u64;
                summary.iterations[1] += v.iterations[1] as u64;
            }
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
                substeps: report.substeps,
                solver,
            };
            if let (Some(w), Some(path)) = (stats.as_mut(), &opts.stats) {
                writeln!(w, "{}", line.json()).map_err(|source| HeadlessError::Stats {
                    path: path.clone(),
                    source,
                })?;
            }
            if let Some(dir) = &opts.export_dir
                && frame % opts.export_every == 0
            {
                let path = dir.join(format!("frame_{frame:06}.ply"));
                write_ply_file(&path, &particles, fluid.time())
                    .map_err(|source| HeadlessError::Export { path, source })?;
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
    match (result, stats, &opts.stats, &stats_tmp) {
        (Ok(summary), Some(mut w), Some(path), Some(tmp)) => {
            w.flush()
                .and_then(|_| std::fs::rename(tmp, path))
                .map_err(|source| HeadlessError::Stats {
                    path: path.clone(),
                    source,
                })?;
            Ok(summary)
        }
        (result, _, _, tmp) => {
            if result.is_err()
                && let Some(tmp) = tmp
            {
                let _ = std::fs::remove_file(tmp);
            }
            result
        }
    }
}
