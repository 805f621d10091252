//! The SPH fluid inside the game: built from each level ([`build`]),
//! stepped and drawn by the hook ([`hook::SphHook`]), tuned from its panel
//! (`panel`), drawn as a screen-space water surface (`onde_water`, as any
//! embedder draws it) or as lit spheres ([`spheres`]).

pub mod budget;
pub mod build;
pub mod color;
pub mod controls;
pub mod hook;
mod panel;
pub mod pour;
pub mod spheres;

pub use budget::{SubstepBudget, substep_ms};
pub use build::{FluidOptions, build_fluid, fill_blocks, level_fluid, relaxed_fluid};
pub use color::ColorMode;
pub use controls::{Controls, FrameTimes};
pub use hook::{SphHook, pointer_force};
