//! The files of a run directory, written as the run goes, and resumable.
//!
//! While running, rows and frames are appended to `series.partial.csv` and
//! `frames.partial.bin` (raw little-endian f64: per frame the values of
//! [`Frame::values`]).
//! At every checkpoint they are flushed to disk and `checkpoint.json` — the simulation
//! state and the byte lengths of the partial files — is written atomically. A run killed
//! at any moment, even mid-write, is resumed by truncating the partial files to those
//! lengths and restoring the state; since the simulation is deterministic, everything
//! after is what the uninterrupted run would have written, bit for bit. At the end the
//! partial files become `series.csv` and `frames.npz`, the plots are drawn, and
//! `summary.json` says how the run ended.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

#[cfg(feature = "plots")]
use super::plots;
use super::{
    Frame, FrameLayout, Frames, Recorder, Series, Summary, csv_line, frame_of, series_columns,
    series_row, write_atomic,
};
use crate::scenario::{Observer, RunStatus, Simulation, SimulationState};

/// A run directory's summary as JSON, if it has a readable one (a run not started yet
/// has none).
pub fn read_summary(dir: &std::path::Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join(names::SUMMARY)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Whether the run in `dir` can be continued from its checkpoint: it has one, and its
/// partial outputs are still there (a run that ended, even by a failed step, has turned
/// them into its final outputs; one whose final outputs could not be written, say on a
/// full disk, has not, and resumes to write them).
pub fn resumable(dir: &Path) -> bool {
    dir.join(names::CHECKPOINT).exists() && dir.join(names::SERIES_PARTIAL).exists()
}

/// File names inside a run directory.
pub mod names {
    /// Run summary.
    pub const SUMMARY: &str = "summary.json";
    /// Resumable state.
    pub const CHECKPOINT: &str = "checkpoint.json";
    /// Time series (final).
    pub const SERIES: &str = "series.csv";
    /// Frames (final).
    pub const FRAMES: &str = "frames.npz";
    /// Time series being written.
    pub const SERIES_PARTIAL: &str = "series.partial.csv";
    /// Frames being written.
    pub const FRAMES_PARTIAL: &str = "frames.partial.bin";
    /// Animated shape.
    pub const ANIMATION: &str = "shape.gif";
    /// The advisory lock of the directory (see [`super::super::run_dir`]).
    pub const LOCK: &str = ".oddrod.lock";
}

/// The files a run with output settings `output` writes into its directory (its
/// summary lists them, so that replacing the run removes these and nothing else).
pub fn run_outputs(output: &crate::scenario::Output) -> Vec<String> {
    let mut files = vec![
        names::SUMMARY,
        names::CHECKPOINT,
        names::SERIES,
        names::SERIES_PARTIAL,
    ];
    if output.frames {
        files.extend([names::FRAMES, names::FRAMES_PARTIAL]);
    }
    #[cfg(feature = "plots")]
    if output.plots {
        files.extend(plots::RUN_PLOTS);
    }
    if output.animation {
        files.push(names::ANIMATION);
    }
    files.into_iter().map(String::from).collect()
}

/// How much of the partial files a checkpoint covers, and in which format they are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputMark {
    /// Bytes of `series.partial.csv`.
    pub series_bytes: u64,
    /// Bytes of `frames.partial.bin`.
    pub frames_bytes: u64,
    /// The format of the partial files' rows and frames ([`OUTPUT_FORMAT`]; 0 in
    /// checkpoints written before it was recorded).
    #[serde(default)]
    pub format: u32,
}

impl Default for OutputMark {
    fn default() -> Self {
        Self {
            series_bytes: 0,
            frames_bytes: 0,
            format: OUTPUT_FORMAT,
        }
    }
}

/// The format of the partial outputs this build writes: the series' columns and the
/// frames' values. A run is resumed only by a build that writes its format, so that no
/// partial file ever holds rows or frames of two shapes.
pub const OUTPUT_FORMAT: u32 = 2;

/// `checkpoint.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The simulation state.
    pub simulation: SimulationState,
    /// The outputs written up to this state.
    pub outputs: OutputMark,
}

