//! The engine's render shaders, one registry for every pipeline of its
//! main pass: each file under `crates/engine/shaders/render/` composed with
//! the prelude it needs, the way `onde_sph::shaders` composes the compute
//! kernels (the water's are `onde_water::shaders`). File name = pipeline
//! label: `render::mesh` lives in `shaders/render/mesh.wgsl`.

pub use onde_gpu::Kernel as Shader;

use onde_gpu::{shader_file as render_shader, wgsl as shader, with_fullscreen};

/// The full-screen triangle, then the camera uniform.
pub const COMMON: &str = with_fullscreen!("render/common.wgsl");
/// [`COMMON`], then one entity's uniform and the mesh vertex.
pub const OBJECT_COMMON: &str = concat!(
    with_fullscreen!("render/common.wgsl"),
    "\n",
    shader!("render/object.wgsl")
);
/// Shared files and what each must be composed as to stand alone.
pub const PRELUDES: &[(&str, &str)] = &[
    ("render/common.wgsl", COMMON),
    ("render/object.wgsl", OBJECT_COMMON),
];

pub const SKY: Shader = render_shader!("render::sky", "render/sky.wgsl", COMMON);
pub const BACKDROP: Shader = render_shader!("render::backdrop", "render/backdrop.wgsl", COMMON);
pub const MESH: Shader = render_shader!("render::mesh", "render/mesh.wgsl", OBJECT_COMMON);
pub const OUTLINE: Shader = render_shader!("render::outline", "render/outline.wgsl", OBJECT_COMMON);
pub const LINES: Shader = render_shader!("render::lines", "render/lines.wgsl", COMMON);
pub const PARTICLES: Shader = render_shader!("render::particles", "render/particles.wgsl", COMMON);
/// Every render shader.
pub const ALL: &[Shader] = &[SKY, BACKDROP, MESH, OUTLINE, LINES, PARTICLES];
