//! Onde's SPH core: an incompressible (DFSPH) or weakly compressible
//! (WCSPH) fluid simulated in WGSL compute shaders on wgpu, with a plain Rust twin ([`cpu::CpuFluid`]) that runs the
//! same step from the same parameters and checks every GPU stage in tests.
//!
//! One step, for each sub-step: hash → sort → ranges → reorder → density →
//! forces → integrate (see `ARCHITECTURE.md`).

#![warn(missing_docs)]

/// A module of the crate's insides: public with the `internals` feature
/// (Onde's own tests and benchmarks compare the GPU's passes with the
/// twin's through them), crate-private otherwise.
macro_rules! internal {
    (mod $name:ident;) => {
        #[cfg(feature = "internals")]
        #[doc(hidden)]
        pub mod $name;
        #[cfg(not(feature = "internals"))]
        #[allow(dead_code, unused_imports)]
        pub(crate) mod $name;
    };
}

pub mod bodies;
mod contract;
pub mod cpu;
pub mod device;
mod dfsph;
mod error;
pub mod export;
mod flow;
mod fluid;
pub mod foam;
internal! { mod gpu_types; }
internal! { mod kernel; }
mod layout;
pub mod output;
mod params;
mod particle;
mod plan;
mod readback;
mod relaxation;
pub mod setup;
internal! { mod shaders; }
pub mod solver_stats;
internal! { mod sort; }
mod sim;
mod stage;
mod validate;

pub use bodies::{BodyForces, BodyImpulse};
pub use contract::{minimum_limits, optional_features, required_features, required_limits};
pub use error::FluidError;
pub use flow::{
    EMIT_CLEARANCE, Emitter, FRAME_POINTS, Face, MAX_EMIT_POINTS, MAX_SINKS, OpenFaces, Population,
    check_flow,
};
pub use fluid::{DebugState, Fluid};
pub use foam::{DiffuseKind, DiffuseParticle, FoamSettings};
pub use params::{
    Aabb, CELL_REACH, DerivedParams, FluidParams, MAX_CELLS, MAX_ITERATIONS, MAX_SUBSTEPS,
    SURFACE_TENSION_CALIBRATION, Solver, capillary_dt, max_surface_tension, substeps,
};
pub use particle::{Collider, ColliderShape, MAX_COLLIDERS, Particle, ParticleState, Pointer};
pub use plan::{StepPlan, StepReport};
pub use readback::read_buffer;
pub use relaxation::{RELAX_SUBSTEPS_DFSPH, RELAX_SUBSTEPS_WCSPH, WCSPH_COAST};
pub use sim::{Sim, is_software};
pub use solver_stats::SolverStats;
pub use stage::{DFSPH_STAGES, STAGES, Stage};
pub use validate::{max_particles, max_particles_for};
