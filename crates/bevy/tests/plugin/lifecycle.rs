//! The plugin under a game's churn: the view resized, a collider, the
//! camera and the volume despawned mid-run, a bad parameter and its fix.
//! No panic, no wgpu validation error (Bevy quits on one: `frame` fails),
//! a refused change named and the running fluid unchanged.

use crate::common;

use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use common::{Args, FlyCamera, frame, ready};
use onde_bevy::level::LevelEntity;
use onde_bevy::prelude::*;

fn frames(app: &mut App, n: usize) {
    for _ in 0..n {
        frame(app);
    }
}

fn stats(app: &App) -> FluidStats {
    app.world().resource::<FluidStats>().clone()
}

fn find<C: Component>(app: &mut App) -> Vec<Entity> {
    let mut q = app.world_mut().query_filtered::<Entity, With<C>>();
    q.iter(app.world()).collect()
}

#[test]
fn despawns_resizes_and_bad_input_are_handled() {
    let args = Args {
        frames: Some(u32::MAX),
        width: 320,
        height: 180,
        ..Args::default()
    };
    let mut app = common::app(&args);
    app.add_systems(Startup, common::dam_break_scene);
    let mut app = ready(app);
    frames(&mut app, 20);
    let s = stats(&app);
    assert!(s.running && s.error.is_none(), "{s:?}");
    let n = s.particles;

    // the view resized: a new, larger target
    let camera = find::<FlyCamera>(&mut app)[0];
    let mut image = Image::new_target_texture(400, 300, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    let handle = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    app.world_mut()
        .entity_mut(camera)
        .insert(RenderTarget::Image(handle.into()));
    frames(&mut app, 5);

    // a collider despawned
    let obstacle = {
        let mut q = app.world_mut().query::<(Entity, &LevelEntity)>();
        q.iter(app.world())
            .find(|(_, e)| e.0 == "obstacle")
            .map(|(e, _)| e)
            .expect("the dam break has an obstacle")
    };
    app.world_mut().entity_mut(obstacle).despawn();
    frames(&mut app, 5);

    // a bad parameter: refused by name, the fluid runs on unchanged
    let root = find::<FluidVolume>(&mut app)[0];
    let good = app.world().get::<FluidVolume>(root).unwrap().clone();
    let mut bad = good.clone();
    bad.params.viscosity = -1.0;
    app.world_mut().entity_mut(root).insert(bad);
    frames(&mut app, 3);
    let s = stats(&app);
    let error = s.error.clone().expect("the bad viscosity was taken");
    assert!(error.contains("viscosity"), "{error}");
    assert!(s.running && s.particles == n, "{s:?}");
    let before = s.time;
    frames(&mut app, 3);
    assert!(stats(&app).time > before, "the fluid stopped");
    // and a spacing that needs a new fluid, also bad
    let mut bad = good.clone();
    bad.params.particle_spacing = 0.0;
    app.world_mut().entity_mut(root).insert(bad);
    frames(&mut app, 3);
    let s = stats(&app);
    assert!(
        s.error
            .as_ref()
            .is_some_and(|e| e.contains("particle_spacing")),
        "{s:?}"
    );
    assert!(s.running && s.particles == n, "{s:?}");
    app.world_mut().entity_mut(root).insert(good);
    frames(&mut app, 3);
    assert!(stats(&app).error.is_none(), "{:?}", stats(&app).error);

    // the camera despawned, and another spawned
    app.world_mut().entity_mut(camera).despawn();
    frames(&mut app, 5);
    let target = app.world().resource::<common::Target>().0.clone();
    app.world_mut().spawn((
        Camera3d::default(),
        Msaa::Off,
        Transform::from_xyz(0.8, 1.0, 2.5).looking_at(Vec3::new(0.8, 0.3, 0.3), Vec3::Y),
        RenderTarget::Image(target.into()),
    ));
    frames(&mut app, 5);

    // the volume despawned: no fluid, no error
    app.world_mut().entity_mut(root).despawn();
    frames(&mut app, 5);
    let s = stats(&app);
    assert!(!s.running && s.error.is_none(), "{s:?}");
}

/// `FluidPace::RealTime` on the real clock: Bevy's virtual time follows
/// what the fluid simulates (however fast the machine), and gets its full
/// speed back once the fluid is gone.
#[test]
fn the_virtual_clock_keeps_the_fluids_pace() {
    let mut app = common::app(&Args {
        frames: Some(u32::MAX),
        width: 160,
        height: 90,
        ..Args::default()
    });
    app.insert_resource(FluidPace::RealTime)
        .insert_resource(bevy::time::TimeUpdateStrategy::Automatic)
        .add_systems(Startup, common::dam_break_scene);
    let mut app = ready(app);
    let virtual_time = |app: &App| app.world().resource::<Time<Virtual>>().elapsed_secs_f64();
    while stats(&app).time == 0.0 {
        frame(&mut app);
    }
    let (v0, f0) = (virtual_time(&app), stats(&app).time);
    frames(&mut app, 40);
    let (v1, f1) = (virtual_time(&app), stats(&app).time);
    let speed = app.world().resource::<Time<Virtual>>().relative_speed();
    eprintln!(
        "virtual clock {:.3} s, fluid {:.3} s over 40 frames; speed {speed:.3}",
        v1 - v0,
        f1 - f0
    );
    // the fluid runs a frame behind the clock, and eases in
    let (dv, df) = (v1 - v0, f1 - f0);
    assert!(
        df > 0.0 && (dv - df).abs() <= 0.25 * dv + 0.05,
        "clock {dv} s, fluid {df} s"
    );
    let root = find::<FluidVolume>(&mut app)[0];
    app.world_mut().entity_mut(root).despawn();
    frames(&mut app, 40);
    let speed = app.world().resource::<Time<Virtual>>().relative_speed();
    assert!((speed - 1.0).abs() < 1e-3, "the clock stayed at {speed}");
}
