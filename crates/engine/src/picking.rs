//! Ray casts against entity shapes: oriented boxes, spheres, rectangles.

use glam::{Quat, Vec3};

use crate::camera::Ray;
use crate::level::MeshKind;
use crate::scene::{Entity, EntityId, Scene};

/// Nearest `t ≥ 0` where the ray meets the axis-aligned box `min..max`
/// (0 when the origin is inside).
pub fn ray_aabb(ray: &Ray, min: Vec3, max: Vec3) -> Option<f32> {
    let inv = ray.dir.recip();
    let t0 = (min - ray.origin) * inv;
    let t1 = (max - ray.origin) * inv;
    // NaN (0 * inf) on a slab the ray lies in: treat as unbounded
    let lo = t0.min(t1);
    let hi = t0.max(t1);
    let near = lo.max_element();
    let far = hi.min_element();
    if near.is_nan() || far.is_nan() || far < near.max(0.0) {
        return None;
    }
    Some(near.max(0.0))
}

/// Ray against a box of `half_extents`, rotated by `rotation` about `center`.
pub fn ray_obb(ray: &Ray, center: Vec3, rotation: Quat, half_extents: Vec3) -> Option<f32> {
    let inv = rotation.inverse();
    let local = Ray {
        origin: inv * (ray.origin - center),
        dir: inv * ray.dir,
    };
    ray_aabb(&local, -half_extents, half_extents)
}

pub fn ray_sphere(ray: &Ray, center: Vec3, radius: f32) -> Option<f32> {
    let oc = ray.origin - center;
    let b = oc.dot(ray.dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = (-b - s, -b + s);
    if t1 < 0.0 { None } else { Some(t0.max(0.0)) }
}

/// Ray against the infinite plane through `point` with `normal`, either side.
pub fn ray_plane(ray: &Ray, point: Vec3, normal: Vec3) -> Option<f32> {
    let denom = normal.dot(ray.dir);
    if denom.abs() < 1e-8 {
        return None;
    }
    let t = normal.dot(point - ray.origin) / denom;
    (t >= 0.0).then_some(t)
}

/// Ray against a rectangle of half sizes `half_size` in the local XZ plane.
pub fn ray_rect(ray: &Ray, center: Vec3, rotation: Quat, half_size: (f32, f32)) -> Option<f32> {
    let t = ray_plane(ray, center, rotation * Vec3::Y)?;
    let local = rotation.inverse() * (ray.at(t) - center);
    (local.x.abs() <= half_size.0 && local.z.abs() <= half_size.1).then_some(t)
}

/// Distance along the ray to this entity's surface.
pub fn ray_entity(ray: &Ray, e: &Entity) -> Option<f32> {
    match e.mesh {
        MeshKind::Box { half_extents } => ray_obb(ray, e.position, e.rotation, half_extents),
        MeshKind::Sphere { radius } => ray_sphere(ray, e.position, radius),
        MeshKind::Plane { half_size } => ray_rect(ray, e.position, e.rotation, half_size),
    }
}

/// The nearest entity the ray hits, and how far along it.
pub fn pick(scene: &Scene, ray: &Ray) -> Option<(EntityId, f32)> {
    scene
        .entities
        .iter()
        .enumerate()
        .filter_map(|(i, e)| ray_entity(ray, e).map(|t| (EntityId(i), t)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Dragging an entity in the plane facing the camera through the grab point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drag {
    pub entity: EntityId,
    /// A point of the drag plane (the grab point).
    pub plane_point: Vec3,
    /// Its normal (towards the camera).
    pub plane_normal: Vec3,
    /// Entity centre minus grab point.
    pub offset: Vec3,
}

impl Drag {
    /// Starts dragging `entity`, grabbed at distance `t` along `ray`;
    /// `view_dir` is the camera's forward.
    pub fn start(
        scene: &Scene,
        entity: EntityId,
        ray: &Ray,
        t: f32,
        view_dir: Vec3,
    ) -> Option<Self> {
        let e = scene.get(entity)?;
        let grab = ray.at(t);
        Some(Self {
            entity,
            plane_point: grab,
            plane_normal: -view_dir.normalize(),
            offset: e.position - grab,
        })
    }

    /// Where the entity's centre goes for a cursor ray, if the ray meets the
    /// plane in front of the eye.
    pub fn target(&self, ray: &Ray) -> Option<Vec3> {
        let t = ray_plane(ray, self.plane_point, self.plane_normal)?;
        Some(ray.at(t) + self.offset)
    }

    /// Moves the entity to follow `ray` (a dynamic body is pulled there by
    /// a spring, see [`crate::bodies`]); returns whether it moved.
    pub fn update(&self, scene: &mut Scene, ray: &Ray) -> bool {
        let Some(p) = self.target(ray) else {
            return false;
        };
        match scene.get_mut(self.entity) {
            Some(e) if e.is_dynamic() => e.drag_target = Some(p),
            Some(_) => scene.set_position(self.entity, p),
            None => return false,
        }
        true
    }

    /// Lets go: a dynamic body keeps the velocity the spring gave it.
    pub fn release(&self, scene: &mut Scene) {
        if let Some(e) = scene.get_mut(self.entity) {
            e.drag_target = None;
        }
    }
}
