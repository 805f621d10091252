//! Levels: RON data files describing the fluid container, the fluid, the
//! blocks of particles it starts as, the entities and where the camera
//! starts. The shipped ones (`levels/`) are embedded in the binary; folders
//! named by `--levels-dir` or `ONDE_LEVELS` add to them or override them.
//! See `docs/levels.md` for the format.

use std::path::Path;

use glam::Vec3;
use onde_sph::{Aabb, Emitter, FluidParams, MAX_COLLIDERS, OpenFaces, Particle};
use serde::{Deserialize, Serialize};

mod error;
mod library;

use error::is_unprintable;
pub use error::{LevelError, printable, shown};
pub use library::{
    BUILTIN_LEVELS, BUILTIN_PREFIX, DEFAULT_LEVEL, LevelEntry, MAX_LEVEL_BYTES, available_levels,
    builtin_path, level_dirs, level_entries, load_level, resolve_level, set_level_dirs,
};

/// The fastest a level may start a body (m/s).
pub const MAX_BODY_SPEED: f32 = 50.0;

/// Most particles a level may ask for (a guard against a typo in a spacing).
pub const MAX_LEVEL_PARTICLES: usize = 2_000_000;

/// The largest coordinate a level may use (m): past it f32 spacing is
/// coarser than a particle and the view is lost.
pub const MAX_COORDINATE: f32 = 1.0e4;
/// The largest angle a level may give (degrees).
pub const MAX_DEGREES: f32 = 3600.0;
/// The longest name a level or entity may have (characters).
pub const MAX_NAME_CHARS: usize = 200;

/// Names are printed and shown in the window title: no control characters
/// (terminal escapes, NUL, bidirectional overrides).
fn check_name(field: &str, name: &str) -> Result<(), String> {
    if let Some(c) = name.chars().find(|c| is_unprintable(*c)) {
        return Err(format!(
            "{field}: `{}` holds the control character {}; use printable characters",
            printable(name),
            c.escape_unicode()
        ));
    }
    if name.chars().count() > MAX_NAME_CHARS {
        return Err(format!("{field}: longer than {MAX_NAME_CHARS} characters"));
    }
    Ok(())
}

fn check_coords(field: &str, points: &[Vec3]) -> Result<(), String> {
    for p in points {
        if !(p.is_finite() && p.abs().max_element() <= MAX_COORDINATE) {
            return Err(format!(
                "{field}: {:?} must be finite and within ±{MAX_COORDINATE} m",
                p.to_array()
            ));
        }
    }
    Ok(())
}

/// One level, as read from its RON file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    /// Shown on screen.
    pub name: String,
    /// The box the fluid never leaves but through its open faces (m, world space).
    pub container: Container,
    /// Fluid parameters; `container` and `open` in here are ignored (see
    /// [`Level::fluid_params`]).
    #[serde(default)]
    pub fluid: FluidParams,
    /// Regions filled with particles at `fluid.particle_spacing` when the level starts.
    #[serde(default)]
    pub fluid_blocks: Vec<Aabb>,
    /// Disc nozzles that pour water in while they are open.
    #[serde(default)]
    pub emitters: Vec<Emitter>,
    /// Boxes that remove every particle that enters them (drains).
    #[serde(default)]
    pub sinks: Vec<Aabb>,
    /// Everything drawn, in draw order.
    #[serde(default)]
    pub entities: Vec<EntityDesc>,
    pub camera: CameraStart,
}

/// The fluid's box, and which of its faces are outflows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Container {
    /// The corner with the least x, y and z (m).
    pub min: Vec3,
    /// The corner with the greatest x, y and z (m).
    pub max: Vec3,
    /// Faces a particle leaves the fluid through, e.g. `[MaxX]`.
    #[serde(default)]
    pub open: OpenFaces,
}

impl Container {
    /// The box.
    pub fn aabb(&self) -> Aabb {
        Aabb::new(self.min, self.max)
    }
    /// Side lengths (m).
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: Vec3) -> bool {
        self.aabb().contains(p)
    }
}

impl From<Aabb> for Container {
    fn from(b: Aabb) -> Self {
        Self {
            min: b.min,
            max: b.max,
            open: OpenFaces::NONE,
        }
    }
}

/// Where the camera starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraStart {
    /// Eye position (m).
    pub position: Vec3,
    /// Heading in degrees: 0 looks along −Z, 90 along +X.
    #[serde(default)]
    pub yaw_deg: f32,
    /// Degrees above the horizon (negative looks down), clamped to ±89.
    #[serde(default)]
    pub pitch_deg: f32,
}

/// The shape of an entity, in its own frame (centred on its position).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum MeshKind {
    /// A box with these half sizes along its local X, Y, Z (m).
    Box { half_extents: Vec3 },
    /// A sphere (m).
    Sphere { radius: f32 },
    /// A one-sided-looking but two-sided-lit rectangle in the local XZ plane,
    /// normal +Y, with these half sizes along X and Z (m).
    Plane { half_size: (f32, f32) },
}

