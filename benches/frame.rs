//! A whole frame of each shipped level, as the window runs it: the fluid's
//! frame (its sub-steps for 1/60 s, within the window's sub-step budget),
//! the bodies, and the render offscreen at 1280 × 720 (the scene, the water
//! surface's prepasses and composite, foam), submitted and waited for; the
//! image is read back once, at the end. `ONDE_BENCH_LEVELS=pool,harbour`
//! picks levels, `ONDE_BENCH_SIZE=640x360` the size. The per-pass GPU times
//! (timestamp queries) are printed after each level.

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use onde_engine::fluid::hook::SphHook;
use onde_engine::offscreen::{OFFSCREEN_FORMAT, Offscreen};
use onde_engine::{Game, Renderer, available_levels, load_level, resolve_level};
use onde_sph::device;
use onde_water::PREPASSES;

fn levels() -> Vec<String> {
    std::env::var("ONDE_BENCH_LEVELS")
        .ok()
        .map(|s| s.split(',').map(|v| v.trim().to_string()).collect())
        .unwrap_or_else(|| {
            available_levels()
                .into_iter()
                .map(|(name, _)| name)
                .collect()
        })
}

fn size() -> (u32, u32) {
    std::env::var("ONDE_BENCH_SIZE")
        .ok()
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or((1280, 720))
}

fn bench(c: &mut Criterion) {
    let gpu = device::headless().expect("benchmarks need an adapter");
    eprintln!("adapter: {}", gpu.describe());
    let size = size();
    let mut group = c.benchmark_group("frame");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(8));
    for name in levels() {
        let path = resolve_level(&name).expect("a shipped level");
        let level = load_level(&path).expect("a valid level");
        let mut game = Game::new(level, path, Box::new(SphHook::default()));
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT);
        game.attach(&gpu.device, &gpu.queue, &mut renderer);
        let target = Offscreen::new(&gpu.device, size);
        let mut one_frame = |read: bool| {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            game.update(
                &gpu.device,
                &gpu.queue,
                &mut encoder,
                &renderer,
                size,
                1.0 / 60.0,
            );
            game.render(&mut renderer, &mut encoder, &target.view, size);
            if read {
                target.copy_out(&mut encoder);
            }
            gpu.queue.submit([encoder.finish()]);
            renderer.fetch_timing();
            game.end_frame();
            gpu.device
                .poll(wgpu::PollType::wait_indefinitely())
                .unwrap();
        };
        let label = format!("{name} {}x{}", size.0, size.1);
        group.bench_with_input(BenchmarkId::new("level", &label), &label, |b, _| {
            b.iter(|| one_frame(false))
        });
        one_frame(true);
        target.read(&gpu.device).expect("the frame reads back");
        let hook = game
            .hook
            .as_any()
            .and_then(|h| h.downcast_ref::<SphHook>())
            .expect("the fluid's hook");
        let t = &hook.times;
        let mut parts = vec![format!(
            "{} sub-steps, main pass {:?} ms",
            t.report.substeps, t.render_gpu_ms
        )];
        if let Some(ms) = &t.surface_gpu_ms {
            for (p, v) in PREPASSES.iter().zip(ms) {
                parts.push(format!("{p} {v:.2} ms"));
            }
        }
        parts.push(format!("composite {:?} ms", t.see_through_gpu_ms));
        eprintln!("{label}: {}", parts.join(", "));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
