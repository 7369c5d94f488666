//! Run outputs: `series.csv`, `frames.npz`, `summary.json` and PNG plots, all written
//! atomically (a temporary file in the same directory, then a rename), so a file is
//! either absent, or complete.

mod limit_cycle;
mod modes;
pub mod plots;
mod record;
pub mod run_files;
pub mod warnings;

pub use limit_cycle::{LIMIT_CYCLE_FRACTION, LimitCycle, PhaseTracker, limit_cycle};
pub use modes::{MODES, ModeBasis, RingModes, ring_modes};
pub use record::{
    Frame, Frames, Locomotion, Recorder, Series, Summary, csv_line, frame_of, series_columns,
    series_row,
};
pub use run_files::{Checkpoint, OutputMark, RunFiles};

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically: `path.tmp` is written, flushed to disk and
/// renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_path(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Atomically writes a file produced by `write` (which receives the temporary path).
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&Path) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = temporary_path(path);
    let result = write(&tmp).and_then(|()| {
        std::fs::File::open(&tmp)?.sync_all()?;
        std::fs::rename(&tmp, path)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `dir/.partial-name.ext` (the extension is kept: image writers go by it).
fn temporary_path(path: &Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".partial-{name}"))
}
