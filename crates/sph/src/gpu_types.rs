//! `#[repr(C)]` mirrors of the WGSL structs; `tests/shaders.rs` checks them
//! against naga's layout of the shaders.
//!
//! Not part of Onde's API: public only with the `internals` feature, which
//! Onde's own tests and benchmarks turn on (the GPU-against-twin
//! comparisons); free to change.

#![allow(missing_docs)]

use bytemuck::{Pod, Zeroable};

use crate::{Collider, ColliderShape, DerivedParams, FluidParams, Pointer};

/// Neighbours a particle's list holds (DFSPH); a rest lattice has 32 within
/// 2h = 2 spacings, 3 % compression adds 1.
pub const MAX_NEIGHBOURS: u32 = 64;
/// Share of the previous sub-step's pressure the density solve starts from
/// (where the particle is at rest density or above). Measured on salva's dam
/// break at 8 232 particles: 0 needs 8–11 density iterations a sub-step, 0.5
/// needs 2–4, and 1.0 keeps re-applying the pressure of impacts that have
/// ended, so the fluid gains energy (12 m/s before the wall impact, against
/// 4 m/s free fall).
pub const WARM_DENSITY: f32 = 0.5;
/// Share of the previous sub-step's pressure the divergence solve starts from.
pub const WARM_DIVERGENCE: f32 = 0.5;

/// `SimParams` in `shaders/sph/common.wgsl`: one per sub-step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct SimParams {
    pub box_min: [f32; 3],
    pub cell_size: f32,
    pub box_max: [f32; 3],
    pub h: f32,
    pub gravity: [f32; 3],
    pub dt: f32,
    pub grid_dims: [u32; 3],
    pub num_particles: u32,
    pub mass: f32,
    pub rest_density: f32,
    pub stiffness: f32,
    pub viscosity: f32,
    pub restitution: f32,
    pub friction: f32,
    pub max_speed: f32,
    pub num_colliders: u32,
    pub pointer_origin: [f32; 3],
    pub pointer_radius: f32,
    pub pointer_dir: [f32; 3],
    pub pointer_strength: f32,
    pub substep_alpha: f32,
    pub spacing: f32,
    pub min_iterations: u32,
    pub max_neighbours: u32,
    pub density_tolerance: f32,
    pub divergence_tolerance: f32,
    pub warm_density: f32,
    pub warm_divergence: f32,
    pub max_iterations: u32,
    pub max_iterations_density: u32,
    /// 1: walls combine as a union (DFSPH), 0: as a sum (WCSPH).
    pub wall_union: u32,
    /// Coupled colliders (dynamic bodies), the first `num_bodies` of the list.
    pub num_bodies: u32,
    /// DFSPH: [`DerivedParams::alpha_denom_floor`].
    pub alpha_denom_floor: f32,
    /// Akinci's γ ([`DerivedParams::cohesion`]), 0: no surface tension.
    pub cohesion: f32,
    /// Akinci's β ([`DerivedParams::adhesion`]), 0: no adhesion.
    pub adhesion: f32,
    /// Sinks, in the colliders' array after the `num_colliders` solids.
    pub num_sinks: u32,
    /// The container's planes as walls: an open face lies far outside.
    pub wall_min: [f32; 3],
    /// First of this sub-step's emitter points in the candidate buffer.
    pub emit_first: u32,
    pub wall_max: [f32; 3],
    /// This sub-step's emitter points (0: no `sph::emit`).
    pub emit_count: u32,
    /// 1: the fluid flows (emitters, sinks, open faces or room to grow):
    /// dead and unused slots take key `num_cells` and integrate writes each
    /// particle back to its sorted slot, so the alive come first.
    pub compact: u32,
    pub _pad: [u32; 3],
}

impl SimParams {
    /// Whether the sub-step has surface tension or adhesion to run
    /// (`dfsph::normals` and `dfsph::surface_tension`, or their twins).
    pub fn surface_forces(&self) -> bool {
        self.cohesion > 0.0 || self.adhesion > 0.0
    }

    pub fn new(
        p: &FluidParams,
        d: &DerivedParams,
        num_particles: u32,
        num_colliders: u32,
        num_bodies: u32,
        pointer: Option<Pointer>,
    ) -> Self {
        let pointer = pointer.unwrap_or(Pointer {
            origin: glam::Vec3::ZERO,
            direction: glam::Vec3::Z,
            radius: 0.0,
            strength: 0.0,
        });
        let (wall_min, wall_max) = p.open.wall_box(&p.container);
        Self {
            box_min: p.container.min.to_array(),
            cell_size: d.cell_size,
            box_max: p.container.max.to_array(),
            h: d.h,
            gravity: p.gravity.to_array(),
            dt: 0.0,
            grid_dims: d.grid_dims.to_array(),
            num_particles,
            mass: d.mass,
            rest_density: p.rest_density,
            stiffness: p.stiffness,
            viscosity: p.viscosity,
            restitution: p.restitution,
            friction: p.friction,
            max_speed: d.max_speed,
            num_colliders,
            pointer_origin: pointer.origin.to_array(),
            pointer_radius: pointer.radius,
            pointer_dir: pointer.direction.normalize_or_zero().to_array(),
            pointer_strength: pointer.strength,
            substep_alpha: 1.0,
            spacing: p.particle_spacing,
            min_iterations: p.min_iterations,
            max_neighbours: MAX_NEIGHBOURS,
            density_tolerance: p.density_tolerance,
            divergence_tolerance: p.divergence_tolerance,
            warm_density: WARM_DENSITY,
            warm_divergence: WARM_DIVERGENCE,
            max_iterations: p.max_iterations,
            max_iterations_density: p.max_iterations,
            wall_union: (p.solver == crate::Solver::Dfsph) as u32,
            num_bodies,
            alpha_denom_floor: d.alpha_denom_floor,
            cohesion: d.cohesion,
            adhesion: d.adhesion,
            num_sinks: 0,
            wall_min: wall_min.to_array(),
            emit_first: 0,
            wall_max: wall_max.to_array(),
            emit_count: 0,
            compact: 0,
            _pad: [0; 3],
        }
    }
}

