//! The water's shaders, one per pass, each composed after
//! `shaders/water/common.wgsl` (the view uniform, the distance encoding,
//! the scene depth's type) and onde-gpu's full-screen triangle.

use onde_gpu::shader::Kernel as Shader;
use onde_gpu::{shader_file as water_shader, with_fullscreen};

/// The full-screen triangle, then the water's view, its distance encoding
/// and the scene depth's type (see [`crate::composed_for`]).
pub const COMMON: &str = with_fullscreen!("water/common.wgsl");

/// Shared files and what each must be composed as to stand alone.
pub const PRELUDES: &[(&str, &str)] = &[("water/common.wgsl", COMMON)];

/// The particles as spheres (distance) and soft footprints (thickness).
pub const SPLAT: Shader = water_shader!("water::splat", "water/splat.wgsl", COMMON);
/// The narrow-range filter.
pub const FILTER: Shader = water_shader!("water::filter", "water/filter.wgsl", COMMON);
/// The normals of the filtered surface.
pub const NORMALS: Shader = water_shader!("water::normals", "water/normals.wgsl", COMMON);
/// The water over the scene: refraction, absorption, Fresnel, sun.
pub const COMPOSITE: Shader = water_shader!("water::composite", "water/composite.wgsl", COMMON);
/// The diffuse particles as sprites.
pub const FOAM: Shader = water_shader!("water::foam", "water/foam.wgsl", COMMON);

/// Every shader of the crate.
pub const ALL: &[Shader] = &[SPLAT, FILTER, NORMALS, COMPOSITE, FOAM];
