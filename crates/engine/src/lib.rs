//! Onde's small first-person engine: levels read from RON files, a scene of
//! entities, a camera, picking and dragging, a renderer that draws into any
//! `TextureView` (window or offscreen), and the winit app around them.
//!
//! The fluid plugs in through [`hook::FluidHook`]: it is told when a level
//! loads, steps once a frame with the scene's colliders, and draws inside
//! the main render pass. Onde's own fluid is [`fluid::SphHook`]; headless
//! runs are in [`headless`].

pub mod app;
pub mod bodies;
pub mod camera;
pub mod fluid;
pub mod game;
pub mod headless;
pub mod hook;
pub mod input;
pub mod level;
pub mod offscreen;
pub mod picking;
pub mod render;
pub mod scene;
pub mod ui;

/// The image crate the offscreen renderer returns its pixels in.
pub use image;

pub use app::{AppOptions, run};
pub use camera::{Camera, Ray};
pub use game::Game;
pub use hook::{FluidHook, FrameInput, InteractionState, Mode, NoFluid};
pub use input::InputState;
pub use level::{
    Body, CameraStart, DEFAULT_LEVEL, EntityDesc, Level, LevelError, MeshKind, available_levels,
    load_level, resolve_level,
};
pub use offscreen::{Offscreen, render_game, render_to_png};
pub use picking::{Drag, pick};
pub use render::{DEPTH_FORMAT, FrameContext, Renderer};
pub use scene::{Entity, EntityId, Scene};
