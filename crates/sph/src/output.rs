//! Output files written safely. A regular file (or a new one) is written to
//! a temporary file in the same folder and renamed over the target when
//! complete, so a failed or interrupted run leaves no half-written file and
//! the old one intact. Anything else (a device, a FIFO, `-` for standard
//! output) is written in place, and its write errors are reported.
//! Symbolic links are followed: the file they point to is replaced, not the
//! link. Paths are checked with [`OutputPath::check`] before any work.
//! [`crate::export`] writes PLY frames through it; a host's signal handler
//! calls [`interrupt`] and [`remove_pending`].

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files being written now, removed by [`remove_pending`] when
/// the process is interrupted (Ctrl-C, SIGTERM).
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Asks long runs to stop at their next frame (a signal handler calls it).
pub fn interrupt() {
    INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// Whether [`interrupt`] was called: loops check it once a frame and stop
/// with an error, so the process ends through `main` with every device
/// and file closed in order.
pub fn interrupted() -> bool {
    INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
}

/// Removes every temporary file still being written; for a signal handler,
/// just before the process exits.
pub fn remove_pending() {
    if let Ok(mut pending) = PENDING.lock() {
        for path in pending.drain(..) {
            let _ = std::fs::remove_file(path);
        }
    }
}

fn forget_pending(path: &Path) {
    if let Ok(mut pending) = PENDING.lock() {
        pending.retain(|p| p != path);
    }
}

/// Where an output goes, checked before the work that fills it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputPath {
    /// As the user gave it (for messages).
    pub given: PathBuf,
    kind: Kind,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Kind {
    Stdout,
    /// A device, FIFO or other special file: opened and written as it is.
    InPlace(PathBuf),
    /// A regular file, existing or not: temporary file, then rename.
    Replace(PathBuf),
}

fn error(path: &Path, message: impl std::fmt::Display) -> io::Error {
    io::Error::other(format!("{}: {message}", path.display()))
}

impl OutputPath {
    /// `-` is standard output. Otherwise the path, through its symbolic
    /// links, must be a regular file, a special file, or nothing yet in an
    /// existing folder; a folder is refused.
    pub fn check(path: &Path) -> io::Result<Self> {
        let given = path.to_path_buf();
        if path.as_os_str() == "-" {
            return Ok(Self {
                given,
                kind: Kind::Stdout,
            });
        }
        // metadata follows links the way the kernel does (`/proc/self/fd/1`
        // included); a regular file is replaced where its last link points
        let kind = match std::fs::metadata(path) {
            Ok(meta) if meta.is_dir() => {
                return Err(error(path, "is a folder; give a file name"));
            }
            Ok(meta) if meta.is_file() => {
                Kind::Replace(std::fs::canonicalize(path).map_err(|e| error(path, e))?)
            }
            Ok(_) => Kind::InPlace(path.to_path_buf()),
            // nothing there yet, or a link to nothing yet
            Err(e) if e.kind() == io::ErrorKind::NotFound => Kind::Replace(resolve_links(path)?),
            Err(e) => return Err(error(path, e)),
        };
        if let Kind::Replace(target) = &kind {
            let dir = folder_of(target);
            let meta = std::fs::metadata(&dir).map_err(|e| error(&dir, e))?;
            if !meta.is_dir() {
                return Err(error(&dir, "is not a folder"));
            }
            if meta.permissions().readonly() {
                return Err(error(&dir, "is read-only"));
            }
        }
        Ok(Self { given, kind })
    }

    /// Starts writing; nothing reaches a regular target before
    /// [`OutputFile::commit`].
    pub fn create(&self) -> io::Result<OutputFile> {
        let (sink, temp) = match &self.kind {
            Kind::Stdout => (Sink::Stdout(io::stdout()), None),
            Kind::InPlace(path) => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(|e| error(path, e))?;
                (Sink::File(BufWriter::new(file)), None)
            }
            Kind::Replace(target) => {
                let dir = folder_of(target);
                let temp = tempfile::Builder::new()
                    .prefix(".onde-")
                    .suffix(".part")
                    .tempfile_in(&dir)
                    .map_err(|e| error(&dir, e))?;
                if let Ok(mut pending) = PENDING.lock() {
                    pending.push(temp.path().to_path_buf());
                }
                // a temporary file is private (0600): give it the target's
                // permissions, or a new file's usual ones
                let permissions = match std::fs::metadata(target) {
                    Ok(meta) => meta.permissions(),
                    Err(_) => default_permissions(temp.as_file())?,
                };
                std::fs::set_permissions(temp.path(), permissions).map_err(|e| error(target, e))?;
                let file = temp.as_file().try_clone().map_err(|e| error(target, e))?;
                (Sink::File(BufWriter::new(file)), Some(temp))
            }
        };
        Ok(OutputFile {
            given: self.given.clone(),
            kind: self.kind.clone(),
            sink,
            temp,
        })
    }
}

#[cfg(unix)]
fn default_permissions(_: &File) -> io::Result<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Ok(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn default_permissions(file: &File) -> io::Result<std::fs::Permissions> {
    Ok(file.metadata()?.permissions())
}

/// Follows symbolic links to the file they name (which need not exist
/// yet); a loop is an error.
fn resolve_links(path: &Path) -> io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = std::fs::read_link(&current).map_err(|e| error(&current, e))?;
                current = match current.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(current),
        }
    }
    Err(error(path, "too many levels of symbolic links"))
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

enum Sink {
    Stdout(io::Stdout),
    File(BufWriter<File>),
}

/// An output being written. Dropped without [`OutputFile::commit`], a
/// regular target is left as it was.
pub struct OutputFile {
    given: PathBuf,
    kind: Kind,
    sink: Sink,
    temp: Option<tempfile::NamedTempFile>,
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Stdout(s) => s.write(buf),
            Sink::File(f) => f.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(s) => s.flush(),
            Sink::File(f) => f.flush(),
        }
    }
}

impl OutputFile {
    /// Flushes everything (a full disk or device is an error here), then
    /// puts a regular file in place.
    pub fn commit(mut self) -> io::Result<()> {
        let given = self.given.clone();
        let regular = self.temp.is_some();
        let flushed = match &mut self.sink {
            Sink::Stdout(s) => s.flush(),
            // devices such as /dev/null cannot be synced; files are, so
            // the rename never exposes an empty one
            Sink::File(f) if regular => f.flush().and_then(|_| f.get_ref().sync_data()),
            Sink::File(f) => f.flush(),
        };
        flushed.map_err(|e| error(&given, e))?;
        if let (Some(temp), Kind::Replace(target)) = (self.temp.take(), &self.kind) {
            let temp_path = temp.path().to_path_buf();
            temp.persist(target).map_err(|e| error(&given, e.error))?;
            forget_pending(&temp_path);
        }
        Ok(())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        // an uncommitted temporary file is removed by NamedTempFile itself
        if let Some(temp) = &self.temp {
            forget_pending(temp.path());
        }
    }
}
