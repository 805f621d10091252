//! What the examples share: their command line (`args.rs`), a windowed or
//! a headless app (`--frames N --screenshot out.png`: no display, a fixed
//! 1/60 s frame, the view rendered into an image and saved: `headless.rs`),
//! a fly camera and the mouse's push and pull (`controls.rs`).
#![allow(dead_code)]

mod args;
mod controls;
mod headless;

use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use onde_bevy::level::{SpawnedLevel, camera_projection, camera_transform};
use onde_bevy::prelude::*;

pub use args::Args;
// each example and test uses some of these
#[allow(unused_imports)]
pub use headless::{FRAME, Shot, Target, frame, ready, screenshot};

/// Onde's shipped levels, read as Bevy assets.
pub fn levels_dir() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../engine/levels").to_string()
}

/// A windowed app, or a headless one for `--frames`.
pub fn app(args: &Args) -> App {
    let mut app = App::new();
    let assets = AssetPlugin {
        file_path: levels_dir(),
        ..default()
    };
    if args.headless() {
        app.add_plugins(
            DefaultPlugins
                .set(assets)
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                .disable::<WinitPlugin>(),
        )
        .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO))
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
            FRAME,
        )))
        .insert_resource(FluidPace::Exact)
        .add_systems(Last, headless::capture);
    } else {
        app.add_plugins(DefaultPlugins.set(assets).set(WindowPlugin {
            primary_window: Some(Window {
                title: "Onde in Bevy".into(),
                resolution: (args.width, args.height).into(),
                ..default()
            }),
            ..default()
        }))
        .add_systems(
            Update,
            (
                controls::fly_camera,
                controls::push_and_pull,
                controls::exit_after,
            ),
        );
    }
    app.add_plugins(OndePlugin::default())
        .insert_resource(args.clone())
        .insert_resource(WaterSettings {
            look: args.look,
            ..default()
        })
        .init_resource::<Shot>()
        .add_systems(Update, camera_to_level);
    if args.no_fluid {
        app.add_systems(PostUpdate, strip_fluid);
    }
    if args.unlit {
        app.add_systems(PostUpdate, unlit);
    }
    app
}

/// Marks the camera the examples fly.
#[derive(Component, Default)]
pub struct FlyCamera {
    pub yaw: f32,
    pub pitch: f32,
}

/// The camera: into the window, or into an image in a headless run.
pub fn spawn_camera(
    commands: &mut Commands,
    images: &mut Assets<Image>,
    args: &Args,
    at: Transform,
) {
    let (yaw, pitch, _) = at.rotation.to_euler(EulerRot::YXZ);
    let mut camera = commands.spawn((
        Camera3d::default(),
        camera_projection(),
        // Onde's own window shows plain sRGB (and Bevy's default tonemapper
        // needs the `tonemapping_luts` feature)
        Tonemapping::None,
        at,
        FlyCamera { yaw, pitch },
        if args.msaa > 1 {
            Msaa::Sample4
        } else {
            Msaa::Off
        },
    ));
    if args.hdr {
        camera.insert(bevy::camera::Hdr);
    }
    if args.headless() {
        let mut image =
            Image::new_target_texture(args.width, args.height, TextureFormat::Rgba8UnormSrgb, None);
        image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
        let handle = images.add(image);
        camera.insert(RenderTarget::Image(handle.clone().into()));
        commands.insert_resource(Target(handle));
    }
}

/// The shipped dam break as an asset, lit, seen from where the level puts
/// its camera.
pub fn dam_break_scene(
    mut commands: Commands,
    assets: Res<AssetServer>,
    mut images: ResMut<Assets<Image>>,
    args: Res<Args>,
) {
    commands.spawn(LevelScene(assets.load("dam_break.ron")));
    spawn_light(&mut commands);
    let at = Transform::from_xyz(1.3, 1.2, 2.05).looking_at(Vec3::new(0.8, 0.3, 0.3), Vec3::Y);
    spawn_camera(&mut commands, &mut images, &args, at);
}

/// Sun, sky light and a clear colour like Onde's own window.
pub fn spawn_light(commands: &mut Commands) {
    commands.spawn((
        DirectionalLight {
            illuminance: 2_500.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(0.45, 0.85, 0.55).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 250.0,
        ..default()
    });
    commands.insert_resource(ClearColor(Color::srgb(0.55, 0.7, 0.9)));
}

/// `--no-fluid`: the level's scene without its fluid.
fn strip_fluid(mut commands: Commands, volumes: Query<Entity, With<FluidVolume>>) {
    for e in &volumes {
        commands.entity(e).remove::<FluidVolume>();
    }
}

/// `--unlit`: every new material drawn without lighting.
fn unlit(
    added: Query<&MeshMaterial3d<StandardMaterial>, Added<MeshMaterial3d<StandardMaterial>>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for handle in &added {
        if let Some(mut m) = materials.get_mut(&handle.0) {
            m.unlit = true;
        }
    }
}

/// Puts the camera where a level says it starts, once the level spawned.
fn camera_to_level(
    levels: Query<&SpawnedLevel, Added<SpawnedLevel>>,
    mut cameras: Query<(&mut Transform, &mut FlyCamera)>,
) {
    for level in &levels {
        for (mut transform, mut fly) in &mut cameras {
            *transform = camera_transform(&level.0);
            let (yaw, pitch, _) = transform.rotation.to_euler(EulerRot::YXZ);
            (fly.yaw, fly.pitch) = (yaw, pitch);
        }
    }
}

/// A box or ball that floats: mesh, bevy_rapier body, fluid collider and
/// the fluid's push.
#[cfg(feature = "rapier")]
pub fn floating_body(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    shape: FluidShape,
    density: f32,
    at: Transform,
    color: Color,
) -> Entity {
    use bevy_rapier3d::prelude::{Ccd, Collider, ColliderMassProperties, Friction, RigidBody};
    let (mesh, collider) = match shape {
        FluidShape::Cuboid { half_extents: h } => (
            meshes.add(Cuboid::from_size(2.0 * h)),
            Collider::cuboid(h.x, h.y, h.z),
        ),
        FluidShape::Sphere { radius } => (
            meshes.add(Sphere::new(radius).mesh().uv(32, 18)),
            Collider::ball(radius),
        ),
        FluidShape::Plane { .. } => panic!("a plane does not float"),
    };
    commands
        .spawn((
            Mesh3d(mesh),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: color,
                perceptual_roughness: 0.8,
                ..default()
            })),
            at,
            RigidBody::Dynamic,
            collider,
            ColliderMassProperties::Density(density),
            Friction::coefficient(0.6),
            Ccd::enabled(),
            FluidCollider(shape),
            FluidBody { density },
        ))
        .id()
}

/// Bevy_rapier stepping as Onde's bodies do: Bevy's virtual clock, steps
/// of 1/240 s at 60 frames a second, gravity the fluid's.
#[cfg(feature = "rapier")]
pub fn add_rapier(app: &mut App) {
    use bevy_rapier3d::prelude::*;
    app.add_plugins(RapierPhysicsPlugin::<NoUserData>::default())
        .insert_resource(TimestepMode::Variable {
            max_dt: 1.0 / 15.0,
            time_scale: 1.0,
            substeps: 4,
        });
}
