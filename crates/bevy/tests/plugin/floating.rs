//! Archimedes in Bevy: a plank of 500 kg/m³, a bevy_rapier body coupled
//! through the plugin, floats half under water (within 5 %), measured as
//! Onde's own `tests/bodies_archimedes.rs` measures it: the water level
//! from the particles' volume and what the plank displaces, the plank's
//! share below it, over the sixth second after it is let go.

use crate::common;

use bevy::prelude::*;
use bevy_rapier3d::prelude::RigidBody;
use common::{Args, frame, ready};
use onde_bevy::prelude::*;
use onde_engine::bodies::measure::{submerged_fraction, volume_level};

const HALF: Vec3 = Vec3::new(0.14, 0.06, 0.1);
/// Seconds the water settles around the held plank before it is let go.
const SETTLE: f64 = 1.5;

#[derive(Component)]
struct Plank;

#[test]
fn a_plank_of_500_floats_half_under() {
    let mut app = common::app(&Args {
        frames: Some(u32::MAX),
        ..Args::default()
    });
    common::add_rapier(&mut app);
    app.add_systems(Startup, |mut commands: Commands| {
        commands.spawn(FluidVolume::new(
            FluidParams {
                particle_spacing: 0.03,
                viscosity: 2.0,
                container: aabb(Vec3::new(-0.45, 0.0, -0.18), Vec3::new(0.45, 0.5, 0.18)),
                ..default()
            },
            vec![aabb(
                Vec3::new(-0.45, 0.0, -0.18),
                Vec3::new(0.45, 0.24, 0.18),
            )],
        ));
        // held where it will be let go: a collider the water settles around
        commands.spawn((
            Plank,
            FluidCollider(FluidShape::Cuboid { half_extents: HALF }),
            Transform::from_xyz(0.0, 0.26, 0.0),
        ));
    });
    let mut app = ready(app);
    let time = |app: &App| app.world().resource::<FluidStats>().time;
    while time(&app) < SETTLE {
        frame(&mut app);
    }
    let plank = {
        let mut q = app.world_mut().query_filtered::<Entity, With<Plank>>();
        q.single(app.world()).unwrap()
    };
    app.world_mut().entity_mut(plank).insert((
        RigidBody::Dynamic,
        bevy_rapier3d::prelude::Collider::cuboid(HALF.x, HALF.y, HALF.z),
        bevy_rapier3d::prelude::ColliderMassProperties::Density(500.0),
        FluidBody { density: 500.0 },
    ));
    let release = time(&app);
    let (mut sum, mut late) = (0.0f32, 0);
    let mut speed = 0.0f32;
    while time(&app) < release + 6.0 {
        frame(&mut app);
        let stats = app.world().resource::<FluidStats>().clone();
        let t = *app.world().get::<GlobalTransform>(plank).unwrap();
        let (_, rotation, center) = t.to_scale_rotation_translation();
        assert!(
            center.is_finite() && center.y > 0.0 && center.y < 0.5,
            "the plank left: {center}"
        );
        if stats.time >= release + 5.0 {
            let to = |v: Vec3| onde_glam::Vec3::from_array(v.to_array());
            let (c, r) = (to(center), onde_glam::Quat::from_array(rotation.to_array()));
            let h = to(HALF);
            let water = volume_level(stats.particles, 0.03, 0.9 * 0.36, &[(c, r)], h, 0.0);
            sum += submerged_fraction(c, r, h, water);
            late += 1;
            let v = app
                .world()
                .get::<bevy_rapier3d::prelude::Velocity>(plank)
                .unwrap();
            speed = speed.max(v.linear.y.abs());
        }
    }
    let fraction = sum / late as f32;
    eprintln!(
        "submerged fraction {fraction:.3} over {late} frames (want 0.5 ± 5 %), fastest bob {speed:.3} m/s"
    );
    assert!(late > 30, "{late} frames in the sixth second");
    assert!(
        (fraction - 0.5).abs() <= 0.025,
        "submerged fraction {fraction}"
    );
}
