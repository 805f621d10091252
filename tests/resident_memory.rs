//! A long run allocates nothing frame after frame: the process's resident
//! memory stays flat. Its own test binary, so no other test's allocations
//! are counted. Found on Mesa 22's lavapipe (issue 11): a kernel with a
//! branch that read only uniforms was compiled again at every bind, and
//! DFSPH grew about 6 MB a frame (and ran 40-60 % slower) in any container
//! that did not start at the origin, so the harbour and the pool leaked.

#![cfg(target_os = "linux")]

mod common;

use common::{frame, gpu};
use glam::Vec3;
use onde_sph::setup::fill_box;
use onde_sph::{Aabb, Fluid, FluidParams};

/// VmRSS of this process, in bytes.
fn resident_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kb * 1024
}

#[test]
fn resident_memory_stays_flat_in_an_offset_container() {
    // the trial that found it: a tank 1.0 x 0.6 x 0.6 m starting at
    // (-0.5, 0, -0.3), half full at spacing 0.04 (2 625 particles)
    let container = Aabb::new(Vec3::new(-0.5, 0.0, -0.3), Vec3::new(0.5, 0.6, 0.3));
    let params = FluidParams {
        particle_spacing: 0.04,
        viscosity: 0.4,
        container,
        ..FluidParams::default()
    };
    let block = Aabb::new(container.min, Vec3::new(0.5, 0.3, 0.3));
    let particles = fill_box(block, params.particle_spacing);
    let g = gpu();
    let mut fluid = Fluid::new(&g.device, &g.queue, params, &particles).unwrap();
    // the first frames compile the pipelines and fill the allocators' pools
    for _ in 0..10 {
        frame(&mut fluid, 1.0 / 60.0);
    }
    let before = resident_bytes();
    let frames = 40;
    for _ in 0..frames {
        frame(&mut fluid, 1.0 / 60.0);
    }
    let grown = resident_bytes().saturating_sub(before) as f64 / 1e6;
    eprintln!("resident memory grew {grown:.1} MB in {frames} frames");
    // the leak grew 6 MB a frame (240 MB here); an allocator's pools may
    // still settle by a few MB, no more
    assert!(
        grown < 24.0,
        "resident memory grew {grown:.1} MB in {frames} frames"
    );
}
