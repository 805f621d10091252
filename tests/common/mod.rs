#![allow(dead_code)]
//! Shared by the test binaries: one device per binary, from the same helper
//! users get. No adapter is a failure, never a skip.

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

/// No NaN, nothing outside the container.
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
