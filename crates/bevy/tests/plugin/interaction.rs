//! What a game does to the water through the plugin: a `FluidCollider`
//! moved through still water carries it along, and the `FluidPointer`
//! pushes it away from its ray and pulls it in.

use crate::common;

use bevy::prelude::*;
use common::{Args, frame, ready};
use onde_bevy::prelude::*;

/// A paddle standing in the tank's water, near its left end.
#[derive(Component)]
struct Paddle;

/// A still tank, 0.8 × 0.4 × 0.3 m, water 0.2 m deep; with a paddle in it
/// from the start (the water is made around it) if asked.
fn tank(paddle: bool) -> App {
    let mut app = common::app(&Args {
        frames: Some(u32::MAX),
        ..Args::default()
    });
    app.add_systems(Startup, |mut commands: Commands| {
        commands.spawn(FluidVolume::new(
            FluidParams {
                particle_spacing: 0.025,
                container: aabb(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.8, 0.4, 0.3)),
                ..default()
            },
            vec![aabb(Vec3::ZERO, Vec3::new(0.8, 0.2, 0.3))],
        ));
    });
    if paddle {
        app.add_systems(Startup, |mut commands: Commands| {
            commands.spawn((
                Paddle,
                FluidCollider(FluidShape::Cuboid {
                    half_extents: Vec3::new(0.02, 0.15, 0.14),
                }),
                Transform::from_xyz(0.15, 0.15, 0.15),
            ));
        });
    }
    ready(app)
}

fn com(app: &App) -> Vec3 {
    app.world().resource::<FluidStats>().center_of_mass
}

/// Frames until the density probe reported, then `n` more.
fn settle(app: &mut App, n: usize) {
    while com(app) == Vec3::ZERO {
        frame(app);
    }
    for _ in 0..n {
        frame(app);
    }
}

#[test]
fn a_moving_collider_carries_the_water_along() {
    let mut app = tank(true);
    settle(&mut app, 5);
    let paddle = {
        let mut q = app.world_mut().query_filtered::<Entity, With<Paddle>>();
        q.single(app.world()).unwrap()
    };
    let before = com(&app);
    // 0.5 m/s along +x for half a second
    for _ in 0..30 {
        app.world_mut()
            .get_mut::<Transform>(paddle)
            .unwrap()
            .translation
            .x += 0.5 * common::FRAME;
        frame(&mut app);
    }
    settle(&mut app, 2);
    let after = com(&app);
    eprintln!("centre of mass {before} -> {after}");
    assert!(
        after.x > before.x + 0.01,
        "the paddle left the water where it was: {before} -> {after}"
    );
    // no splash faster than the paddle plus a fall from the lid plus 1 m/s
    let bound = 0.5 + (2.0f32 * 9.81 * 0.4).sqrt() + 1.0;
    let s = app.world().resource::<FluidStats>();
    assert!(s.error.is_none() && s.max_speed < bound, "{s:?}");
}

#[test]
fn the_pointer_pushes_and_pulls() {
    // a horizontal ray along z, 0.2 m from the tank's left end: pushed
    // away from it the water goes right (the wall holds what goes left),
    // pulled in it comes left
    let ray = |strength| PointerRay {
        origin: Vec3::new(0.2, 0.1, -1.0),
        direction: Vec3::Z,
        radius: 0.15,
        strength,
    };
    let mut shift = [0.0f32; 2];
    for (i, strength) in [40.0, -40.0].into_iter().enumerate() {
        let mut app = tank(false);
        settle(&mut app, 5);
        let before = com(&app);
        app.world_mut().resource_mut::<FluidPointer>().0 = Some(ray(strength));
        for _ in 0..20 {
            frame(&mut app);
        }
        settle(&mut app, 2);
        shift[i] = com(&app).x - before.x;
        let s = app.world().resource::<FluidStats>();
        assert!(s.error.is_none(), "{s:?}");
    }
    eprintln!(
        "centre of mass moved {:.4} m pushed, {:.4} m pulled",
        shift[0], shift[1]
    );
    assert!(
        shift[0] > 0.002,
        "the push did not move the water off the ray: {shift:?}"
    );
    assert!(
        shift[1] < -0.002,
        "the pull did not bring the water in: {shift:?}"
    );
}