impl Checkpoint {
    /// Reads `dir/checkpoint.json`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join(names::CHECKPOINT);
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The streaming writer of a run directory (an [`Observer`]).
#[derive(Debug)]
pub struct RunFiles {
    dir: PathBuf,
    series: BufWriter<File>,
    frames: Option<BufWriter<File>>,
    mark: OutputMark,
}

impl RunFiles {
    /// Starts the files of a new run in an existing, empty directory. Without the
    /// `plots` feature, a run whose output settings ask for plots or an animation is
    /// refused.
    pub fn create(dir: &Path, sim: &Simulation) -> std::io::Result<Self> {
        let output = &sim.scenario.output;
        if !cfg!(feature = "plots") && (output.plots || output.animation) {
            return Err(std::io::Error::other(
                "output.plots and output.animation need oddrod built with its `plots` \
                 feature (set them to false)",
            ));
        }
        let mut header = series_columns(sim.model.rod.polyline()).join(",");
        header.push('\n');
        let mut series = BufWriter::new(File::create(dir.join(names::SERIES_PARTIAL))?);
        series.write_all(header.as_bytes())?;
        let frames = if sim.scenario.output.frames {
            Some(BufWriter::new(File::create(
                dir.join(names::FRAMES_PARTIAL),
            )?))
        } else {
            None
        };
        let mark = OutputMark {
            series_bytes: header.len() as u64,
            ..OutputMark::default()
        };
        let files = Self {
            dir: dir.to_path_buf(),
            series,
            frames,
            mark,
        };
        Summary::of(sim, None).write(&dir.join(names::SUMMARY))?;
        Ok(files)
    }

    /// Reopens the files of an interrupted run at a checkpoint's mark, discarding
    /// anything written after it.
    pub fn reopen(dir: &Path, sim: &Simulation, mark: OutputMark) -> std::io::Result<Self> {
        if mark.format != OUTPUT_FORMAT {
            return Err(std::io::Error::other(format!(
                "the run's partial outputs are in format {} and this oddrod writes format \
                 {OUTPUT_FORMAT} (its series or frames hold more): resume it with the oddrod \
                 that started it, or run it afresh in another directory",
                mark.format
            )));
        }
        let open = |name: &str, length: u64| -> std::io::Result<BufWriter<File>> {
            let mut f = OpenOptions::new()
                .write(true)
                .open(dir.join(name))
                .map_err(|e| {
                    std::io::Error::new(
                        e.kind(),
                        format!("{name}, which the checkpoint continues, cannot be opened: {e}"),
                    )
                })?;
            if f.metadata()?.len() < length {
                return Err(std::io::Error::other(format!(
                    "{name} is shorter than its checkpoint says"
                )));
            }
            f.set_len(length)?;
            f.seek(SeekFrom::End(0))?;
            Ok(BufWriter::new(f))
        };
        let series = open(names::SERIES_PARTIAL, mark.series_bytes)?;
        let frames = if sim.scenario.output.frames {
            Some(open(names::FRAMES_PARTIAL, mark.frames_bytes)?)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            series,
            frames,
            mark,
        })
    }

    /// Ends the run: the final series, frames, plots, and a summary with `status`. If
    /// the outputs cannot be written (a full disk), the summary says so — `failed`, with
    /// the error — if it can still be written. A run its caller stopped is left as an
    /// interrupted one, resumable from its last checkpoint: its summary says `running`.
    pub fn finish(mut self, sim: &Simulation, status: &RunStatus) -> std::io::Result<Summary> {
        if let RunStatus::Stopped(_) = status {
            self.sync()?;
            let summary = Summary::of(sim, Some(status));
            summary.write(&self.dir.join(names::SUMMARY))?;
            return Ok(summary);
        }
        let dir = self.dir.clone();
        self.write_outputs(sim, status).inspect_err(|e| {
            let error = match status {
                RunStatus::Failed(why) => format!("{why}; then writing outputs failed: {e}"),
                _ => format!("writing outputs failed: {e}"),
            };
            let failed = Summary::of(sim, Some(&RunStatus::Failed(error)));
            let _ = failed.write(&dir.join(names::SUMMARY));
        })
    }