/// `Collider` in `shaders/sph/common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GpuCollider {
    pub center: [f32; 3],
    pub kind: u32,
    pub half_extents: [f32; 3],
    pub _pad0: u32,
    pub rotation: [f32; 4],
    pub prev_center: [f32; 3],
    pub _pad1: u32,
    pub velocity: [f32; 3],
    pub _pad2: u32,
    pub angular_velocity: [f32; 3],
    pub _pad3: u32,
}

impl From<&Collider> for GpuCollider {
    fn from(c: &Collider) -> Self {
        let (kind, half_extents) = match c.shape {
            ColliderShape::Box { half_extents } => (0, half_extents.to_array()),
            ColliderShape::Sphere { radius } => (1, [radius, 0.0, 0.0]),
        };
        Self {
            center: c.center.to_array(),
            kind,
            half_extents,
            _pad0: 0,
            rotation: c.rotation.normalize().to_array(),
            prev_center: c.prev_center.to_array(),
            _pad1: 0,
            velocity: c.velocity.to_array(),
            _pad2: 0,
            angular_velocity: c.angular_velocity.to_array(),
            _pad3: 0,
        }
    }
}

impl GpuCollider {
    /// A sink box, kind 2 (only `sph::hash` reads these, after the solids).
    pub fn sink(b: &crate::Aabb) -> Self {
        let c = (b.min + b.max) * 0.5;
        Self {
            center: c.to_array(),
            kind: 2,
            half_extents: ((b.max - b.min) * 0.5).to_array(),
            _pad0: 0,
            rotation: [0.0, 0.0, 0.0, 1.0],
            prev_center: c.to_array(),
            _pad1: 0,
            velocity: [0.0; 3],
            _pad2: 0,
            angular_velocity: [0.0; 3],
            _pad3: 0,
        }
    }
}

/// `SortParams` in `shaders/sort/common.wgsl`: one per radix pass (the
/// length is in the sort's `dims`, which a GPU pass may write).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct SortParams {
    pub shift: u32,
    pub _pad: [u32; 3],
}

/// `FrameStats` in `shaders/dfsph/common.wgsl`: cleared at each step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq, Default)]
pub struct GpuFrameStats {
    /// Bits of the largest speed (m/s) at the end of a sub-step.
    pub vmax: u32,
    pub substeps: u32,
    pub iterations: [u32; 2],
    pub max_iterations: [u32; 2],
    pub max_error: [f32; 2],
}

/// `SolverCtl` in `shaders/dfsph/common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq, Default)]
pub struct GpuSolverCtl {
    pub iterations: u32,
    pub done: u32,
    pub error: f32,
    pub _pad: u32,
}

/// The fixed head of `Solver` in `shaders/dfsph/common.wgsl`; the
/// per-workgroup error partials follow it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq, Default)]
pub struct GpuSolverHead {
    pub frame: GpuFrameStats,
    pub ctl: [GpuSolverCtl; 2],
    /// The population at the frame's end, copied from `cell_start`'s tail:
    /// living count, (unused), emitted total, removed total.
    pub population: [u32; 4],
}

/// `FoamParams` in `shaders/sph/foam_common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FoamParams {
    /// The fluid's gravity (m/s²).
    pub gravity: [f32; 3],
    /// The frame's simulated time (s).
    pub dt: f32,
    /// [`crate::FoamSettings::capacity`].
    pub capacity: u32,
    /// The random numbers' seed; changes every frame.
    pub seed: u32,
    /// [`crate::FoamSettings::lifetime`] (s).
    pub lifetime: f32,
    /// [`crate::FoamSettings::rate`] (per fluid particle per second).
    pub rate: f32,
    /// [`crate::FoamSettings::trapped_air`] (m/s).
    pub trapped_air: [f32; 2],
    /// [`crate::FoamSettings::kinetic`] (J/kg).
    pub kinetic: [f32; 2],
    /// [`crate::FoamSettings::buoyancy`] (g).
    pub buoyancy: f32,
    /// [`crate::FoamSettings::drag`] (0–1).
    pub drag: f32,
    /// [`crate::FoamSettings::spray_below`].
    pub spray_below: u32,
    /// [`crate::FoamSettings::bubble_above`].
    pub bubble_above: u32,
}