/// The lightest and heaviest dynamic body a level may have (kg/m³): cork
/// is about 120, lead 11 340.
pub const BODY_DENSITY_RANGE: std::ops::RangeInclusive<f32> = 10.0..=20_000.0;

/// How an entity moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Body {
    /// Where the level puts it, unless `movable` (then the player drags it).
    #[default]
    Static,
    /// Moved by the player only, as `movable: true`: the fluid feels it,
    /// it never feels the fluid.
    Kinematic,
    /// Moved by gravity, contacts and the fluid, and by the player through a
    /// spring; its mass and inertia follow from its shape and `density`
    /// (kg/m³). Boxes and spheres; always a collider.
    Dynamic { density: f32 },
}

/// One entity of a level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntityDesc {
    pub name: String,
    pub mesh: MeshKind,
    /// Centre (m).
    pub position: Vec3,
    /// Euler angles in degrees, applied X, then Y, then Z (intrinsic XYZ).
    #[serde(default)]
    pub rotation_deg: Vec3,
    /// Linear RGB, each 0..=1.
    #[serde(default = "default_color")]
    pub color: (f32, f32, f32),
    /// The fluid cannot enter it (boxes and spheres only).
    #[serde(default)]
    pub collider: bool,
    /// Can be dragged in interaction mode.
    #[serde(default)]
    pub movable: bool,
    /// Static (the default), kinematic or dynamic.
    #[serde(default)]
    pub body: Body,
    /// A dynamic body's velocity when the level starts (m/s): a crate
    /// thrown in as the level opens.
    #[serde(default)]
    pub velocity: Vec3,
}

impl EntityDesc {
    /// Moved by gravity, contacts and the fluid.
    pub fn is_dynamic(&self) -> bool {
        matches!(self.body, Body::Dynamic { .. })
    }
}

fn default_color() -> (f32, f32, f32) {
    (0.8, 0.8, 0.8)
}

impl Level {
    /// The fluid parameters with the level's container.
    pub fn fluid_params(&self) -> FluidParams {
        FluidParams {
            container: self.container.aabb(),
            open: self.container.open,
            ..self.fluid
        }
    }

    /// The particles the level starts with: every block filled on a lattice
    /// of `fluid.particle_spacing`, at rest.
    pub fn particles(&self) -> Vec<Particle> {
        let s = self.fluid.particle_spacing;
        self.fluid_blocks
            .iter()
            .flat_map(|b| onde_sph::setup::fill_box(*b, s))
            .collect()
    }

    /// How many particles [`Level::particles`] gives, without making them.
    pub fn particle_count(&self) -> usize {
        let s = self.fluid.particle_spacing;
        self.fluid_blocks
            .iter()
            .map(|b| {
                let n = (b.size() / s).floor().max(Vec3::ZERO);
                (n.x as usize) * (n.y as usize) * (n.z as usize)
            })
            .sum()
    }

