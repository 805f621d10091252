use thiserror::Error;

/// Everything that can go wrong building or driving a [`crate::Fluid`].
/// Each variant names what was wrong and what is allowed; nothing is changed
/// when one is returned.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FluidError {
    #[error("parameter `{name}` = {value} is out of range: allowed {allowed}")]
    InvalidParameter {
        name: &'static str,
        value: String,
        allowed: &'static str,
    },
    #[error("no particles: a fluid needs at least one")]
    NoParticles,
    #[error("{count} particles exceed this device's limit of {max}")]
    TooManyParticles { count: usize, max: usize },
    #[error("particle {index}: {reason}")]
    InvalidParticle { index: usize, reason: String },
    #[error("{count} colliders exceed the limit of {max}")]
    TooManyColliders { count: usize, max: usize },
    #[error("collider {index}: {reason}")]
    InvalidCollider { index: usize, reason: String },
    #[error("{count} external forces given for {expected} particles")]
    ForceCountMismatch { count: usize, expected: usize },
    #[error(
        "the grid needs {cells} cells (container / h), more than the {max} allowed: enlarge the spacing or shrink the container"
    )]
    GridTooLarge { cells: u64, max: u64 },
    #[error("the device lacks `{limit}`: needs {needed}, has {available}")]
    DeviceLimit {
        limit: &'static str,
        needed: u64,
        available: u64,
    },
    #[error(
        "no graphics adapter found ({tried}). Install Debian's `mesa-vulkan-drivers` and `libvulkan1` (Vulkan lavapipe) or `libegl1` with `libgl1-mesa-dri` (OpenGL llvmpipe), or set ONDE_BACKEND to one that exists"
    )]
    NoAdapter { tried: String },
    #[error("changing `{name}` needs a new fluid (the particle mass and the grid depend on it)")]
    NeedsRebuild { name: &'static str },
    #[error("device request failed: {0}")]
    RequestDevice(String),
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
