//! Calm water, the common case in a game: a resting tank (a block 0.4 ×
//! 0.5 × 0.4 m at spacing 0.02, 10 000 particles, in a 0.4 × 0.6 × 0.4 m
//! container) for 4 simulated seconds from its relaxed lattice. Prints,
//! over the last second: density iterations per sub-step (the cost of calm
//! water), divergence iterations, sub-steps per frame, wall seconds per
//! simulated second, the fastest particle, and the bulk's pressure
//! gradient against ρ0 g (a
//! kernel support from every wall and the surface, pressures averaged over
//! the last 40 frames).
//!
//! `cargo bench --bench resting_tank`; `ONDE_BENCH_SIM` (default
//! "auto,gpu") the backends, `ONDE_BENCH_SECONDS` (default 4).

use std::time::Instant;

use glam::Vec3;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, Fluid, FluidParams, Sim};

const FRAME: f32 = 1.0 / 60.0;

fn main() {
    let seconds: f64 = std::env::var("ONDE_BENCH_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(4.0);
    let sims: Vec<Sim> = std::env::var("ONDE_BENCH_SIM")
        .unwrap_or_else(|_| "auto,gpu".into())
        .split(',')
        .filter_map(|s| s.parse().ok())
        .collect();
    let gpu = onde_sph::device::headless().expect("an adapter");
    let s = 0.02;
    let size = Vec3::new(0.4, 0.5, 0.4);
    let params = FluidParams {
        particle_spacing: s,
        container: Aabb::new(Vec3::ZERO, Vec3::new(size.x, 0.6, size.z)),
        ..FluidParams::default()
    };
    let particles = fill_box(Aabb::new(Vec3::ZERO, size + 1e-4 * s), s);
    println!(
        "resting tank, {} particles, {seconds} s, on {}",
        particles.len(),
        gpu.describe()
    );
    println!(
        "| backend | density iterations / sub-step (last s) | divergence | sub-steps / frame | wall s / simulated s | bulk dp/dy vs ρ0 g | fastest (m/s) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for sim in sims {
        let mut fluid = Fluid::with_sim(&gpu.device, &gpu.queue, params, &particles, sim).unwrap();
        fluid.relax();
        let d = *fluid.derived();
        let (mut wall, mut substeps, mut iterations) = (0.0, 0u64, [0u64; 2]);
        let mut v_max = 0.0f32;
        let mut mean_p = vec![0.0f32; particles.len()];
        let averaged = 40;
        let mut frames = 0u32;
        let total = (seconds / FRAME as f64).round() as u32;
        while frames < total {
            let start = Instant::now();
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            let report = fluid.step(&mut encoder, FRAME);
            gpu.queue.submit([encoder.finish()]);
            fluid.fetch_timings();
            let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
            frames += 1;
            // the last second
            if frames as f64 * FRAME as f64 > seconds - 1.0 {
                wall += start.elapsed().as_secs_f64();
                substeps += report.substeps as u64;
                if let Some(st) = fluid.solver_stats() {
                    v_max = v_max.max(st.max_speed);
                    iterations[0] += st.iterations[0] as u64;
                    iterations[1] += st.iterations[1] as u64;
                }
            }
            if frames + averaged > total {
                let ps = fluid.read_particles().unwrap();
                for (m, p) in mean_p.iter_mut().zip(&ps) {
                    *m += p.pressure / averaged as f32;
                }
            }
        }
        let ps = fluid.read_particles().unwrap();
        let height = ps.len() as f32 * d.mass / (1000.0 * size.x * size.z);
        let reach = 2.0 * d.h;
        let bulk: Vec<(f32, f32)> = ps
            .iter()
            .zip(&mean_p)
            .filter(|(p, _)| {
                let q = p.position;
                q.y > reach
                    && q.y < height - reach
                    && q.x.min(q.z) > reach
                    && q.x.max(q.z) < size.x - reach
            })
            .map(|(p, &mp)| (p.position.y, mp))
            .collect();
        let slope = slope(&bulk);
        let expected = 1000.0 * 9.81;
        let per = substeps.max(1) as f64;
        println!(
            "| {} ({sim}) | {:.2} | {:.2} | {:.1} | {:.2} | {:+.2} % | {v_max:.3} |",
            fluid.sim(),
            iterations[1] as f64 / per,
            iterations[0] as f64 / per,
            per / 60.0,
            wall,
            100.0 * (-slope - expected) / expected
        );
    }
}

/// Least-squares slope of `(x, y)`.
fn slope(samples: &[(f32, f32)]) -> f32 {
    let n = samples.len() as f64;
    let (mx, my) = samples.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + *x as f64 / n, b + *y as f64 / n)
    });
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (x, y) in samples {
        sxy += (*x as f64 - mx) * (*y as f64 - my);
        sxx += (*x as f64 - mx).powi(2);
    }
    (sxy / sxx) as f32
}
