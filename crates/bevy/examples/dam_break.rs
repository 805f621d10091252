//! Onde's dam break in Bevy: the shipped level loaded as an asset, a fly
//! camera (WASD, right button to look) and the mouse's push (left button)
//! and pull (Ctrl + left).
//!
//! `cargo +nightly run --release --features rapier --example dam_break -- --frames 90 --screenshot out.png`
//! runs it headless and writes the view after 90 frames.

mod common;

use bevy::prelude::*;

fn main() -> AppExit {
    let args = match common::Args::parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("dam_break: {e}");
            return AppExit::error();
        }
    };
    let mut app = common::app(&args);
    // with bevy_rapier the ball floats; without it, it stands as a collider
    #[cfg(feature = "rapier")]
    common::add_rapier(&mut app);
    app.add_systems(Startup, common::dam_break_scene);
    app.run()
}
