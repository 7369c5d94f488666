//! Run outputs: `series.csv`, `frames.npz`, `summary.json` and PNG plots, all written
//! atomically (a temporary file in the same directory, then a rename), so a file is
//! either absent, or complete.

mod limit_cycle;
mod modes;
#[cfg(feature = "plots")]
pub mod plots;
mod record;
pub mod run_dir;
pub mod run_files;
pub mod warnings;

pub use limit_cycle::{LIMIT_CYCLE_FRACTION, LimitCycle, PhaseTracker, limit_cycle};
pub use modes::{
    MODES, ModeBasis, PERIODIC_MODES, RingModes, periodic_mode, periodic_modes, ring_modes,
};
pub use record::{
    Frame, FrameLayout, Frames, Locomotion, Recorder, Series, Summary, csv_line, frame_of,
    series_columns, series_row,
};
pub use run_files::{Checkpoint, OutputMark, RunFiles};

use std::io::Write;
use std::path::Path;

/// The start of the names of temporary files in a run or sweep directory.
pub const TEMPORARY_PREFIX: &str = ".partial-";

/// Writes `bytes` to `path` atomically: a temporary file of its own in the same
/// directory is written, flushed to disk and renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |tmp| {
        let mut f = std::fs::File::create(tmp)?;
        f.write_all(bytes)
    })
}

/// Atomically writes a file produced by `write` (which receives the temporary path).
///
/// The temporary file's name is unique to this call (`dir/.partial-XXXXXX-name.ext`:
/// the extension is kept, image writers go by it), so that processes writing the same
/// file at once each rename a whole file of their own over it; it is removed if
/// anything fails.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = temporary_beside(path, &format!("-{name}"))?.into_temp_path();
    write(&tmp)?;
    std::fs::File::open(&tmp)?.sync_all()?;
    tmp.persist(path).map_err(|e| e.error)
}

/// Creates `path` with `bytes` atomically, unless it already exists: the whole file
/// appears at once or not at all, and of processes creating it at once exactly one
/// succeeds. `Ok(false)` if it existed.
pub fn create_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<bool> {
    let mut tmp = temporary_beside(path, "")?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    match tmp.persist_noclobber(path) {
        Ok(_) => Ok(true),
        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(e.error),
    }
}

/// A temporary file `.partial-XXXXXX{suffix}` in the directory of `path` (so that it
/// can be renamed over it), created with the permissions of any other file (`0666` less
/// the umask: readable by the group and others, as outputs should be; a temporary file's
/// own default is `0600`).
fn temporary_beside(path: &Path, suffix: &str) -> std::io::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(TEMPORARY_PREFIX).suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir)
}
