//! The render shaders, one registry for every render pipeline: each file
//! under `shaders/render/` composed with the prelude it needs, the way
//! `onde_sph::shaders` composes the compute kernels. File name = pipeline
//! label: `render::mesh` lives in `shaders/render/mesh.wgsl`.

pub use onde_sph::shaders::Kernel as Shader;

use onde_sph::{shader_file as render_shader, wgsl as shader};

/// The camera uniform and the full-screen triangle.
pub const COMMON: &str = shader!("render/common.wgsl");
/// [`COMMON`], then one entity's uniform and the mesh vertex.
pub const OBJECT_COMMON: &str = concat!(
    shader!("render/common.wgsl"),
    "\n",
    shader!("render/object.wgsl")
);
/// [`COMMON`], then the fluid surface's view, its distance encoding and the
/// scene depth's type (see [`crate::fluid::surface::composed_for`]).
pub const FLUID_COMMON: &str = concat!(
    shader!("render/common.wgsl"),
    "\n",
    shader!("render/fluid_common.wgsl")
);
/// Shared files and what each must be composed as to stand alone.
pub const PRELUDES: &[(&str, &str)] = &[
    ("render/common.wgsl", COMMON),
    ("render/object.wgsl", OBJECT_COMMON),
    ("render/fluid_common.wgsl", FLUID_COMMON),
];

pub const SKY: Shader = render_shader!("render::sky", "render/sky.wgsl", COMMON);
pub const BACKDROP: Shader = render_shader!("render::backdrop", "render/backdrop.wgsl", COMMON);
pub const MESH: Shader = render_shader!("render::mesh", "render/mesh.wgsl", OBJECT_COMMON);
pub const OUTLINE: Shader = render_shader!("render::outline", "render/outline.wgsl", OBJECT_COMMON);
pub const LINES: Shader = render_shader!("render::lines", "render/lines.wgsl", COMMON);
pub const PARTICLES: Shader = render_shader!("render::particles", "render/particles.wgsl", COMMON);
pub const FLUID_SPLAT: Shader = render_shader!(
    "render::fluid_splat",
    "render/fluid_splat.wgsl",
    FLUID_COMMON
);
pub const FLUID_FILTER: Shader = render_shader!(
    "render::fluid_filter",
    "render/fluid_filter.wgsl",
    FLUID_COMMON
);
pub const FLUID_NORMALS: Shader = render_shader!(
    "render::fluid_normals",
    "render/fluid_normals.wgsl",
    FLUID_COMMON
);
pub const FLUID_COMPOSITE: Shader = render_shader!(
    "render::fluid_composite",
    "render/fluid_composite.wgsl",
    FLUID_COMMON
);
pub const FLUID_FOAM: Shader =
    render_shader!("render::fluid_foam", "render/fluid_foam.wgsl", FLUID_COMMON);

/// Every render shader.
pub const ALL: &[Shader] = &[
    SKY,
    BACKDROP,
    MESH,
    OUTLINE,
    LINES,
    PARTICLES,
    FLUID_SPLAT,
    FLUID_FILTER,
    FLUID_NORMALS,
    FLUID_COMPOSITE,
    FLUID_FOAM,
];
