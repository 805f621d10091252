//! Onde's SPH core: a weakly compressible fluid simulated in WGSL compute
//! shaders on wgpu, with a plain Rust twin ([`cpu::CpuFluid`]) that runs the
//! same step from the same parameters and checks every GPU stage in tests.
//!
//! One step, for each sub-step: hash → sort → ranges → reorder → density →
//! forces → integrate (see `ARCHITECTURE.md`).

pub mod cpu;
pub mod device;
mod error;
pub mod export;
mod fluid;
pub mod gpu_types;
pub mod kernel;
mod params;
mod particle;
pub mod setup;
pub mod shaders;
pub mod sort;
pub mod timing;

pub use error::FluidError;
pub use fluid::{DebugState, Fluid, STAGES, StepReport, max_particles, read_buffer};
pub use params::{Aabb, DerivedParams, FluidParams, MAX_CELLS, MAX_SUBSTEPS, substeps};
pub use particle::{Collider, ColliderShape, MAX_COLLIDERS, Particle, ParticleState, Pointer};
