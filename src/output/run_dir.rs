//! Who may write a run directory, and which of its files are oddrod's.
//!
//! A run holds an advisory lock on its directory (`.oddrod.lock`, which names the
//! holder's pid) from before it writes anything until it ends; a second process that
//! would write the same directory is refused, naming the holder. The lock is the
//! operating system's (`flock`), so it ends with the process however that ends — a
//! `kill -9` leaves nothing to clean up.
//!
//! Every summary lists the files its run writes (`files`). Replacing a run (`--force`,
//! or a sweep restarting a point) removes exactly those, and a new run refuses to start
//! where a file it would write exists but is not on that list: nothing a user put in a
//! directory is ever deleted or overwritten.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::Path;

use super::run_files::{names, read_summary};

/// How often, and how far apart, a process refused the lock reads the holder's pid.
const PID_READS: usize = 20;
const PID_WAIT: std::time::Duration = std::time::Duration::from_millis(5);

/// The advisory lock of a run directory, held while the value lives.
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

/// Why a run directory's lock was not taken.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LockError {
    /// Another process holds it (the message names it).
    #[error("{0}")]
    Held(String),
    /// The lock file could not be opened or written.
    #[error("{0}")]
    Io(String),
}

impl RunLock {
    /// Takes the lock of the existing directory `dir`, or fails naming the process
    /// that holds it.
    pub fn acquire(dir: &Path) -> Result<Self, LockError> {
        let io =
            |e: std::io::Error| LockError::Io(format!("{}: {e}", dir.join(names::LOCK).display()));
        let path = dir.join(names::LOCK);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                // A holder that has just taken the lock writes its pid a moment later.
                let mut holder = String::new();
                for _ in 0..PID_READS {
                    holder.clear();
                    let _ = file
                        .rewind()
                        .and_then(|()| file.read_to_string(&mut holder));
                    if !holder.trim().is_empty() {
                        break;
                    }
                    std::thread::sleep(PID_WAIT);
                }
                let holder = match holder.trim() {
                    "" => "another process".to_string(),
                    pid => format!("process {pid}"),
                };
                return Err(LockError::Held(format!(
                    "{} is in use by {holder} (another oddrod run, resume or sweep)",
                    dir.display()
                )));
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        // Only the holder writes its pid, so a reader sees a whole pid or nothing.
        let pid = std::process::id().to_string();
        let written = file
            .set_len(0)
            .and_then(|()| file.rewind())
            .and_then(|()| file.write_all(pid.as_bytes()));
        written.map_err(io)?;
        Ok(Self { _file: file })
    }
}

/// Whether `name` is one of oddrod's own bookkeeping files (the lock, and temporary
/// files being written), which do not make a directory occupied.
pub fn is_bookkeeping(name: &str) -> bool {
    name == names::LOCK || name.starts_with(super::TEMPORARY_PREFIX)
}

/// Whether `dir` holds anything but oddrod's bookkeeping files.
pub fn is_occupied(dir: &Path) -> Result<bool, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: {e}", dir.display()))?;
        if !is_bookkeeping(&entry.file_name().to_string_lossy()) {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Makes the locked directory `dir` ready for a new run that writes `files`: refuses
/// if any of `files` exists that the earlier run there (if any) did not list in its
/// summary (a file oddrod did not write), and otherwise removes the files that run
/// listed — its own outputs, nothing else.
pub fn replace_run(dir: &Path, files: &[String]) -> Result<(), String> {
    let summary = read_summary(dir);
    let listed: Vec<&str> = summary
        .as_ref()
        .and_then(|s| s["files"].as_array())
        .into_iter()
        .flatten()
        .filter_map(|n| n.as_str())
        // Only plain names inside the directory, never a path out of it.
        .filter(|n| !n.starts_with('.') && !n.contains(['/', '\\']))
        .collect();
    let foreign = files
        .iter()
        .find(|name| !listed.contains(&name.as_str()) && dir.join(name).exists());
    if let Some(name) = foreign {
        return Err(format!(
            "{} exists and was not written by an oddrod run there; move it or choose \
             another output directory",
            dir.join(name).display()
        ));
    }
    for name in listed {
        match std::fs::remove_file(dir.join(name)) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(format!("{}: {e}", dir.join(name).display())),
        }
    }
    Ok(())
}
