#![allow(dead_code)]
//! Shared by the test binaries: one device per binary, from the same helper
//! users get. No adapter is a failure, never a skip.

use std::sync::OnceLock;

use onde_sph::device::{self, Gpu};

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
