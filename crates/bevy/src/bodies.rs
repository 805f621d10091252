//! Bodies with bevy_rapier (feature `rapier`): an entity with a
//! `RigidBody::Dynamic`, a [`FluidCollider`] and a [`FluidBody`] floats,
//! sinks and tumbles under the fluid's force and torque, applied through
//! bevy_rapier's `ExternalForce`, and pushes the fluid as a moving
//! collider. The frame of lag between the two is answered as Onde's own
//! bodies answer it (`onde_engine::bodies::Coupled`): the force held is
//! the mean of the last two frames read back, the body carries an added
//! mass of the water it pushes (`AdditionalMassProperties`), and the
//! damping the delay takes from its bobbing is given back.
//!
//! Bevy_rapier should step by the same clock as the fluid: its default
//! `TimestepMode::Variable` follows Bevy's virtual time, up to `max_dt`
//! per frame (set it to the longest frame you expect, with `substeps` so
//! each is 1/240 s or less, as Onde's own bodies step).

use bevy::prelude::*;
use bevy_rapier3d::prelude::{
    AdditionalMassProperties, Ccd, Collider, ColliderMassProperties, ExternalForce, Friction,
    MassProperties, RigidBody, Velocity,
};
use onde_engine::bodies::{Coupled, HeldForce, container_walls};
use onde_engine::level::{Body, EntityDesc, MeshKind};

use crate::bridge::Bridge;
use crate::components::{FluidBody, FluidCollider, FluidShape, FluidVolume};
use crate::convert::{from_onde, to_onde};

/// A body's coupling to the fluid, kept by the plugin.
#[derive(Component, Clone, Copy, Debug)]
pub struct FluidCoupling {
    /// Its mass properties, volume and shape as the coupling sees them.
    pub coupled: Coupled,
    /// The fluid's force held on it.
    pub held: HeldForce,
}

/// One of the container's walls, with the volume it belongs to.
#[derive(Component, Clone, Copy, Debug)]
pub struct ContainerWall(pub Entity);

pub(crate) fn build(app: &mut App) {
    app.add_systems(
        PreUpdate,
        receive_forces.after(crate::bridge::receive_stats),
    )
    .add_systems(Update, (couple_new_bodies, push_bodies).chain())
    .add_systems(Update, spawn_container_walls);
}

/// Gives a level's dynamic entity its bevy_rapier body: a ball or a box of
/// its density, with friction and continuous collision detection.
pub(crate) fn insert_rapier_body(child: &mut EntityCommands, e: &EntityDesc) {
    let Body::Dynamic { density } = e.body else {
        if e.collider || e.movable {
            insert_rapier_obstacle(child, e);
        }
        return;
    };
    let collider = match e.mesh {
        MeshKind::Box { half_extents: h } => Collider::cuboid(h.x, h.y, h.z),
        MeshKind::Sphere { radius } => Collider::ball(radius),
        MeshKind::Plane { .. } => return,
    };
    child.insert((
        RigidBody::Dynamic,
        collider,
        ColliderMassProperties::Density(density),
        Friction::coefficient(0.6),
        Ccd::enabled(),
        Velocity::linear(from_onde(e.velocity)),
        ExternalForce::default(),
        AdditionalMassProperties::default(),
    ));
}

/// A level's static or movable collider as an obstacle the bodies meet: a
/// fixed collider, or a kinematic body that follows its transform.
fn insert_rapier_obstacle(child: &mut EntityCommands, e: &EntityDesc) {
    let collider = match e.mesh {
        MeshKind::Box { half_extents: h } => Collider::cuboid(h.x, h.y, h.z),
        MeshKind::Sphere { radius } => Collider::ball(radius),
        MeshKind::Plane { .. } => return,
    };
    child.insert((collider, Friction::coefficient(0.6)));
    if e.movable || e.body == Body::Kinematic {
        child.insert(RigidBody::KinematicPositionBased);
    }
}