    fn write_outputs(mut self, sim: &Simulation, status: &RunStatus) -> std::io::Result<Summary> {
        self.sync()?;
        let series_path = self.dir.join(names::SERIES_PARTIAL);
        let text = std::fs::read_to_string(&series_path)?;
        let series = Series::from_csv(&text).map_err(std::io::Error::other)?;
        write_atomic(&self.dir.join(names::SERIES), text.as_bytes())?;
        let mut recorder = Recorder {
            series,
            frames: Frames::default(),
            keep_frames: self.frames.is_some(),
        };
        if self.frames.is_some() {
            recorder.frames = read_frames(
                &self.dir.join(names::FRAMES_PARTIAL),
                FrameLayout::of(sim.model.rod.polyline()),
            )?;
            recorder.frames.write_npz(&self.dir.join(names::FRAMES))?;
        }
        #[cfg(feature = "plots")]
        self.draw(sim, &recorder)?;
        let summary = Summary::of(sim, Some(status)).with_analyses(sim, &recorder.series);
        summary.write(&self.dir.join(names::SUMMARY))?;
        drop(self.frames.take());
        let _ = std::fs::remove_file(&series_path);
        let _ = std::fs::remove_file(self.dir.join(names::FRAMES_PARTIAL));
        Ok(summary)
    }

    /// The plots and the animation the output settings ask for.
    #[cfg(feature = "plots")]
    fn draw(&self, sim: &Simulation, recorder: &Recorder) -> std::io::Result<()> {
        let output = &sim.scenario.output;
        let closed = sim.model.rod.polyline().is_closed();
        if output.plots {
            plots::write_run_plots(
                &self.dir,
                recorder,
                closed,
                output.kymograph_window,
                &sim.scenario.obstacles(),
            )?;
        }
        if output.animation && !recorder.frames.t.is_empty() {
            plots::write_animation(
                &self.dir.join(names::ANIMATION),
                &recorder.frames,
                closed,
                &sim.scenario.obstacles(),
            )?;
        }
        Ok(())
    }

    fn sync(&mut self) -> std::io::Result<()> {
        self.series.flush()?;
        self.series.get_ref().sync_data()?;
        if let Some(f) = &mut self.frames {
            f.flush()?;
            f.get_ref().sync_data()?;
        }
        Ok(())
    }
}

impl Observer for RunFiles {
    fn observe(&mut self, sim: &Simulation) -> std::io::Result<()> {
        let mut line = csv_line(&series_row(sim));
        line.push('\n');
        self.series.write_all(line.as_bytes())?;
        self.mark.series_bytes += line.len() as u64;
        if let Some(f) = &mut self.frames {
            let frame = frame_of(sim);
            let mut bytes = 0;
            for v in frame.values() {
                f.write_all(&v.to_le_bytes())?;
                bytes += 8;
            }
            self.mark.frames_bytes += bytes;
        }
        Ok(())
    }

    fn checkpoint(&mut self, sim: &Simulation) -> std::io::Result<()> {
        self.sync()?;
        let checkpoint = Checkpoint {
            simulation: sim.state(),
            outputs: self.mark,
        };
        let text = serde_json::to_string(&checkpoint).map_err(std::io::Error::other)?;
        write_atomic(&self.dir.join(names::CHECKPOINT), text.as_bytes())?;
        Summary::of(sim, None).write(&self.dir.join(names::SUMMARY))
    }
}

/// Reads `frames.partial.bin`, whose frames have `layout`.
fn read_frames(path: &Path, layout: FrameLayout) -> std::io::Result<Frames> {
    let mut bytes = Vec::new();
    File::open(path)?.read_to_end(&mut bytes)?;
    let per_frame = 8 * layout.values();
    if bytes.len() % per_frame != 0 {
        return Err(std::io::Error::other(
            "frames.partial.bin ends inside a frame",
        ));
    }
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect();
    let mut frames = Frames {
        filaments: layout.filaments,
        ..Frames::default()
    };
    for frame in values.chunks_exact(layout.values()) {
        frames.push(&Frame::from_values(layout, frame));
    }
    Ok(frames)
}
