//! Where levels come from: the shipped ones embedded in the binary, the
//! folders of `--levels-dir` and `ONDE_LEVELS` over them, and a path given
//! directly (refused with what it is when it is not a regular file).

use std::path::{Path, PathBuf};

use super::{Level, LevelError, parse_level};

/// How a shipped level's path starts: those levels live in the binary.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The shipped levels, embedded so that the binary finds them wherever it
/// runs from or is installed.
pub const BUILTIN_LEVELS: [(&str, &str); 6] = [
    ("canal", include_str!("../../levels/canal.ron")),
    ("dam_break", include_str!("../../levels/dam_break.ron")),
    ("drops", include_str!("../../levels/drops.ron")),
    ("harbour", include_str!("../../levels/harbour.ron")),
    ("pool", include_str!("../../levels/pool.ron")),
    ("river", include_str!("../../levels/river.ron")),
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
