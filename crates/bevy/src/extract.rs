//! The main world's fluid, colliders, pointer and clock, copied into the
//! render world each frame.

use bevy::prelude::*;
use bevy::render::Extract;
use onde_sph::{Collider, ColliderShape, MAX_COLLIDERS, Pointer};

use crate::components::{
    ColliderMotion, FluidBody, FluidCollider, FluidPace, FluidPointer, FluidShape, FluidVolume,
    WaterSettings,
};
use crate::convert::{quat_to_onde, to_onde};

/// Half the thickness of the slab a [`FluidShape::Plane`] becomes (m):
/// thicker than any particle moves in a sub-step.
pub const PLANE_HALF_THICKNESS: f32 = 0.1;

/// What the main world gave the render world this frame.
#[derive(Resource, Default)]
pub struct ExtractedFluid {
    /// The volume (the first by entity, if several), and its entity.
    pub volume: Option<(Entity, FluidVolume)>,
    /// Volumes beyond the first, ignored.
    pub ignored_volumes: usize,
    /// The colliders in Onde's terms, the bodies first.
    pub colliders: Vec<Collider>,
    /// The main-world entity of each body, in the colliders' order.
    pub bodies: Vec<Entity>,
    /// Colliders beyond [`MAX_COLLIDERS`], ignored.
    pub ignored_colliders: usize,
    pub pointer: Option<Pointer>,
    /// The frame's simulated time (s): Bevy's virtual clock.
    pub dt: f32,
    /// The frame's wall time (s).
    pub real_dt: f32,
    pub pace: FluidPace,
    pub settings: WaterSettings,
}

// a Bevy system: its arguments are what it reads
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn extract_fluid(
    mut out: ResMut<ExtractedFluid>,
    volumes: Extract<Query<(Entity, &FluidVolume)>>,
    colliders: Extract<
        Query<(
            Entity,
            &FluidCollider,
            &GlobalTransform,
            &ColliderMotion,
            Has<FluidBody>,
        )>,
    >,
    pointer: Extract<Res<FluidPointer>>,
    time: Extract<Res<Time<Virtual>>>,
    real: Extract<Res<Time<Real>>>,
    pace: Extract<Res<FluidPace>>,
    settings: Extract<Res<WaterSettings>>,
) {
    let mut all: Vec<(Entity, &FluidVolume)> = volumes.iter().collect();
    all.sort_by_key(|(e, _)| *e);
    out.ignored_volumes = all.len().saturating_sub(1);
    out.volume = all.first().map(|(e, v)| (*e, (*v).clone()));
    // bodies first (their forces come back in this order), then by entity
    // so the order is the same every frame
    let mut list: Vec<_> = colliders.iter().collect();
    list.sort_by_key(|(e, _, _, _, body)| (!*body, *e));
    out.ignored_colliders = list.len().saturating_sub(MAX_COLLIDERS);
    list.truncate(MAX_COLLIDERS);
    out.bodies = list
        .iter()
        .filter(|(.., body)| *body)
        .map(|(e, ..)| *e)
        .collect();
    out.colliders = list
        .iter()
        .map(|(_, c, t, m, body)| collider(c.0, t, m, *body))
        .collect();
    out.pointer = pointer.0.map(|p| Pointer {
        origin: to_onde(p.origin),
        direction: to_onde(p.direction),
        radius: p.radius,
        strength: p.strength,
    });
    out.dt = time.delta_secs();
    out.real_dt = real.delta_secs();
    out.pace = **pace;
    out.settings = **settings;
}

/// A Bevy collider in Onde's terms: its shape scaled by the transform, the
/// frame's start and end, its velocity.
pub fn collider(
    shape: FluidShape,
    transform: &GlobalTransform,
    motion: &ColliderMotion,
    coupled: bool,
) -> Collider {
    let (scale, rotation, translation) = transform.to_scale_rotation_translation();
    let scale = scale.abs();
    let up = rotation * Vec3::Y;
    let (shape, offset) = match shape {
        FluidShape::Cuboid { half_extents } => (
            ColliderShape::Box {
                half_extents: to_onde(half_extents * scale),
            },
            Vec3::ZERO,
        ),
        FluidShape::Sphere { radius } => (
            ColliderShape::Sphere {
                radius: radius * scale.max_element(),
            },
            Vec3::ZERO,
        ),
        FluidShape::Plane { half_size } => (
            ColliderShape::Box {
                half_extents: to_onde(Vec3::new(
                    half_size.x * scale.x,
                    PLANE_HALF_THICKNESS,
                    half_size.y * scale.z,
                )),
            },
            -up * PLANE_HALF_THICKNESS,
        ),
    };
    let start = motion.start.map_or(translation, |(p, _)| p);
    Collider {
        shape,
        center: to_onde(translation + offset),
        rotation: quat_to_onde(rotation),
        prev_center: to_onde(start + offset),
        velocity: to_onde(motion.velocity),
        angular_velocity: to_onde(motion.angular_velocity),
        coupled,
    }
}
