//! Onde's real-time SPH fluid in Bevy.
//!
//! [`OndePlugin`] runs an `onde-sph` fluid on Bevy's own `RenderDevice` and
//! `RenderQueue` and draws it, with `onde-water`'s screen-space surface,
//! into every 3D camera's view:
//! - the main world holds a [`FluidVolume`] (container, starting blocks,
//!   parameters in SI units), [`FluidCollider`]s on any entity with a
//!   `Transform`, [`FluidBody`]s (feature `rapier`: bevy_rapier bodies that
//!   float), the [`FluidPointer`] and the [`WaterSettings`];
//! - they are extracted into the render world each frame, where the fluid
//!   is made or changed, and stepped by Bevy's virtual clock in the
//!   `RenderGraph` schedule before the cameras draw;
//! - each `Core3d` view draws the water after its transparent pass, from
//!   its own depth and colour (HDR or not, MSAA or not);
//! - what the fluid reports comes back as [`FluidStats`] a frame or two
//!   later, without a stall; the bodies' forces likewise.
//!
//! Onde's RON levels load as [`OndeLevel`] assets; a [`LevelScene`] spawns
//! one. On a software rasterizer (lavapipe, llvmpipe) the sub-steps run on
//! Onde's CPU backend ([`onde_sph::Sim::Auto`]) and the drawing stays on
//! Bevy's device.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use onde_bevy::prelude::*;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, OndePlugin::default()))
//!     .add_systems(Startup, |mut commands: Commands, assets: Res<AssetServer>| {
//!         commands.spawn(LevelScene(assets.load("dam_break.ron")));
//!         commands.spawn((Camera3d::default(),
//!             Transform::from_xyz(1.3, 1.2, 2.05).looking_at(Vec3::new(0.8, 0.3, 0.3), Vec3::Y)));
//!     })
//!     .run();
//! ```

#![warn(missing_docs)]

use bevy::core_pipeline::core_3d::main_transparent_pass_3d;
use bevy::core_pipeline::schedule::camera_driver;
use bevy::core_pipeline::{Core3d, Core3dSystems};
use bevy::prelude::*;
use bevy::render::renderer::{RenderGraph, RenderGraphSystems};
use bevy::render::{ExtractSchedule, Render, RenderApp, RenderSystems};

#[cfg(feature = "rapier")]
pub mod bodies;
mod bridge;
mod components;
mod convert;
mod extract;
pub mod level;
mod motion;
mod probe;
mod simulate;
mod water;

pub use components::{
    ColliderMotion, FluidBody, FluidCollider, FluidPace, FluidPointer, FluidShape, FluidStats,
    FluidVolume, PointerRay, WaterLook, WaterSettings,
};
pub use level::{LevelScene, OndeLevel};
pub use onde_sph::{self, Aabb, FluidParams, Sim};
pub use probe::{DensityReport, report as density_report};
pub use water::water_projection;

/// A box of Onde's from two corners in Bevy's types (m).
pub fn aabb(min: Vec3, max: Vec3) -> Aabb {
    Aabb::new(convert::to_onde(min), convert::to_onde(max))
}

/// What a Bevy app needs: `use onde_bevy::prelude::*;`.
pub mod prelude {
    pub use crate::{
        Aabb, FluidBody, FluidCollider, FluidPace, FluidParams, FluidPointer, FluidShape,
        FluidStats, FluidVolume, LevelScene, OndeLevel, OndePlugin, PointerRay, Sim, WaterLook,
        WaterSettings, aabb,
    };
}

/// Runs the fluid of a [`FluidVolume`] and draws it in every 3D view. Add
/// it after Bevy's `DefaultPlugins` (it needs the render app).
#[derive(Clone, Copy, Debug)]
pub struct OndePlugin {
    /// Where the sub-steps run: [`Sim::Auto`] (the default, or `ONDE_SIM`)
    /// picks Onde's CPU backend on a software rasterizer and the GPU
    /// elsewhere.
    pub sim: Sim,
}

impl Default for OndePlugin {
    fn default() -> Self {
        let sim = Sim::from_env().unwrap_or_else(|e| {
            log::warn!("onde: {e}; the fluid runs where `auto` picks");
            Sim::Auto
        });
        Self { sim }
    }
}

impl Plugin for OndePlugin {
    fn build(&self, app: &mut App) {
        let bridge = bridge::Bridge::default();
        app.init_resource::<FluidPointer>()
            .init_resource::<FluidStats>()
            .init_resource::<WaterSettings>()
            .init_resource::<FluidPace>()
            .insert_resource(bridge.clone())
            .init_asset::<OndeLevel>()
            .init_asset_loader::<level::LevelLoader>()
            .add_systems(PreUpdate, (bridge::receive_stats, bridge::follow_pace))
            .add_systems(Update, level::spawn_levels)
            .add_systems(
                PostUpdate,
                (
                    motion::track_motion.after(TransformSystems::Propagate),
                    motion::bindable_depth,
                ),
            );
        #[cfg(feature = "rapier")]
        bodies::build(app);
        let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
            warn!("onde: OndePlugin added without a render app: the fluid will not run");
            return;
        };
        render_app
            .insert_resource(bridge)
            .insert_resource(simulate::FluidRender::new(self.sim))
            .init_resource::<extract::ExtractedFluid>()
            .init_resource::<water::ViewWaters>()
            .add_systems(ExtractSchedule, extract::extract_fluid)
            .add_systems(
                Render,
                (
                    simulate::prepare_fluid.in_set(RenderSystems::Prepare),
                    water::forget_views.in_set(RenderSystems::Cleanup),
                ),
            )
            .add_systems(
                RenderGraph,
                (
                    simulate::step_fluid
                        .in_set(RenderGraphSystems::Render)
                        .before(camera_driver),
                    simulate::after_submit.in_set(RenderGraphSystems::Finish),
                ),
            )
            .add_systems(
                Core3d,
                water::draw_water
                    .after(main_transparent_pass_3d)
                    .in_set(Core3dSystems::MainPass),
            );
    }
}