    /// Semantic checks beyond the syntax; the message names what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        check_name("name", &self.name)?;
        let c = self.container;
        check_coords("container", &[c.min, c.max])?;
        if !(c.min.is_finite() && c.max.is_finite()) || c.min.cmpge(c.max).any() {
            return Err(format!(
                "container: min {:?} must be below max {:?} on every axis",
                c.min.to_array(),
                c.max.to_array()
            ));
        }
        self.fluid_params()
            .validate()
            .map_err(|e| format!("fluid: {e}"))?;
        if self.fluid_blocks.is_empty() {
            return Err("fluid_blocks: a level needs at least one block of fluid".into());
        }
        let eps = 1e-4;
        for (i, b) in self.fluid_blocks.iter().enumerate() {
            if b.min.cmpge(b.max).any() {
                return Err(format!(
                    "fluid_blocks[{i}]: min {:?} must be below max {:?} on every axis",
                    b.min.to_array(),
                    b.max.to_array()
                ));
            }
            if b.min.cmplt(c.min - eps).any() || b.max.cmpgt(c.max + eps).any() {
                return Err(format!(
                    "fluid_blocks[{i}]: {:?} .. {:?} is not inside the container {:?} .. {:?}",
                    b.min.to_array(),
                    b.max.to_array(),
                    c.min.to_array(),
                    c.max.to_array()
                ));
            }
        }
        let n = self.particle_count();
        if n == 0 {
            return Err(format!(
                "fluid_blocks: no particle fits at spacing {} m; make the blocks larger than the spacing",
                self.fluid.particle_spacing
            ));
        }
        if n > MAX_LEVEL_PARTICLES {
            return Err(format!(
                "fluid_blocks: {n} particles, more than the {MAX_LEVEL_PARTICLES} allowed; increase fluid.particle_spacing"
            ));
        }
        let max = self.fluid.max_particles as usize;
        if max > MAX_LEVEL_PARTICLES {
            return Err(format!(
                "fluid.max_particles: {max}, more than the {MAX_LEVEL_PARTICLES} allowed"
            ));
        }
        if max != 0 && max < n {
            return Err(format!(
                "fluid.max_particles: {max} is below the {n} particles the fluid_blocks start with"
            ));
        }
        for (i, e) in self.emitters.iter().enumerate() {
            e.validate(i, &self.fluid_params())
                .map_err(|err| format!("emitters[{i}]: {err}"))?;
        }
        onde_sph::check_flow(&self.emitters, &self.sinks, &self.fluid_params()).map_err(|err| {
            match err {
                onde_sph::FluidError::InvalidSink { index, .. } => format!("sinks[{index}]: {err}"),
                _ => format!("emitters: {err}"),
            }
        })?;
        let mut colliders = 0;
        for (i, e) in self.entities.iter().enumerate() {
            check_name(&format!("entities[{i}].name"), &e.name)?;
            let what = format!("entity `{}`", e.name);
            check_coords(&format!("{what}: position"), &[e.position])?;
            if !(e.rotation_deg.is_finite() && e.rotation_deg.abs().max_element() <= MAX_DEGREES) {
                return Err(format!(
                    "{what}: rotation_deg {:?} must be finite and within ±{MAX_DEGREES}",
                    e.rotation_deg.to_array()
                ));
            }
            let ok = match e.mesh {
                MeshKind::Box { half_extents } => {
                    half_extents.is_finite() && half_extents.min_element() > 0.0
                }
                MeshKind::Sphere { radius } => radius.is_finite() && radius > 0.0,
                MeshKind::Plane { half_size } => {
                    half_size.0.is_finite()
                        && half_size.1.is_finite()
                        && half_size.0 > 0.0
                        && half_size.1 > 0.0
                }
            };
            if !ok {
                return Err(format!("{what}: mesh sizes must be finite and > 0"));
            }
            if !(e.position.is_finite() && e.rotation_deg.is_finite()) {
                return Err(format!("{what}: position and rotation must be finite"));
            }
            let (r, g, b) = e.color;
            if ![r, g, b].iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(format!("{what}: color components must be in 0..=1"));
            }
            if !(e.velocity.is_finite() && e.velocity.length() <= MAX_BODY_SPEED) {
                return Err(format!(
                    "{what}: velocity {:?} must be finite and at most {MAX_BODY_SPEED} m/s",
                    e.velocity.to_array()
                ));
            }
            if e.velocity != Vec3::ZERO && !e.is_dynamic() {
                return Err(format!(
                    "{what}: only a dynamic body can start with a velocity"
                ));
            }
            if let Body::Dynamic { density } = e.body {
                if !BODY_DENSITY_RANGE.contains(&density) {
                    return Err(format!(
                        "{what}: body density {density} kg/m³ must be within {}..={}",
                        BODY_DENSITY_RANGE.start(),
                        BODY_DENSITY_RANGE.end()
                    ));
                }
                if matches!(e.mesh, MeshKind::Plane { .. }) {
                    return Err(format!("{what}: a dynamic body must be a box or a sphere"));
                }
                if !c.contains(e.position) {
                    return Err(format!(
                        "{what}: a dynamic body must start inside the container (its centre {:?} is outside)",
                        e.position.to_array()
                    ));
                }
            }
            if e.collider || matches!(e.body, Body::Dynamic { .. }) {
                if matches!(e.mesh, MeshKind::Plane { .. }) {
                    return Err(format!(
                        "{what}: a plane cannot be a collider (use a thin box)"
                    ));
                }
                colliders += 1;
            }
        }
        if colliders + self.sinks.len() > MAX_COLLIDERS {
            return Err(format!(
                "{colliders} colliders and {} sinks, more than the {MAX_COLLIDERS} the fluid takes",
                self.sinks.len()
            ));
        }
        check_coords("camera.position", &[self.camera.position])?;
        for (field, v) in [
            ("camera.yaw_deg", self.camera.yaw_deg),
            ("camera.pitch_deg", self.camera.pitch_deg),
        ] {
            if !(v.is_finite() && v.abs() <= MAX_DEGREES) {
                return Err(format!(
                    "{field}: {v} must be finite and within ±{MAX_DEGREES}"
                ));
            }
        }
        Ok(())
    }
}

/// Parses a level from RON text; `file` names it in errors. A leading
/// UTF-8 byte-order mark is skipped (some editors write one).
pub fn parse_level(text: &str, file: &Path) -> Result<Level, LevelError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let level: Level = ron::Options::default().from_str(text).map_err(|e| {
        let p = e.span.start;
        LevelError::Parse {
            file: file.to_path_buf(),
            line: p.line,
            col: p.col,
            message: e.code.to_string(),
        }
    })?;
    level.validate().map_err(|message| LevelError::Invalid {
        file: file.to_path_buf(),
        message,
    })?;
    Ok(level)
}
