#![allow(dead_code)]
//! Shared by the test binaries: one device per binary, from the same helper
//! users get. No adapter is a failure, never a skip.

pub mod bodies;
pub mod wcsph;

use std::sync::OnceLock;

use glam::Vec3;
use onde_sph::device::{self, Gpu};
use onde_sph::{FluidParams, Particle, ParticleState};

pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        let gpu = device::headless().unwrap_or_else(|e| panic!("tests need an adapter: {e}"));
        eprintln!("adapter: {}", gpu.describe());
        gpu
    })
}

/// Held for a whole test by the suites whose GPU work is long: on OpenGL a
/// submission holds the adapter's context while it runs, and another test
/// thread waiting on it more than wgpu's 6 s panics.
pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// One frame of `dt`, submitted, its statistics fetched and waited for, so
/// the next frame's time step is chosen from this one's speed.
pub fn frame(fluid: &mut onde_sph::Fluid, dt: f32) -> onde_sph::StepReport {
    let g = gpu();
    let mut enc = g.device.create_command_encoder(&Default::default());
    let report = fluid.step(&mut enc, dt);
    g.queue.submit([enc.finish()]);
    fluid.fetch_timings();
    g.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    report
}

/// Least-squares line through `(x, y)` samples: (slope, value at x = 0).
pub fn fit_line(samples: &[(f32, f32)]) -> (f32, f32) {
    let n = samples.len() as f32;
    let (mx, my) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let slope = samples
        .iter()
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f32>()
        / samples
            .iter()
            .map(|(x, _)| (x - mx) * (x - mx))
            .sum::<f32>();
    (slope, my - slope * mx)
}

/// Small deterministic generator (xorshift), so failures reproduce.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u32(&mut self) -> u32 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        (x >> 16) as u32
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32
    }
}

/// Moves each particle by up to ±pos/2 per axis and adds up to ±vel/2.
pub fn jitter(particles: &mut [Particle], rng: &mut Rng, pos: f32, vel: f32) {
    for p in particles {
        let r = Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
        p.position += r * pos;
        let r = Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
        p.velocity += r * vel;
    }
}

/// No NaN, nothing outside the container, and not blown up: the box's
/// clamp keeps a fluid that exploded inside the container, pinned against
/// its faces, where a healthy one is held about s/2 off by the walls'
/// pressure. At most 10 % may touch a face (a splash against a wall does
/// briefly; an explosion puts most of the fluid there).
pub fn assert_sane(params: &FluidParams, ps: &[ParticleState]) {
    for (i, p) in ps.iter().enumerate() {
        assert!(
            p.position.is_finite() && p.velocity.is_finite(),
            "particle {i} is NaN: {p:?}"
        );
        assert!(
            params.container.contains(p.position),
            "particle {i} escaped: {p:?}"
        );
    }
    let eps = 1e-4 * params.particle_spacing;
    let (lo, hi) = (params.container.min, params.container.max);
    let pinned = ps
        .iter()
        .filter(|p| (p.position - lo).min_element() < eps || (hi - p.position).min_element() < eps)
        .count();
    assert!(
        pinned * 10 <= ps.len(),
        "{pinned} of {} particles are pinned against the container: the fluid blew up",
        ps.len()
    );
}

/// Every GPU vector (xyz of a `vec4`) within `rel` times the largest of the
/// CPU twin's: one scale for the whole field. Returns that scale.
pub fn assert_field_matches(what: &str, gpu: &[[f32; 4]], cpu: &[Vec3], rel: f32) -> f32 {
    assert_eq!(gpu.len(), cpu.len(), "{what}: lengths");
    let scale = cpu.iter().map(|v| v.length()).fold(0.0, f32::max);
    for (i, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        let g = Vec3::new(g[0], g[1], g[2]);
        assert!(
            (g - *c).length() <= rel * scale,
            "{what} {i}: GPU {g} vs CPU {c} (scale {scale})"
        );
    }
    scale
}

/// Every GPU vector within `rel` of the CPU twin's own length, plus
/// `floor` times the field's largest (for vectors that nearly cancel): a
/// `rel` error in any one particle's value fails, however small it is
/// beside the largest.
pub fn assert_each_matches(what: &str, gpu: &[[f32; 4]], cpu: &[Vec3], rel: f32, floor: f32) {
    assert_eq!(gpu.len(), cpu.len(), "{what}: lengths");
    let scale = cpu.iter().map(|v| v.length()).fold(0.0, f32::max);
    let mut checked = 0;
    for (i, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        let g = Vec3::new(g[0], g[1], g[2]);
        let bound = rel * c.length() + floor * scale;
        assert!(
            (g - *c).length() <= bound,
            "{what} {i}: GPU {g} vs CPU {c} (bound {bound}, scale {scale})"
        );
        checked += (c.length() > 10.0 * floor / rel * scale) as usize;
    }
    // the relative bound must be what binds for most particles
    assert!(
        checked * 2 > cpu.len(),
        "{what}: only {checked} of {} particles were held to the relative bound",
        cpu.len()
    );
}

/// No NaN and nothing outside `level`'s container, naming the level (past
/// an open face, at most a spacing: a particle that crossed one in the last
/// sub-step leaves at the next).
pub fn assert_level_sane(level: &onde_engine::Level, ps: &[ParticleState]) {
    use onde_sph::Face;
    let s = level.fluid.particle_spacing;
    let out = |f: Face| {
        if level.container.open.contains(f) {
            s
        } else {
            0.0
        }
    };
    let mut c = level.container;
    c.min -= Vec3::new(out(Face::MinX), out(Face::MinY), out(Face::MinZ));
    c.max += Vec3::new(out(Face::MaxX), out(Face::MaxY), out(Face::MaxZ));
    for (i, p) in ps.iter().enumerate() {
        assert!(
            p.position.is_finite() && p.velocity.is_finite(),
            "{}: particle {i} NaN",
            level.name
        );
        assert!(
            p.position.cmpge(c.min).all() && p.position.cmple(c.max).all(),
            "{}: particle {i} escaped to {}",
            level.name,
            p.position
        );
    }
}
