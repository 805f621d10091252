//! Onde's answer to the frame of lag between a body and the fluid, for one
//! body, in terms any rigid-body engine can apply: the force held between
//! read-backs ([`HeldForce`]) and what to add to the body each frame
//! ([`Coupled::push`]: an added mass, the fluid's force less the added
//! mass's weight, and the damping the delay took). `Bodies` applies it to
//! its own rapier world; `onde-bevy` applies it through bevy_rapier.

use glam::{Quat, Vec3};
use onde_sph::BodyImpulse;
use rapier3d::glamx;
use rapier3d::prelude::*;

use super::shapes::waterplane;
use crate::level::MeshKind;

/// Standard gravity (m/s²): the scale of the fluid's force at which a body
/// counts as wholly wet, in a level with weaker gravity or none too.
const STANDARD_GRAVITY: f32 = 9.81;

/// The fluid's force on one body, held until the next read-back: the mean
/// over the newest frame read back and the one before. The fluid's answer
/// to a body's motion is a frame late, and a light body (a plank of 250
/// kg/m³) rang at two frames' period, ±5 cm/s for ever, under the last
/// frame's force alone.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldForce {
    /// Force (N) and torque (N m) acting until the next read-back.
    pub force: Vec3,
    pub torque: Vec3,
    /// How far behind the body the held force is (s): half the two frames
    /// it averages (each frame's impulse is its sweep's, centred half a
    /// frame back).
    pub lag: f32,
    /// The frame read back before, and the time it covered (s); `None`
    /// until the first one arrives, and until then the body waits.
    previous: Option<(BodyImpulse, f32)>,
}

impl HeldForce {
    /// Takes in the impulse of a frame `simulated` seconds long.
    pub fn receive(&mut self, now: BodyImpulse, simulated: f32) {
        if simulated <= 0.0 || !simulated.is_finite() {
            return;
        }
        let (before, before_time) = self.previous.unwrap_or_default();
        let time = simulated + before_time;
        self.force = (now.impulse + before.impulse) / time;
        self.torque = (now.angular_impulse + before.angular_impulse) / time;
        self.lag = 0.5 * time;
        self.previous = Some((now, simulated));
    }

    /// Whether the fluid has answered yet.
    pub fn ready(&self) -> bool {
        self.previous.is_some()
    }
}

/// A body as the coupling sees it: its own mass properties, volume and
/// shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupled {
    /// Its own mass (kg), centre of mass, principal moments of inertia and
    /// their frame, in the body.
    pub own: f32,
    pub com: Vec3,
    pub moments: Vec3,
    pub frame: Quat,
    /// Its volume (m³) and shape.
    pub volume: f32,
    pub shape: MeshKind,
}

/// What to give the body this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Push {
    /// The water it carries along (kg), added to its mass, with
    /// `added_mass / own` of its moments of inertia.
    pub added_mass: f32,
    /// Force to apply (N): the fluid's, less gravity's pull on the added
    /// mass (that water floats), plus the lag's damping.
    pub force: Vec3,
    /// Torque to apply (N m).
    pub torque: Vec3,
    /// The lag's damping force alone (N): the fluid never feels it, so the
    /// momentum budget counts it.
    pub lag_force: Vec3,
}

impl Coupled {
    /// A box or a ball of `density` (kg/m³), as rapier weighs it; `None`
    /// for a plane.
    pub fn new(shape: MeshKind, density: f32) -> Option<Self> {
        let collider = match shape {
            MeshKind::Box { half_extents: h } => ColliderBuilder::cuboid(h.x, h.y, h.z),
            MeshKind::Sphere { radius } => ColliderBuilder::ball(radius),
            MeshKind::Plane { .. } => return None,
        };
        Some(Self::from_mass(
            collider.density(density).build().mass_properties(),
            density,
            shape,
        ))
    }

    /// From rapier's mass properties of the body's collider.
    pub fn from_mass(own: MassProperties, density: f32, shape: MeshKind) -> Self {
        let g = |a: glamx::Vec3| Vec3::from_array(a.to_array());
        Self {
            own: own.mass(),
            com: g(own.local_com),
            moments: g(own.principal_inertia()),
            frame: Quat::from_array(own.principal_inertia_local_frame.to_array()),
            volume: own.mass() / density,
            shape,
        }
    }

    /// This frame's push for a body at `rotation` moving at `velocity`,
    /// under the fluid's `held` force, frames of `dt` seconds.
    ///
    /// The water a light body pushes can outweigh it (under the harbour's
    /// planks, about three times their mass), and the fluid answers a frame
    /// late: a plank falling into the water at 0.45 m/s was sent back up at
    /// 0.96 m/s, and bounced on for seconds. So the body moves with an
    /// added mass m_a = ρ0 V w, where V is its volume and w = |F| / (ρ0 V g)
    /// (at most 1) is how wet the held force F says it is: w = 0 in the
    /// air, its submerged share when it floats at rest, 1 under water or in
    /// a slam. Gravity acts on its own mass only. The held force is also
    /// the buoyancy of where the body was `lag` ago, and a spring that pulls
    /// towards where the body was feeds its bobbing (a delayed restoring
    /// force −K x(t − τ) is −K x + K τ v: negative damping K τ): the push
    /// adds back the K τ v the delay took, K = ρ0 |g| A the buoyancy's
    /// stiffness at the waterline, at most what stops the body within the
    /// frame.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &self,
        held: &HeldForce,
        rotation: Quat,
        velocity: Vec3,
        gravity: Vec3,
        rest_density: f32,
        dt: f32,
    ) -> Push {
        let force = held.force;
        let wet_scale = gravity.length().max(STANDARD_GRAVITY);
        let displaced = rest_density * self.volume;
        let wet = force.length() / (displaced * wet_scale);
        let wet = if wet.is_finite() { wet.min(1.0) } else { 0.0 };
        let added_mass = wet * displaced;
        // how much of it is under water, from the held force's share of its
        // whole buoyancy (w above is scaled to at least 9.81 m/s², and
        // counts drag in any direction)
        let down = gravity.normalize_or_zero();
        let afloat = -force.dot(down) / (displaced * gravity.length());
        let afloat = if afloat.is_finite() {
            afloat.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let stiffness =
            rest_density * gravity.length() * waterplane(self.shape, rotation, down, afloat);
        let mass = self.own + added_mass;
        let damping = (stiffness * held.lag).min(mass / dt);
        let lag_force = -damping * velocity.dot(down) * down;
        Push {
            added_mass,
            force: force - added_mass * gravity + lag_force,
            torque: held.torque,
            lag_force,
        }
    }
}
