//! What the examples share: their command line, a windowed or a headless
//! app (`--frames N --screenshot out.png`: no display, a fixed 1/60 s
//! frame, the view rendered into an image and saved), a fly camera and the
//! mouse's push and pull.
#![allow(dead_code)]

use std::path::PathBuf;
use std::time::Duration;

use bevy::app::{AppExit, ScheduleRunnerPlugin};
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::input::mouse::AccumulatedMouseMotion;
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::time::TimeUpdateStrategy;
use bevy::window::{ExitCondition, PrimaryWindow};
use bevy::winit::WinitPlugin;
use onde_bevy::level::{SpawnedLevel, camera_projection, camera_transform};
use onde_bevy::prelude::*;

/// A frame of the headless run (s).
pub const FRAME: f32 = 1.0 / 60.0;

/// The command line.
#[derive(Resource, Clone, Debug)]
pub struct Args {
    /// Frames to run before the screenshot; headless when set.
    pub frames: Option<u32>,
    pub screenshot: Option<PathBuf>,
    pub width: u32,
    pub height: u32,
    /// An HDR camera (Bevy's `Hdr`).
    pub hdr: bool,
    /// MSAA samples: 1 (off) or 4.
    pub msaa: u32,
    pub look: WaterLook,
    /// In a window: quit after this many frames, with their timing.
    pub exit_after: Option<u32>,
}

impl Default for Args {
    fn default() -> Self {
        Self {
            frames: None,
            screenshot: None,
            width: 1280,
            height: 720,
            hdr: false,
            msaa: 1,
            look: WaterLook::Water,
            exit_after: None,
        }
    }
}

const USAGE: &str = "options: --frames N --screenshot out.png --width W --height H --hdr --msaa 1|4 --spheres \
     --exit-after N";

impl Args {
    /// From the process's arguments; a mistake names the option.
    pub fn parse() -> Result<Self, String> {
        Self::from_args(std::env::args().skip(1))
    }

    pub fn from_args(args: impl IntoIterator<Item = String>) -> Result<Self, String> {
        let mut a = Self::default();
        let mut it = args.into_iter();
        let number = |name: &str, v: String, range: std::ops::RangeInclusive<u32>| {
            v.parse::<u32>()
                .ok()
                .filter(|n| range.contains(n))
                .ok_or_else(|| format!("{name}: `{v}` is not a whole number in {range:?}"))
        };
        while let Some(arg) = it.next() {
            let mut value = |name: &str| {
                it.next()
                    .ok_or_else(|| format!("{name} needs a value; {USAGE}"))
            };
            match arg.as_str() {
                "--frames" => {
                    a.frames = Some(number("--frames", value("--frames")?, 1..=1_000_000)?)
                }
                "--screenshot" => a.screenshot = Some(value("--screenshot")?.into()),
                "--width" => a.width = number("--width", value("--width")?, 16..=8192)?,
                "--height" => a.height = number("--height", value("--height")?, 16..=8192)?,
                "--msaa" => {
                    let v = value("--msaa")?;
                    a.msaa = match v.as_str() {
                        "1" => 1,
                        "4" => 4,
                        _ => return Err(format!("--msaa: `{v}` must be 1 or 4")),
                    }
                }
                "--exit-after" => {
                    a.exit_after = Some(number(
                        "--exit-after",
                        value("--exit-after")?,
                        1..=1_000_000,
                    )?)
                }
                "--hdr" => a.hdr = true,
                "--spheres" => a.look = WaterLook::Spheres,
                "--help" | "-h" => return Err(USAGE.into()),
                other => return Err(format!("unknown option `{other}`; {USAGE}")),
            }
        }
        if a.screenshot.is_some() && a.frames.is_none() {
            a.frames = Some(90);
        }
        Ok(a)
    }

    pub fn headless(&self) -> bool {
        self.frames.is_some()
    }
}

/// Onde's shipped levels, read as Bevy assets.
pub fn levels_dir() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../engine/levels").to_string()
}

/// The view's image in a headless run.
#[derive(Resource, Clone)]
pub struct Target(pub Handle<Image>);

/// The screenshot, once taken.
#[derive(Resource, Default)]
pub struct Shot(pub Option<Image>);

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
        .add_systems(Last, capture);
    } else {
        app.add_plugins(DefaultPlugins.set(assets).set(WindowPlugin {
            primary_window: Some(Window {
                title: "Onde in Bevy".into(),
                resolution: (args.width, args.height).into(),
                ..default()
            }),
            ..default()
        }))
        .add_systems(Update, (fly_camera, push_and_pull, exit_after));
    }
    app.add_plugins(OndePlugin::default())
        .insert_resource(args.clone())
        .insert_resource(WaterSettings {
            look: args.look,
            ..default()
        })
        .init_resource::<Shot>()
        .add_systems(Update, camera_to_level);
    app
}

