//! Onde's dam break in Bevy: the shipped level loaded as an asset, a fly
//! camera (WASD, right button to look) and the mouse's push (left button)
//! and pull (Ctrl + left).
//!
//! `cargo +nightly run --release --example dam_break -- --frames 90 --screenshot out.png`
//! runs it headless and writes the view after 90 frames.

mod common;

use bevy::prelude::*;
use onde_bevy::prelude::*;

fn main() -> AppExit {
    let args = match common::Args::parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("dam_break: {e}");
            return AppExit::error();
        }
    };
    let mut app = common::app(&args);
    app.add_systems(Startup, setup);
    app.run()
}

fn setup(
    mut commands: Commands,
    assets: Res<AssetServer>,
    mut images: ResMut<Assets<Image>>,
    args: Res<common::Args>,
) {
    commands.spawn(LevelScene(assets.load("dam_break.ron")));
    common::spawn_light(&mut commands);
    let at = Transform::from_xyz(1.3, 1.2, 2.05).looking_at(Vec3::new(0.8, 0.3, 0.3), Vec3::Y);
    common::spawn_camera(&mut commands, &mut images, &args, at);
}
