//! Ray picking: hits, misses, the nearest of overlapping entities, oriented
//! shapes, and picking after a drag.

use glam::{Quat, Vec3};
use onde_engine::camera::{Camera, Ray};
use onde_engine::level::{CameraStart, EntityDesc, Level, MeshKind};
use onde_engine::picking::{self, Drag, pick};
use onde_engine::{EntityId, Scene};
use onde_sph::{Aabb, ColliderShape, FluidParams};

fn entity(name: &str, mesh: MeshKind, position: Vec3) -> EntityDesc {
    EntityDesc {
        name: name.into(),
        mesh,
        position,
        rotation_deg: Vec3::ZERO,
        color: (0.5, 0.5, 0.5),
        collider: false,
        movable: false,
        body: Default::default(),
        velocity: Vec3::ZERO,
    }
}

fn scene(entities: Vec<EntityDesc>) -> Scene {
    let level = Level {
        name: "test".into(),
        container: Aabb::new(Vec3::ZERO, Vec3::ONE).into(),
        fluid: FluidParams::default(),
        fluid_blocks: vec![Aabb::new(Vec3::ZERO, Vec3::splat(0.5))],
        emitters: Vec::new(),
        sinks: Vec::new(),
        entities,
        camera: CameraStart {
            position: Vec3::new(0.0, 0.0, 5.0),
            yaw_deg: 0.0,
            pitch_deg: 0.0,
        },
    };
    Scene::from_level(&level)
}

fn down_z(x: f32, y: f32) -> Ray {
    Ray::new(Vec3::new(x, y, 10.0), -Vec3::Z)
}

#[test]
fn hit_and_miss_each_shape() {
    let s = scene(vec![
        entity(
            "box",
            MeshKind::Box {
                half_extents: Vec3::new(0.5, 0.25, 0.5),
            },
            Vec3::ZERO,
        ),
        entity(
            "ball",
            MeshKind::Sphere { radius: 0.5 },
            Vec3::new(3.0, 0.0, 0.0),
        ),
        entity(
            "floor",
            MeshKind::Plane {
                half_size: (1.0, 2.0),
            },
            Vec3::new(-3.0, 0.0, 0.0),
        ),
    ]);
    let (id, t) = pick(&s, &down_z(0.0, 0.2)).expect("box hit");
    assert_eq!(s.entities[id.0].name, "box");
    assert!((t - 9.5).abs() < 1e-4, "box front face at z = 0.5: t = {t}");
    assert!(pick(&s, &down_z(0.0, 0.3)).is_none(), "above the box");
    let (id, t) = pick(&s, &down_z(3.0, 0.0)).expect("ball hit");
    assert_eq!(s.entities[id.0].name, "ball");
    assert!((t - 9.5).abs() < 1e-4);
    assert!(pick(&s, &down_z(3.0, 0.51)).is_none());
    // the plane from above
    let ray = Ray::new(Vec3::new(-3.5, 4.0, 1.5), -Vec3::Y);
    let (id, t) = pick(&s, &ray).expect("plane hit");
    assert_eq!(s.entities[id.0].name, "floor");
    assert!((t - 4.0).abs() < 1e-5);
    assert!(
        pick(&s, &Ray::new(Vec3::new(-3.0, 4.0, 2.5), -Vec3::Y)).is_none(),
        "outside the rectangle"
    );
    // pointing away misses
    assert!(pick(&s, &Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::Z)).is_none());
}

#[test]
fn nearest_of_overlapping_entities() {
    let s = scene(vec![
        entity(
            "far",
            MeshKind::Sphere { radius: 1.0 },
            Vec3::new(0.0, 0.0, -2.0),
        ),
        entity(
            "near",
            MeshKind::Box {
                half_extents: Vec3::splat(0.5),
            },
            Vec3::new(0.0, 0.0, 0.0),
        ),
        entity(
            "farther",
            MeshKind::Box {
                half_extents: Vec3::splat(2.0),
            },
            Vec3::new(0.0, 0.0, -6.0),
        ),
    ]);
    let (id, t) = pick(&s, &down_z(0.0, 0.0)).unwrap();
    assert_eq!(s.entities[id.0].name, "near");
    assert!((t - 9.5).abs() < 1e-4);
    // beside the near box only the far sphere is hit
    let (id, _) = pick(&s, &down_z(0.8, 0.0)).unwrap();
    assert_eq!(s.entities[id.0].name, "far");
}

