//! What the render world hands back to the main world: the fluid's
//! statistics and the bodies' forces, through one shared slot (both worlds
//! hold the same [`Bridge`]).

use std::sync::{Arc, Mutex, MutexGuard};

use bevy::prelude::*;
use onde_sph::BodyForces;

use crate::components::{FluidPace, FluidStats};

/// The shared slot.
#[derive(Resource, Clone, Default)]
pub struct Bridge(Arc<Mutex<Shared>>);

/// What crosses it.
#[derive(Default)]
pub struct Shared {
    /// The newest statistics.
    pub stats: FluidStats,
    /// Body forces not yet taken, oldest first: each with the main-world
    /// entities of the bodies, in the forces' order.
    pub body_forces: Vec<(Vec<Entity>, BodyForces)>,
    /// The fluid's gravity (m/s²) and rest density (kg/m³); zero without a
    /// fluid.
    pub gravity: Vec3,
    pub rest_density: f32,
    /// [`crate::FluidPace::RealTime`]: the speed of Bevy's virtual clock
    /// the fluid keeps up with (0.02–1), from the last frame.
    pub pace: Option<f32>,
}

impl Bridge {
    /// The slot, even if a panic elsewhere poisoned it (the data is plain).
    pub fn lock(&self) -> MutexGuard<'_, Shared> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// First thing in a frame: the newest statistics become [`FluidStats`].
pub fn receive_stats(bridge: Res<Bridge>, mut stats: ResMut<FluidStats>) {
    let shared = bridge.lock();
    if *stats != shared.stats {
        *stats = shared.stats.clone();
    }
}

/// [`crate::FluidPace::RealTime`]: Bevy's virtual clock slowed to the pace
/// the fluid holds (eased, so the speed does not flicker frame to frame),
/// and back to full speed where it keeps up.
pub fn follow_pace(bridge: Res<Bridge>, pace: Res<FluidPace>, mut time: ResMut<Time<Virtual>>) {
    if *pace != FluidPace::RealTime {
        return;
    }
    let Some(target) = bridge.lock().pace.take() else {
        return;
    };
    let now = time.relative_speed();
    let eased = now + 0.25 * (target - now);
    if (eased - now).abs() > 1e-3 {
        time.set_relative_speed(eased);
    }
}
