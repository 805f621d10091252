use glam::{Quat, Vec3};

use crate::FluidError;

/// The most colliders one fluid takes; their buffer is sized for this.
pub const MAX_COLLIDERS: usize = 64;

/// Initial state of one particle (SI units: m, m/s).
///
/// ```
/// use glam::Vec3;
/// let p = onde_sph::Particle { position: Vec3::new(0.1, 0.2, 0.1), velocity: Vec3::ZERO };
/// assert!(onde_sph::Aabb::new(Vec3::ZERO, Vec3::ONE).contains(p.position));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Particle {
    /// Position (m), inside the container.
    pub position: Vec3,
    /// Velocity (m/s).
    pub velocity: Vec3,
}

/// One particle as read back: state plus the density (kg/m³) and pressure
/// (Pa) of the last sub-step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ParticleState {
    /// Position (m).
    pub position: Vec3,
    /// Velocity (m/s).
    pub velocity: Vec3,
    /// Density ρ (kg/m³).
    pub density: f32,
    /// Pressure (Pa): WCSPH's k max(ρ − ρ0, 0), DFSPH's κρ² of both solves.
    pub pressure: f32,
}

/// The shape of a [`Collider`], in its local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColliderShape {
    /// Oriented box, half sizes along its local axes (m).
    Box {
        /// Half the box's size along each local axis (m), each > 0.
        half_extents: Vec3,
    },
    /// A ball.
    Sphere {
        /// Radius (m), > 0.
        radius: f32,
    },
}

/// A solid the fluid cannot enter. It may move between frames: sub-steps
/// interpolate its centre from `prev_center` to `center`, and `velocity`
/// plus `angular_velocity` × (x − centre) is what the fluid's
/// no-penetration and friction are relative to at x.
///
/// ```
/// use glam::{Quat, Vec3};
/// use onde_sph::{Collider, ColliderShape};
/// let rock = Collider::fixed(ColliderShape::Sphere { radius: 0.1 }, Vec3::new(0.5, 0.1, 0.4), Quat::IDENTITY);
/// assert_eq!(rock.prev_center, rock.center); // at rest
/// // fluid.set_colliders(&[rock])?
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collider {
    /// Its shape, about `center` in the local frame.
    pub shape: ColliderShape,
    /// Centre at the end of the frame (m).
    pub center: Vec3,
    /// Orientation: local axes to world, a unit quaternion.
    pub rotation: Quat,
    /// Centre at the start of the frame (m).
    pub prev_center: Vec3,
    /// Linear velocity (m/s), world frame.
    pub velocity: Vec3,
    /// rad/s, world frame.
    pub angular_velocity: Vec3,
    /// A dynamic body: the fluid's force and torque on it are summed on the
    /// GPU each step ([`crate::Fluid::body_forces`]). Coupled colliders
    /// come first in the list.
    pub coupled: bool,
}

impl Collider {
    /// A collider at rest.
    pub fn fixed(shape: ColliderShape, center: Vec3, rotation: Quat) -> Self {
        Self {
            shape,
            center,
            rotation,
            prev_center: center,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            coupled: false,
        }
    }

    pub(crate) fn validate(&self, index: usize) -> Result<(), FluidError> {
        let bad = |reason: &str| FluidError::InvalidCollider {
            index,
            reason: reason.to_string(),
        };
        let finite = self.center.is_finite()
            && self.prev_center.is_finite()
            && self.velocity.is_finite()
            && self.angular_velocity.is_finite()
            && self.rotation.is_finite();
        if !finite {
            return Err(bad("centre, velocities and rotation must be finite"));
        }
        if (self.rotation.length() - 1.0).abs() > 1e-3 {
            return Err(bad("rotation must be a unit quaternion"));
        }
        match self.shape {
            ColliderShape::Box { half_extents } => {
                if !(half_extents.is_finite() && half_extents.min_element() > 0.0) {
                    return Err(bad("box half extents must be finite and > 0"));
                }
            }
            ColliderShape::Sphere { radius } => {
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(bad("sphere radius must be finite and > 0"));
                }
            }
        }
        Ok(())
    }
}

/// The interaction force: particles within `radius` of the ray from
/// `origin` along `direction` are accelerated away from it (`strength` > 0,
/// push) or towards it (< 0, pull), in m/s², fading linearly to the radius.
///
/// ```
/// use glam::Vec3;
/// // pull the water within 10 cm of a ray looking down -z towards it
/// let pull = onde_sph::Pointer { origin: Vec3::new(0.5, 0.5, 2.0), direction: -Vec3::Z, radius: 0.1, strength: -40.0 };
/// assert!(pull.strength < 0.0);
/// // fluid.set_pointer(Some(pull))? each frame the player holds the button
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pointer {
    /// The ray's start (m).
    pub origin: Vec3,
    /// The ray's direction, non-zero; normalised before use.
    pub direction: Vec3,
    /// Reach from the ray (m), ≥ 0.
    pub radius: f32,
    /// Acceleration on the ray (m/s²): > 0 pushes, < 0 pulls; |strength| ≤ 10 000.
    pub strength: f32,
}