/// Marks the camera the examples fly.
#[derive(Component, Default)]
pub struct FlyCamera {
    yaw: f32,
    pitch: f32,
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

/// WASD to move (Q/E down and up, Shift faster), right button to look.
fn fly_camera(
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    time: Res<Time<Real>>,
    mut cameras: Query<(&mut Transform, &mut FlyCamera)>,
) {
    let dt = time.delta_secs();
    for (mut t, mut fly) in &mut cameras {
        if buttons.pressed(MouseButton::Right) {
            fly.yaw -= 0.003 * motion.delta.x;
            fly.pitch = (fly.pitch - 0.003 * motion.delta.y).clamp(-1.5, 1.5);
            t.rotation = Quat::from_euler(EulerRot::YXZ, fly.yaw, fly.pitch, 0.0);
        }
        let mut d = Vec3::ZERO;
        for (key, dir) in [
            (KeyCode::KeyW, t.forward().as_vec3()),
            (KeyCode::KeyS, t.back().as_vec3()),
            (KeyCode::KeyA, t.left().as_vec3()),
            (KeyCode::KeyD, t.right().as_vec3()),
            (KeyCode::KeyE, Vec3::Y),
            (KeyCode::KeyQ, -Vec3::Y),
        ] {
            if keys.pressed(key) {
                d += dir;
            }
        }
        let speed = if keys.pressed(KeyCode::ShiftLeft) {
            4.0
        } else {
            1.5
        };
        t.translation += d.normalize_or_zero() * speed * dt;
    }
}

/// Left button pushes the water away from the cursor's ray, Ctrl + left
/// pulls it in.
fn push_and_pull(
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    windows: Query<&Window, With<PrimaryWindow>>,
    cameras: Query<(&Camera, &GlobalTransform), With<FlyCamera>>,
    mut pointer: ResMut<FluidPointer>,
) {
    let ray = (|| {
        if !buttons.pressed(MouseButton::Left) {
            return None;
        }
        let cursor = windows.single().ok()?.cursor_position()?;
        let (camera, transform) = cameras.single().ok()?;
        let ray = camera.viewport_to_world(transform, cursor).ok()?;
        let pull = keys.pressed(KeyCode::ControlLeft) || keys.pressed(KeyCode::ControlRight);
        Some(PointerRay {
            origin: ray.origin,
            direction: *ray.direction,
            radius: 0.15,
            strength: if pull { -40.0 } else { 40.0 },
        })
    })();
    if pointer.0 != ray {
        pointer.0 = ray;
    }
}

/// In a window, `--exit-after N`: quits after N frames, logging their wall
/// time and how much the fluid simulated (as Onde's own `--exit-after`).
fn exit_after(
    mut frames: Local<u32>,
    mut started: Local<Option<std::time::Instant>>,
    args: Res<Args>,
    stats: Res<FluidStats>,
    mut exit: MessageWriter<AppExit>,
) {
    let Some(n) = args.exit_after else { return };
    let t0 = *started.get_or_insert_with(std::time::Instant::now);
    *frames += 1;
    if *frames == n {
        let wall = t0.elapsed().as_secs_f64();
        info!(
            "{n} frames drawn in {wall:.1} s, exiting: {:.1} ms per frame, {:.1} fps; the fluid \
             simulated {:.2} s ({:.1} % of real time), {} particles on the {:?}",
            1e3 * wall / n as f64,
            n as f64 / wall,
            stats.time,
            100.0 * stats.time / wall,
            stats.particles,
            stats.sim
        );
        exit.write(AppExit::Success);
    }
}

/// Headless: after `--frames` frames, captures the view; saves it and
/// exits once it arrives.
fn capture(
    mut commands: Commands,
    mut frames: Local<u32>,
    args: Res<Args>,
    target: Option<Res<Target>>,
    shot: Res<Shot>,
    mut exit: MessageWriter<AppExit>,
) {
    *frames += 1;
    let Some(wanted) = args.frames else { return };
    if *frames < wanted {
        return;
    }
    if *frames == wanted
        && let Some(target) = target
    {
        commands.spawn(Screenshot::image(target.0.clone())).observe(
            |captured: On<ScreenshotCaptured>, mut shot: ResMut<Shot>| {
                shot.0 = Some(captured.image.clone());
            },
        );
    }
    let Some(image) = &shot.0 else {
        if *frames > wanted.saturating_add(30) {
            error!("no screenshot arrived");
            exit.write(AppExit::error());
        }
        return;
    };
    if let Some(path) = &args.screenshot {
        match image.clone().try_into_dynamic() {
            Ok(img) => match img.to_rgb8().save(path) {
                Ok(()) => info!("wrote {}", path.display()),
                Err(e) => error!("{}: {e}", path.display()),
            },
            Err(e) => error!("the screenshot could not be converted: {e}"),
        }
    }
    exit.write(AppExit::Success);
}

/// For tests: the app ready to be updated by hand.
pub fn ready(mut app: App) -> App {
    app.finish();
    app.cleanup();
    app
}

/// For tests: one frame; panics if Bevy asked to quit (a render error).
pub fn frame(app: &mut App) {
    app.update();
    if let Some(exit) = app.should_exit() {
        panic!("the app asked to quit: {exit:?}");
    }
}

/// For tests: the view's next frame, as Bevy renders it.
pub fn screenshot(app: &mut App) -> Image {
    let target = app.world().resource::<Target>().0.clone();
    app.world_mut().resource_mut::<Shot>().0 = None;
    app.world_mut().spawn(Screenshot::image(target)).observe(
        |captured: On<ScreenshotCaptured>, mut shot: ResMut<Shot>| {
            shot.0 = Some(captured.image.clone());
        },
    );
    for _ in 0..10 {
        frame(app);
        if let Some(image) = app.world_mut().resource_mut::<Shot>().0.take() {
            return image;
        }
    }
    panic!("no screenshot arrived in 10 frames");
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
