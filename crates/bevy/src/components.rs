//! What a Bevy user puts in the main world: the volume, its colliders and
//! bodies, the pointer, and what the fluid reports back.

use std::sync::Arc;

use bevy::prelude::*;
use onde_sph::{Aabb, FluidParams, Sim};

use crate::convert::from_onde;

/// The fluid: its container, the blocks of water it starts as, its
/// parameters (SI units, [`FluidParams`]). One per world: a second one is
/// ignored with a warning. Coordinates are the world's (the volume's own
/// `Transform` is not applied). Changing `params` takes effect at the next
/// frame without a restart where the change allows it (viscosity,
/// gravity, tolerances...); changing the blocks, the spacing or the
/// container starts the fluid again. Despawning it removes the fluid.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct FluidVolume {
    /// The fluid's parameters, `params.container` its box.
    pub params: FluidParams,
    /// Where the water starts: each box filled at the rest spacing, less
    /// what lies inside a [`FluidCollider`] at the first frame.
    pub blocks: Arc<Vec<Aabb>>,
    /// Relax the starting lattice to the rest density before the first
    /// frame (as Onde's own window does), so it starts from rest.
    pub relax: bool,
    /// Foam, spray and bubbles, drawn over the water.
    pub foam: bool,
    /// Disc nozzles pouring water in ([`onde_sph::Emitter`]); a change
    /// applies live.
    pub emitters: Arc<Vec<onde_sph::Emitter>>,
    /// Boxes that remove the water entering them; a change applies live.
    pub sinks: Arc<Vec<Aabb>>,
}

impl FluidVolume {
    /// A volume of `params` starting as `blocks`, relaxed, with foam.
    pub fn new(params: FluidParams, blocks: Vec<Aabb>) -> Self {
        Self {
            params,
            blocks: Arc::new(blocks),
            relax: true,
            foam: true,
            emitters: Arc::new(Vec::new()),
            sinks: Arc::new(Vec::new()),
        }
    }

    /// The fluid of an Onde level: its parameters, container (and open
    /// faces), blocks, emitters and sinks, as `onde` builds it.
    pub fn from_level(level: &onde_engine::Level) -> Self {
        Self {
            emitters: Arc::new(level.emitters.clone()),
            sinks: Arc::new(level.sinks.clone()),
            ..Self::new(level.fluid_params(), level.fluid_blocks.clone())
        }
    }

    /// The container's corners in Bevy's types.
    pub fn container(&self) -> (Vec3, Vec3) {
        (
            from_onde(self.params.container.min),
            from_onde(self.params.container.max),
        )
    }
}

/// A solid the fluid cannot enter, placed by the entity's `GlobalTransform`
/// (its scale multiplies the shape). Moving the entity moves the collider,
/// with the velocity of its motion over the frame.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(Transform, ColliderMotion)]
pub struct FluidCollider(pub FluidShape);

/// A [`FluidCollider`]'s shape, about the entity's origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FluidShape {
    /// A box of these half sizes along the entity's local axes (m).
    Cuboid {
        /// Half sizes (m), each > 0.
        half_extents: Vec3,
    },
    /// A ball (m).
    Sphere {
        /// Radius (m), > 0.
        radius: f32,
    },
    /// A floor or a ledge: the rectangle in the local XZ plane, normal +Y,
    /// of these half sizes (m); the fluid stays above it.
    Plane {
        /// Half sizes along local X and Z (m).
        half_size: Vec2,
    },
}

/// A collider's motion over the last frame, kept by the plugin: where it
/// was at the frame's start and end, and the velocity between.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct ColliderMotion {
    /// Position and rotation at the start of the frame, if it existed then.
    pub start: Option<(Vec3, Quat)>,
    /// Position and rotation at its end.
    pub end: Option<(Vec3, Quat)>,
    /// Linear velocity over the last frame (m/s).
    pub velocity: Vec3,
    /// Angular velocity over the last frame (rad/s).
    pub angular_velocity: Vec3,
}

/// A body the fluid pushes: with the `rapier` feature, an entity with a
/// bevy_rapier `RigidBody::Dynamic`, a `Collider` and a [`FluidCollider`]
/// floats, sinks and tumbles under the fluid's force and torque, and
/// pushes the fluid back. Its `density` (kg/m³) gives its mass, as in an
/// Onde level.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct FluidBody {
    /// kg/m³.
    pub density: f32,
}

/// The pointer of interaction mode: a ray that pushes (`strength` > 0) or
/// pulls (< 0) the water within `radius` of it. `None`: off.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct FluidPointer(pub Option<PointerRay>);

/// A pushing or pulling ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointerRay {
    /// Where the ray starts (m).
    pub origin: Vec3,
    /// Its direction, non-zero.
    pub direction: Vec3,
    /// Reach from the ray (m), ≥ 0.
    pub radius: f32,
    /// Acceleration on the ray (m/s²): > 0 pushes, < 0 pulls; at most
    /// 10 000 in size.
    pub strength: f32,
}

/// What the fluid reported, a frame or two late, without a stall.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct FluidStats {
    /// Whether a fluid runs now.
    pub running: bool,
    /// Where its sub-steps run (the GPU, or the CPU backend that
    /// [`Sim::Auto`] picks on a software rasterizer).
    pub sim: Option<Sim>,
    /// Particles.
    pub particles: usize,
    /// Simulated time since it started (s).
    pub time: f64,
    /// Sub-steps of the last frame.
    pub substeps: u32,
    /// Mean compression (ρ − ρ0)/ρ0 over the particles (fraction), from
    /// the newest density read-back.
    pub mean_compression: f32,
    /// Largest compression of one particle (fraction).
    pub max_compression: f32,
    /// Mean iterations per sub-step of the solves: [divergence, density].
    pub iterations: [f32; 2],
    /// Fastest particle (m/s).
    pub max_speed: f32,
    /// Centre of mass of the particles (m).
    pub center_of_mass: Vec3,
    /// Why there is no fluid, if one was asked for and could not be made
    /// (a parameter out of range, a device below the fluid's limits).
    pub error: Option<String>,
}

/// How the fluid is drawn in every 3D camera's view.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct WaterSettings {
    /// What is drawn.
    pub look: WaterLook,
    /// The surface's resolution relative to the view's (0.25–1); `None`:
    /// Onde's choice (half on a software adapter, full on a GPU).
    pub scale: Option<f32>,
}

impl Default for WaterSettings {
    fn default() -> Self {
        Self {
            look: WaterLook::Water,
            scale: None,
        }
    }
}

/// What the fluid looks like.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WaterLook {
    /// A smooth surface that refracts and absorbs what is behind it.
    #[default]
    Water,
    /// The particles as lit spheres, coloured by speed.
    Spheres,
    /// Nothing (the fluid still runs).
    Hidden,
}

/// How the fluid keeps time with the frame.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub enum FluidPace {
    /// As Onde's own window: a frame slower than 1/18 s gives the fluid a
    /// quarter of it (as many sub-steps as fit), and Bevy's virtual clock
    /// is slowed to the pace the fluid holds, so bevy_rapier's bodies and
    /// the game's animations keep step with the water. On a GPU the fluid
    /// keeps up and the clock runs at full speed.
    #[default]
    RealTime,
    /// Every frame's virtual time is simulated in full, however long it
    /// takes (headless runs, tests, offline renders).
    Exact,
}
