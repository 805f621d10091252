//! Levels: RON data files describing the fluid container, the fluid, the
//! blocks of particles it starts as, the entities and where the camera
//! starts. The shipped ones (`levels/`) are embedded in the binary; folders
//! named by `--levels-dir` or `ONDE_LEVELS` add to them or override them.
//! See `docs/levels.md` for the format.

use std::fmt;
use std::path::{Path, PathBuf};

use glam::Vec3;
use onde_sph::{Aabb, FluidParams, MAX_COLLIDERS, Particle};
use serde::{Deserialize, Serialize};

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
            LevelError::Io { file, message } => {
                write!(f, "{}: {}", shown(file), printable(message))
            }
            LevelError::Parse {
                file,
                line,
                col,
                message,
            } => write!(f, "{}:{line}:{col}: {}", shown(file), printable(message)),
            LevelError::Invalid { file, message } => {
                write!(f, "{}: {}", shown(file), printable(message))
            }
            LevelError::Unknown { name, available } => write!(
                f,
                "unknown level `{}`; available levels: {}",
                printable(name),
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

/// A path as printed: control characters escaped, so a file name cannot
/// drive the terminal.
pub fn shown(path: &Path) -> String {
    printable(&path.display().to_string())
}

fn is_unprintable(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with control characters and bidirectional overrides written as
/// `\u{..}` escapes, everything else as it is.
pub fn printable(text: &str) -> String {
    text.chars()
        .map(|c| {
            if is_unprintable(c) {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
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

/// How a shipped level's path starts: those levels live in the binary.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The shipped levels, embedded so that the binary finds them wherever it
/// runs from or is installed.
pub const BUILTIN_LEVELS: [(&str, &str); 3] = [
    ("canal", include_str!("../../../levels/canal.ron")),
    ("dam_break", include_str!("../../../levels/dam_break.ron")),
    ("pool", include_str!("../../../levels/pool.ron")),
];

/// The path a shipped level is known by (`builtin:pool.ron`).
pub fn builtin_path(name: &str) -> PathBuf {
    PathBuf::from(format!("{BUILTIN_PREFIX}{name}.ron"))
}

fn builtin_text(path: &Path) -> Option<&'static str> {
    let name = path.to_str()?.strip_prefix(BUILTIN_PREFIX)?;
    let name = name.strip_suffix(".ron").unwrap_or(name);
    BUILTIN_LEVELS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// Refuses what is not a regular file (a folder, a FIFO, a device, a loop
/// of symbolic links) with what it is, before anything reads it.
fn check_regular_file(path: &Path) -> Result<(), LevelError> {
    let io = |message: String| LevelError::Io {
        file: path.to_path_buf(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(io("is a folder, not a level file".into()));
    }
    if !kind.is_file() {
        return Err(io(
            "is not a regular file (a FIFO, socket or device); give a .ron file".into(),
        ));
    }
    if meta.len() > MAX_LEVEL_BYTES {
        return Err(io(format!(
            "is {} bytes, more than the {MAX_LEVEL_BYTES} a level may have",
            meta.len()
        )));
    }
    Ok(())
}

/// The largest level file read (a level is a few kB; this stops a wrong
/// path to a huge file from filling memory).
pub const MAX_LEVEL_BYTES: u64 = 4 << 20;

/// Reads, parses and validates a level file, or a shipped level by its
/// [`builtin_path`].
pub fn load_level(path: impl AsRef<Path>) -> Result<Level, LevelError> {
    let path = path.as_ref();
    if let Some(text) = builtin_text(path) {
        return parse_level(text, path);
    }
    check_regular_file(path)?;
    let text = std::fs::read_to_string(path).map_err(|e| LevelError::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_level(&text, path)
}

static LEVEL_DIRS: std::sync::RwLock<Vec<PathBuf>> = std::sync::RwLock::new(Vec::new());

/// Folders whose `*.ron` files add to the shipped levels or override them
/// by name (`--levels-dir`); later folders win. `ONDE_LEVELS` (folders
/// separated by `:`) comes before them.
pub fn set_level_dirs(dirs: Vec<PathBuf>) {
    if let Ok(mut d) = LEVEL_DIRS.write() {
        *d = dirs;
    }
}

/// The folders levels are looked up in besides the shipped ones, in order.
pub fn level_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::env::var_os("ONDE_LEVELS")
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default();
    if let Ok(d) = LEVEL_DIRS.read() {
        dirs.extend(d.iter().cloned());
    }
    dirs
}

/// Where a level of [`available_levels`] comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LevelEntry {
    pub name: String,
    /// [`builtin_path`] for a shipped level, else its file.
    pub path: PathBuf,
    /// A shipped level that a folder's file of the same name replaced.
    pub overrides_builtin: bool,
}

impl LevelEntry {
    pub fn is_builtin(&self) -> bool {
        builtin_text(&self.path).is_some()
    }
}

/// Every level by name: the shipped ones, then each `*.ron` of
/// [`level_dirs`] (replacing a level of the same name), sorted by name.
pub fn level_entries() -> Vec<LevelEntry> {
    let mut out: Vec<LevelEntry> = BUILTIN_LEVELS
        .iter()
        .map(|(name, _)| LevelEntry {
            name: name.to_string(),
            path: builtin_path(name),
            overrides_builtin: false,
        })
        .collect();
    for dir in level_dirs() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "ron"))
            .collect();
        files.sort();
        for path in files {
            let Some(name) = path.file_stem().and_then(|s| s.to_str()) else {
                continue;
            };
            let name = name.to_string();
            match out.iter_mut().find(|e| e.name == name) {
                Some(e) => {
                    e.overrides_builtin |= e.is_builtin();
                    e.path = path;
                }
                None => out.push(LevelEntry {
                    name,
                    path,
                    overrides_builtin: false,
                }),
            }
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

/// Every level as (name, path), sorted by name (see [`level_entries`]).
pub fn available_levels() -> Vec<(String, PathBuf)> {
    level_entries()
        .into_iter()
        .map(|e| (e.name, e.path))
        .collect()
}

/// The level started when none is named.
pub const DEFAULT_LEVEL: &str = "dam_break";

/// A path to a level file, or the name of a level (with or without
/// `.ron`): a shipped one or one in [`level_dirs`]. A path that exists but
/// is not a regular file is refused with what it is.
pub fn resolve_level(name_or_path: &str) -> Result<PathBuf, LevelError> {
    let as_path = Path::new(name_or_path);
    if builtin_text(as_path).is_some() {
        return Ok(as_path.to_path_buf());
    }
    // symlink_metadata sees a dangling or looping link too
    if std::fs::symlink_metadata(as_path).is_ok() {
        check_regular_file(as_path)?;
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
