//! The running state of a level: entities with transforms, the container,
//! the highlighted entity, and the motion of dragged entities for the fluid.

use glam::{EulerRot, Mat4, Quat, Vec3};
use onde_sph::{Aabb, Collider, ColliderShape};

use crate::level::{Body, EntityDesc, Level, MeshKind};

/// Index of an entity in [`Scene::entities`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EntityId(pub usize);

#[derive(Clone, Debug, PartialEq)]
pub struct Entity {
    pub name: String,
    pub mesh: MeshKind,
    /// Centre (m).
    pub position: Vec3,
    pub rotation: Quat,
    /// Linear RGB.
    pub color: Vec3,
    pub collider: bool,
    pub movable: bool,
    /// Centre when the current frame began ([`Scene::commit_motion`]).
    pub prev_position: Vec3,
    /// (position − prev_position) / dt of the last [`Scene::update_motion`]
    /// (m/s); a dynamic body's is its rigid-body velocity.
    pub velocity: Vec3,
    /// rad/s (dynamic bodies).
    pub angular_velocity: Vec3,
    pub body: Body,
    /// Where the player drags a dynamic body's centre to (a spring pulls it).
    pub drag_target: Option<Vec3>,
}

impl Entity {
    pub fn from_desc(d: &EntityDesc) -> Self {
        let r = d.rotation_deg;
        let rotation = Quat::from_euler(
            EulerRot::XYZ,
            r.x.to_radians(),
            r.y.to_radians(),
            r.z.to_radians(),
        )
        .normalize();
        Self {
            name: d.name.clone(),
            mesh: d.mesh,
            position: d.position,
            rotation,
            color: Vec3::new(d.color.0, d.color.1, d.color.2),
            collider: d.collider || d.is_dynamic(),
            movable: d.movable || d.body != Body::Static,
            prev_position: d.position,
            velocity: d.velocity,
            angular_velocity: Vec3::ZERO,
            body: d.body,
            drag_target: None,
        }
    }

    /// Moved by gravity, contacts and the fluid.
    pub fn is_dynamic(&self) -> bool {
        matches!(self.body, Body::Dynamic { .. })
    }

    /// Scale applied to the unit mesh (box ±1, sphere radius 1, plane ±1 in XZ).
    pub fn scale(&self) -> Vec3 {
        match self.mesh {
            MeshKind::Box { half_extents } => half_extents,
            MeshKind::Sphere { radius } => Vec3::splat(radius),
            MeshKind::Plane { half_size } => Vec3::new(half_size.0, 1.0, half_size.1),
        }
    }

    /// Unit mesh → world.
    pub fn model_matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale(), self.rotation, self.position)
    }

    /// The fluid collider this entity is, if it is one (planes never are).
    pub fn as_collider(&self) -> Option<Collider> {
        if !self.collider {
            return None;
        }
        let shape = match self.mesh {
            MeshKind::Box { half_extents } => ColliderShape::Box { half_extents },
            MeshKind::Sphere { radius } => ColliderShape::Sphere { radius },
            MeshKind::Plane { .. } => return None,
        };
        Some(Collider {
            shape,
            center: self.position,
            rotation: self.rotation,
            prev_center: self.prev_position,
            velocity: self.velocity,
            angular_velocity: self.angular_velocity,
            coupled: self.is_dynamic(),
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The level's name.
    pub name: String,
    pub entities: Vec<Entity>,
    /// The fluid's box.
    pub container: Aabb,
    /// Where the fluid starts (the level's `fluid_blocks`).
    pub fluid_blocks: Vec<Aabb>,
    /// Picked in interaction mode; drawn brighter and outlined.
    pub highlighted: Option<EntityId>,
}

impl Scene {
    pub fn from_level(level: &Level) -> Self {
        Self {
            name: level.name.clone(),
            entities: level.entities.iter().map(Entity::from_desc).collect(),
            container: level.container.aabb(),
            fluid_blocks: level.fluid_blocks.clone(),
            highlighted: None,
        }
    }

    pub fn get(&self, id: EntityId) -> Option<&Entity> {
        self.entities.get(id.0)
    }

    pub fn get_mut(&mut self, id: EntityId) -> Option<&mut Entity> {
        self.entities.get_mut(id.0)
    }

    /// The first entity of this name.
    pub fn find(&self, name: &str) -> Option<EntityId> {
        self.entities
            .iter()
            .position(|e| e.name == name)
            .map(EntityId)
    }

    /// Moves an entity (whether or not it is movable: that is for the UI
    /// to decide). Its velocity follows at the next [`Scene::update_motion`].
    pub fn set_position(&mut self, id: EntityId, position: Vec3) {
        if let Some(e) = self.get_mut(id) {
            e.position = position;
        }
    }

    /// Once a frame, before the fluid steps: each entity's velocity becomes
    /// its displacement since [`Scene::commit_motion`] over `dt` (dynamic
    /// bodies keep theirs: the rigid-body step sets it).
    pub fn update_motion(&mut self, dt: f32) {
        for e in self.entities.iter_mut().filter(|e| !e.is_dynamic()) {
            e.velocity = if dt > 0.0 && dt.is_finite() {
                (e.position - e.prev_position) / dt
            } else {
                Vec3::ZERO
            };
        }
    }

    /// Once a frame, after the fluid stepped: the current positions become
    /// the previous ones.
    pub fn commit_motion(&mut self) {
        for e in &mut self.entities {
            e.prev_position = e.position;
        }
    }

    /// The entities flagged `collider` (boxes and spheres), for the fluid:
    /// `center` now, `prev_center` at the frame start, `velocity` between.
    /// The dynamic bodies come first, in [`Scene::dynamic_bodies`] order.
    pub fn colliders(&self) -> Vec<Collider> {
        let (dynamic, other): (Vec<&Entity>, Vec<&Entity>) =
            self.entities.iter().partition(|e| e.is_dynamic());
        dynamic
            .into_iter()
            .chain(other)
            .filter_map(Entity::as_collider)
            .collect()
    }

    /// The dynamic bodies, in entity order (the order of their colliders).
    pub fn dynamic_bodies(&self) -> Vec<EntityId> {
        (0..self.entities.len())
            .map(EntityId)
            .filter(|id| self.entities[id.0].is_dynamic())
            .collect()
    }

    /// Puts every dynamic body back where `level` starts it, at rest.
    pub fn reset_bodies(&mut self, level: &Level) {
        for (e, d) in self.entities.iter_mut().zip(&level.entities) {
            if e.is_dynamic() {
                *e = Entity::from_desc(d);
            }
        }
    }
}