/// The coupling of bodies new this frame (or whose shape or density
/// changed), from their [`FluidCollider`]'s shape and the [`FluidBody`]'s
/// density.
#[allow(clippy::type_complexity)]
fn couple_new_bodies(
    mut commands: Commands,
    bodies: Query<
        (
            Entity,
            &FluidBody,
            &FluidCollider,
            &GlobalTransform,
            Has<Velocity>,
        ),
        Or<(Changed<FluidBody>, Changed<FluidCollider>)>,
    >,
) {
    for (entity, body, collider, transform, has_velocity) in &bodies {
        let scale = transform.to_scale_rotation_translation().0.abs();
        let shape = match collider.0 {
            FluidShape::Cuboid { half_extents } => MeshKind::Box {
                half_extents: to_onde(half_extents * scale),
            },
            FluidShape::Sphere { radius } => MeshKind::Sphere {
                radius: radius * scale.max_element(),
            },
            FluidShape::Plane { .. } => continue,
        };
        let Some(coupled) = Coupled::new(shape, body.density) else {
            continue;
        };
        let mut e = commands.entity(entity);
        e.insert((
            FluidCoupling {
                coupled,
                held: HeldForce::default(),
            },
            ExternalForce::default(),
            AdditionalMassProperties::default(),
        ));
        // bevy_rapier reports a body's velocity only into this component
        if !has_velocity {
            e.insert(Velocity::zero());
        }
    }
}

/// Takes the forces the render world read back, each to its body.
fn receive_forces(bridge: Res<Bridge>, mut bodies: Query<&mut FluidCoupling>) {
    let forces = std::mem::take(&mut bridge.lock().body_forces);
    for (entities, frame) in forces {
        for (entity, impulse) in entities.iter().zip(&frame.bodies) {
            if let Ok(mut c) = bodies.get_mut(*entity) {
                c.held.receive(*impulse, frame.simulated);
            }
        }
    }
}

/// Before bevy_rapier steps: each coupled body's added mass, force and
/// torque for the frame. Until the fluid's first answer a body holds
/// still: one frame of free fall into still water came back as a kick that
/// threw a plank of 500 kg/m³ 12 cm clear of the surface.
#[allow(clippy::type_complexity)]
fn push_bodies(
    time: Res<Time<Virtual>>,
    bridge: Res<Bridge>,
    mut bodies: Query<(
        &FluidCoupling,
        &GlobalTransform,
        &mut Velocity,
        &mut ExternalForce,
        &mut AdditionalMassProperties,
    )>,
) {
    let dt = time.delta_secs();
    let (gravity, rest_density) = {
        let shared = bridge.lock();
        (shared.gravity, shared.rest_density)
    };
    if dt <= 0.0 || rest_density <= 0.0 {
        return;
    }
    for (c, transform, mut velocity, mut force, mut added) in &mut bodies {
        let coupled = &c.coupled;
        if !c.held.ready() {
            *velocity = Velocity::zero();
            force.force = -coupled.own * gravity;
            force.torque = Vec3::ZERO;
            continue;
        }
        let rotation = transform.to_scale_rotation_translation().1;
        let push = coupled.push(
            &c.held,
            onde_glam::Quat::from_array(rotation.to_array()),
            to_onde(velocity.linear),
            to_onde(gravity),
            rest_density,
            dt,
        );
        let share = push.added_mass / coupled.own;
        *added = AdditionalMassProperties::MassProperties(MassProperties {
            local_center_of_mass: from_onde(coupled.com),
            mass: push.added_mass,
            principal_inertia_local_frame: Quat::from_array(coupled.frame.to_array()),
            principal_inertia: from_onde(share * coupled.moments),
        });
        force.force = from_onde(push.force);
        force.torque = from_onde(push.torque);
    }
}

/// Six fixed slabs just outside the container's faces
/// (`onde_engine::bodies::container_walls`), as Onde's own bodies have, so
/// the bodies stay in the fluid's box; made again when the volume changes,
/// gone with it.
fn spawn_container_walls(
    mut commands: Commands,
    changed: Query<(Entity, &FluidVolume), Changed<FluidVolume>>,
    volumes: Query<(), With<FluidVolume>>,
    walls: Query<(Entity, &ContainerWall)>,
) {
    for (wall, owner) in &walls {
        if !volumes.contains(owner.0) || changed.contains(owner.0) {
            commands.entity(wall).despawn();
        }
    }
    for (entity, volume) in &changed {
        for (c, h) in container_walls(volume.params.container) {
            commands.spawn((
                ContainerWall(entity),
                Collider::cuboid(h.x, h.y, h.z),
                Friction::coefficient(0.6),
                Transform::from_translation(from_onde(c)),
            ));
        }
    }
}
