//! What can go wrong finding or reading a level, and how names and paths
//! are printed: control characters escaped, so no file can drive the
//! terminal.

use std::fmt;
use std::path::{Path, PathBuf};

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

pub(crate) fn is_unprintable(c: char) -> bool {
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
