//! What the sub-step benchmarks share: the sizes asked for, and one
//! sub-step submitted and waited for.

use onde_sph::Fluid;
use onde_sph::device::Gpu;

/// `ONDE_BENCH_SIZES` (comma-separated particle counts), or 8 232.
pub fn sizes() -> Vec<usize> {
    std::env::var("ONDE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![8_232])
}

/// One sub-step of 2 ms, submitted and waited for.
pub fn substep(gpu: &Gpu, fluid: &mut Fluid) {
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    fluid.step(&mut enc, 2e-3);
    gpu.queue.submit([enc.finish()]);
    fluid.fetch_timings();
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
}
