//! Crates and a ball dropped into a pool, floating with bevy_rapier: a
//! plank of 500 kg/m³ floats half under, one of 250 a quarter, a ball of
//! 700 most of the way. Fly camera (WASD, right button to look), push
//! (left button) and pull (Ctrl + left).
//!
//! `cargo +nightly run --release --features rapier --example floating -- --frames 240 --screenshot out.png`

mod common;

use bevy::prelude::*;
use onde_bevy::prelude::*;

fn main() -> AppExit {
    let args = match common::Args::parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("floating: {e}");
            return AppExit::error();
        }
    };
    let mut app = common::app(&args);
    common::add_rapier(&mut app);
    app.add_systems(Startup, setup);
    app.run()
}

/// The pool: 1.2 × 0.7 m, 0.28 m of water, walls of glass-blue boxes.
fn pool() -> FluidVolume {
    FluidVolume::new(
        FluidParams {
            particle_spacing: 0.035,
            viscosity: 1.0,
            container: aabb(Vec3::new(-0.6, 0.0, -0.35), Vec3::new(0.6, 0.7, 0.35)),
            ..default()
        },
        vec![aabb(
            Vec3::new(-0.6, 0.0, -0.35),
            Vec3::new(0.6, 0.28, 0.35),
        )],
    )
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut images: ResMut<Assets<Image>>,
    args: Res<common::Args>,
) {
    commands.spawn(pool());
    let mut block = |size: Vec3, at: Vec3, color: Color| {
        commands.spawn((
            Mesh3d(meshes.add(Cuboid::from_size(size))),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: color,
                perceptual_roughness: 0.9,
                ..default()
            })),
            Transform::from_translation(at),
        ));
    };
    let wall = Color::srgb(0.55, 0.62, 0.68);
    block(
        Vec3::new(8.0, 0.02, 8.0),
        Vec3::new(0.0, -0.03, 0.0),
        Color::srgb(0.25, 0.27, 0.25),
    );
    block(
        Vec3::new(1.28, 0.04, 0.78),
        Vec3::new(0.0, -0.02, 0.0),
        Color::srgb(0.35, 0.62, 0.78),
    );
    block(
        Vec3::new(1.28, 0.5, 0.04),
        Vec3::new(0.0, 0.25, -0.37),
        wall,
    );
    block(
        Vec3::new(0.04, 0.5, 0.78),
        Vec3::new(-0.62, 0.25, 0.0),
        wall,
    );
    block(Vec3::new(0.04, 0.5, 0.78), Vec3::new(0.62, 0.25, 0.0), wall);
    let crate_color = Color::srgb(0.55, 0.38, 0.2);
    let spin = |deg: f32| Quat::from_rotation_y(deg.to_radians());
    common::floating_body(
        &mut commands,
        &mut meshes,
        &mut materials,
        FluidShape::Cuboid {
            half_extents: Vec3::new(0.14, 0.06, 0.1),
        },
        500.0,
        Transform::from_xyz(-0.3, 0.5, 0.0).with_rotation(spin(20.0)),
        crate_color,
    );
    common::floating_body(
        &mut commands,
        &mut meshes,
        &mut materials,
        FluidShape::Cuboid {
            half_extents: Vec3::new(0.1, 0.05, 0.08),
        },
        250.0,
        Transform::from_xyz(0.1, 0.6, 0.1).with_rotation(spin(-35.0)),
        Color::srgb(0.75, 0.6, 0.35),
    );
    common::floating_body(
        &mut commands,
        &mut meshes,
        &mut materials,
        FluidShape::Sphere { radius: 0.08 },
        700.0,
        Transform::from_xyz(0.35, 0.55, -0.12),
        Color::srgb(0.85, 0.75, 0.15),
    );
    common::spawn_light(&mut commands);
    let at = Transform::from_xyz(0.0, 0.95, 1.45).looking_at(Vec3::new(0.0, 0.2, 0.0), Vec3::Y);
    common::spawn_camera(&mut commands, &mut images, &args, at);
}
