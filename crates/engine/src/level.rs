//! Levels: RON data files in `levels/` describing the fluid container, the
//! fluid, the blocks of particles it starts as, the entities and where the
//! camera starts. See `docs/levels.md` for the format.

use std::fmt;
use std::path::{Path, PathBuf};

use glam::Vec3;
use onde_sph::{Aabb, FluidParams, MAX_COLLIDERS, Particle};
use serde::{Deserialize, Serialize};

/// Most particles a level may ask for (a guard against a typo in a spacing).
pub const MAX_LEVEL_PARTICLES: usize = 2_000_000;

/// One level, as read from its RON file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    /// Shown on screen.
    pub name: String,
    /// The box the fluid never leaves (m, world space).
    pub container: Aabb,
    /// Fluid parameters; `container` in here is ignored (see [`Level::fluid_params`]).
    #[serde(default)]
    pub fluid: FluidParams,
    /// Regions filled with particles at `fluid.particle_spacing` when the level starts.
    #[serde(default)]
    pub fluid_blocks: Vec<Aabb>,
    /// Everything drawn, in draw order.
    #[serde(default)]
    pub entities: Vec<EntityDesc>,
    pub camera: CameraStart,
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
}

fn default_color() -> (f32, f32, f32) {
    (0.8, 0.8, 0.8)
}

impl Level {
    /// The fluid parameters with the level's container.
    pub fn fluid_params(&self) -> FluidParams {
        FluidParams {
            container: self.container,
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
        let c = self.container;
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
        let mut colliders = 0;
        for e in &self.entities {
            let what = format!("entity `{}`", e.name);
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
            if e.collider {
                if matches!(e.mesh, MeshKind::Plane { .. }) {
                    return Err(format!(
                        "{what}: a plane cannot be a collider (use a thin box)"
                    ));
                }
                colliders += 1;
            }
        }
        if colliders > MAX_COLLIDERS {
            return Err(format!(
                "{colliders} colliders, more than the {MAX_COLLIDERS} the fluid takes"
            ));
        }
        if !self.camera.position.is_finite() {
            return Err("camera.position must be finite".into());
        }
        Ok(())
    }
}

/// What can go wrong finding or reading a level.
#[derive(Debug, Clone, PartialEq)]
pub enum LevelError {
    /// The file could not be read.
    Io { file: PathBuf, message: String },
    /// RON syntax, or a field of the wrong name or type; 1-based line and column.
    Parse {
        file: PathBuf,
        line: usize,
        col: usize,
        message: String,
    },
    /// Well-formed, but a value is not allowed.
    Invalid { file: PathBuf, message: String },
    /// No level of this name in `levels/`, and no such file.
    Unknown {
        name: String,
        available: Vec<String>,
    },
}

impl fmt::Display for LevelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LevelError::Io { file, message } => write!(f, "{}: {message}", file.display()),
            LevelError::Parse {
                file,
                line,
                col,
                message,
            } => write!(f, "{}:{line}:{col}: {message}", file.display()),
            LevelError::Invalid { file, message } => write!(f, "{}: {message}", file.display()),
            LevelError::Unknown { name, available } => write!(
                f,
                "unknown level `{name}`; available levels: {}",
                if available.is_empty() {
                    "(none found)".to_string()
                } else {
                    available.join(", ")
                }
            ),
        }
    }
}

impl std::error::Error for LevelError {}

/// Parses a level from RON text; `file` names it in errors.
pub fn parse_level(text: &str, file: &Path) -> Result<Level, LevelError> {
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

/// Reads, parses and validates a level file.
pub fn load_level(path: impl AsRef<Path>) -> Result<Level, LevelError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| LevelError::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_level(&text, path)
}

/// The `levels/` folder: under the current directory if there is one, else
/// the one of this source tree.
pub fn levels_dir() -> PathBuf {
    let here = PathBuf::from("levels");
    if here.is_dir() {
        return here;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../levels")
}

/// Every `*.ron` in [`levels_dir`], as (name, path), sorted by name.
pub fn available_levels() -> Vec<(String, PathBuf)> {
    let mut out: Vec<(String, PathBuf)> = std::fs::read_dir(levels_dir())
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .filter_map(|p| Some((p.file_stem()?.to_str()?.to_string(), p)))
        .collect();
    out.sort();
    out
}

/// The level started when none is named.
pub const DEFAULT_LEVEL: &str = "dam_break";

/// A path to an existing file, or the name of a level in `levels/` (with
/// or without `.ron`).
pub fn resolve_level(name_or_path: &str) -> Result<PathBuf, LevelError> {
    let as_path = Path::new(name_or_path);
    if as_path.is_file() {
        return Ok(as_path.to_path_buf());
    }
    let name = name_or_path.strip_suffix(".ron").unwrap_or(name_or_path);
    let levels = available_levels();
    if let Some((_, p)) = levels.iter().find(|(n, _)| n == name) {
        return Ok(p.clone());
    }
    Err(LevelError::Unknown {
        name: name_or_path.to_string(),
        available: levels.into_iter().map(|(n, _)| n).collect(),
    })
}