#[test]
fn oriented_box_uses_its_rotation() {
    let rot = Quat::from_rotation_z(45f32.to_radians());
    let t = picking::ray_obb(&down_z(0.0, 0.65), Vec3::ZERO, rot, Vec3::splat(0.5));
    assert!(t.is_some(), "the rotated corner reaches y = 0.707");
    let t = picking::ray_obb(
        &down_z(0.0, 0.65),
        Vec3::ZERO,
        Quat::IDENTITY,
        Vec3::splat(0.5),
    );
    assert!(t.is_none());
    // inside a box: distance 0
    let inside = picking::ray_obb(&Ray::new(Vec3::ZERO, Vec3::X), Vec3::ZERO, rot, Vec3::ONE);
    assert_eq!(inside, Some(0.0));
}

#[test]
fn picking_follows_a_drag_and_the_drag_gives_velocity() {
    let mut d = entity("ball", MeshKind::Sphere { radius: 0.3 }, Vec3::ZERO);
    d.movable = true;
    d.collider = true;
    let mut s = scene(vec![d]);
    let camera = Camera {
        position: Vec3::new(0.0, 0.0, 5.0),
        yaw: 0.0,
        pitch: 0.0,
        ..Camera::default()
    };
    let (w, h) = (800, 600);
    let grab = camera.ray_from_screen(400.0, 300.0, w, h);
    let (id, t) = pick(&s, &grab).expect("ball under the cursor");
    assert_eq!(id, EntityId(0));
    let drag = Drag::start(&s, id, &grab, t, camera.forward()).unwrap();
    // drag to the right: the ball moves in the plane z = 0.3 (facing the camera)
    let to = camera.ray_from_screen(600.0, 300.0, w, h);
    assert!(drag.update(&mut s, &to));
    let p = s.entities[0].position;
    assert!(p.x > 0.5, "moved right: {p}");
    assert!(
        p.z.abs() < 1e-4 && p.y.abs() < 1e-4,
        "stays in the camera-facing plane: {p}"
    );
    // now picking hits it at the new place and misses the old one
    assert_eq!(pick(&s, &to).map(|h| h.0), Some(id));
    assert!(pick(&s, &grab).is_none());
    // the fluid sees the motion of the frame
    let dt = 0.02;
    s.update_motion(dt);
    let c = s.colliders();
    assert_eq!(c.len(), 1);
    assert!(matches!(c[0].shape, ColliderShape::Sphere { radius } if radius == 0.3));
    assert_eq!(c[0].prev_center, Vec3::ZERO);
    assert_eq!(c[0].center, p);
    assert!((c[0].velocity - p / dt).length() < 1e-3);
    s.commit_motion();
    s.update_motion(dt);
    assert_eq!(
        s.colliders()[0].velocity,
        Vec3::ZERO,
        "still after the frame"
    );
}

#[test]
fn only_flagged_boxes_and_spheres_are_colliders() {
    let mut a = entity(
        "a",
        MeshKind::Box {
            half_extents: Vec3::ONE,
        },
        Vec3::ZERO,
    );
    a.collider = true;
    let b = entity("b", MeshKind::Sphere { radius: 1.0 }, Vec3::ZERO);
    let c = entity(
        "c",
        MeshKind::Plane {
            half_size: (1.0, 1.0),
        },
        Vec3::ZERO,
    );
    let s = scene(vec![a, b, c]);
    let colliders = s.colliders();
    assert_eq!(colliders.len(), 1);
    assert!(
        matches!(colliders[0].shape, ColliderShape::Box { half_extents } if half_extents == Vec3::ONE)
    );
}
