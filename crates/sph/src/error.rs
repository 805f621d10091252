use thiserror::Error;

/// Everything that can go wrong building or driving a [`crate::Fluid`].
/// Each variant names what was wrong and what is allowed; nothing is changed
/// when one is returned.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FluidError {
    /// A parameter (of [`crate::FluidParams`], [`crate::FoamSettings`], the
    /// pointer or `ONDE_BACKEND`) is out of its range.
    #[error("parameter `{name}` = {value} is out of range: allowed {allowed}")]
    InvalidParameter {
        /// The parameter's name, e.g. `"particle_spacing"` or `"foam.rate"`.
        name: &'static str,
        /// The value given, as text.
        value: String,
        /// The values allowed, in words.
        allowed: &'static str,
    },
    /// The particle list is empty.
    #[error("no particles: a fluid needs at least one")]
    NoParticles,
    /// More particles than the device's buffers can hold
    /// ([`crate::max_particles_for`]).
    #[error("{count} particles exceed this device's limit of {max}")]
    TooManyParticles {
        /// Particles given.
        count: usize,
        /// The most this device holds.
        max: usize,
    },
    /// A particle (or its external force) is not finite, or lies outside
    /// the container.
    #[error("particle {index}: {reason}")]
    InvalidParticle {
        /// The particle's index in the list given.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// More colliders than [`crate::MAX_COLLIDERS`].
    #[error("{count} colliders exceed the limit of {max}")]
    TooManyColliders {
        /// Colliders given.
        count: usize,
        /// The most allowed, [`crate::MAX_COLLIDERS`].
        max: usize,
    },
    /// A collider is not finite, has a non-unit rotation or an empty shape,
    /// or is coupled but follows an uncoupled one.
    #[error("collider {index}: {reason}")]
    InvalidCollider {
        /// The collider's index in the list given.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// An emitter's field is out of range ([`crate::Emitter::validate`]).
    #[error("emitter {index}: `{field}` {reason}")]
    InvalidEmitter {
        /// The emitter's index in the list given.
        index: usize,
        /// The field at fault, e.g. `"radius"`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A sink box is empty, not finite or outside the container.
    #[error("sink {index}: {reason}")]
    InvalidSink {
        /// The sink's index in the list given.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// External forces given, but not one per particle.
    #[error("{count} external forces given for {expected} particles")]
    ForceCountMismatch {
        /// Forces given.
        count: usize,
        /// Particles in the fluid.
        expected: usize,
    },
    /// The container needs more grid cells (of side h) than
    /// [`crate::MAX_CELLS`].
    #[error(
        "the grid needs {cells} cells (container / h), more than the {max} allowed: enlarge the spacing or shrink the container"
    )]
    GridTooLarge {
        /// Cells the grid would need.
        cells: u64,
        /// The most allowed, [`crate::MAX_CELLS`].
        max: u64,
    },
    /// A device limit is below what this fluid needs.
    #[error("the device lacks `{limit}`: needs {needed}, has {available}")]
    DeviceLimit {
        /// The limit's name in [`wgpu::Limits`].
        limit: &'static str,
        /// The value this fluid needs.
        needed: u64,
        /// The device's value.
        available: u64,
    },
    /// No graphics adapter among the backends asked for.
    #[error(
        "no graphics adapter found ({tried}). Install Debian's `mesa-vulkan-drivers` and `libvulkan1` (Vulkan lavapipe) or `libegl1` with `libgl1-mesa-dri` (OpenGL llvmpipe), or set ONDE_BACKEND to one that exists"
    )]
    NoAdapter {
        /// The backends searched.
        tried: String,
    },
    /// [`crate::Fluid::set_params`] was given a change (spacing, smoothing
    /// ratio, density, container or solver) that only a new fluid can take.
    #[error("changing `{name}` needs a new fluid (the particle mass and the grid depend on it)")]
    NeedsRebuild {
        /// The field that changed, e.g. `"particle_spacing"`.
        name: &'static str,
    },
    /// The adapter refused the device (wgpu's message).
    #[error("device request failed: {0}")]
    RequestDevice(String),
    /// Mapping a buffer for read-back failed (the message says why).
    #[error("GPU read-back failed: {0}")]
    ReadBack(String),
}

pub(crate) fn check_range(
    name: &'static str,
    value: f32,
    lo: f32,
    hi: f32,
    allowed: &'static str,
) -> Result<(), FluidError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(FluidError::InvalidParameter {
            name,
            value: value.to_string(),
            allowed,
        })
    }
}
