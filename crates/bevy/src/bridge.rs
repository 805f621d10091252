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

/// [`crate::FluidPace::RealTime`]: Bevy's virtual clock slowed at once to
/// the pace the fluid holds, and eased back up to full speed where it
/// keeps up or when the fluid is gone.
pub fn follow_pace(
    bridge: Res<Bridge>,
    pace: Res<FluidPace>,
    mut time: ResMut<Time<Virtual>>,
    mut target: Local<Option<f32>>,
) {
    if *pace != FluidPace::RealTime {
        return;
    }
    if let Some(t) = bridge.lock().pace.take() {
        *target = Some(t);
    }
    let Some(t) = *target else { return };
    let now = time.relative_speed();
    if t < now || (t - now).abs() < 1e-3 {
        // down at once (the clock must not run ahead of the water); there:
        // leave the clock alone until the fluid asks again
        time.set_relative_speed(t);
        *target = None;
    } else {
        time.set_relative_speed(now + 0.25 * (t - now));
    }
}
