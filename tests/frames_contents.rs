//! What `frames.npz` holds: positions, curvatures, velocities, edge tensions, the
//! filament offsets and a periodic filament's period.
//!
//! * A straight periodic filament under an applied tension Λ₀ carries Λ₀ in every edge,
//!   and a straight line pulled by opposite end loads F carries F (the edge constraints'
//!   multipliers as forces, signed positive pulling).
//! * The frames' velocities are the rod's; the period is the series'.
//! * A checkpoint whose partial outputs are in another format is refused on resume,
//!   naming both formats, and the files are left as they were.

mod common;

use std::path::{Path, PathBuf};

use ndarray::{Array1, Array2};
use oddrod::output::{Checkpoint, RunFiles};
use oddrod::scenario::{Scenario, Simulation};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oddrod-frames-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `text` into `dir` to its end (or stopped after `stop` steps); the simulation.
fn run_into(dir: &Path, text: &str, stop: u64) -> Simulation {
    let mut sim = Simulation::new(Scenario::parse(text, &[]).unwrap()).unwrap();
    let mut files = RunFiles::create(dir, &sim).unwrap();
    let status = sim.run_until(&mut files, common::stop_after(stop));
    files.finish(&sim, &status).unwrap();
    sim
}

fn array2(dir: &Path, name: &str) -> Array2<f64> {
    let mut npz =
        ndarray_npy::NpzReader::new(std::fs::File::open(dir.join("frames.npz")).unwrap()).unwrap();
    npz.by_name(&format!("{name}.npy")).unwrap()
}

fn array1<T: ndarray_npy::ReadableElement>(dir: &Path, name: &str) -> Array1<T> {
    let mut npz =
        ndarray_npy::NpzReader::new(std::fs::File::open(dir.join("frames.npz")).unwrap()).unwrap();
    npz.by_name(&format!("{name}.npy")).unwrap()
}

const TIME: &str =
    "[time]\ndt = 0.01\nduration = 0.2\noutput_interval = 0.1\n[output]\nplots = false\n";

#[test]
fn edges_carry_the_tension_that_pulls_them() {
    // A straight periodic filament under Λ₀ = 0.7.
    let dir = scratch("periodic");
    let sim = run_into(
        &dir,
        &format!(
            "[filament]\nshape = \"periodic\"\nlength = 2.0\nvertices = 16\n\
             [environment]\ntension = 0.7\n{TIME}"
        ),
        u64::MAX,
    );
    let tension = array2(&dir, "tension");
    assert_eq!(tension.dim(), (3, 16));
    // Before the first step no multiplier is known.
    assert!(tension.row(0).iter().all(|t| t.is_nan()));
    for t in tension.rows().into_iter().skip(1).flatten() {
        assert!((t - 0.7).abs() < 1e-12, "tension {t}");
    }
    assert_eq!(array1::<i64>(&dir, "offsets").to_vec(), vec![0, 16]);
    assert_eq!(array1::<f64>(&dir, "period").to_vec(), vec![2.0; 3]);
    let vx = array2(&dir, "vx");
    let last: Vec<f64> = sim.model.rod.velocities[..16].iter().map(|v| v.x).collect();
    assert_eq!(vx.row(2).to_vec(), last);
    // A straight line pulled by ±F at its free ends, overdamped on a substrate.
    let dir = scratch("line");
    run_into(
        &dir,
        &format!(
            "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 12\n\
             [material]\ndensity = 0\n[environment]\nfriction = 1\n\
             [boundary]\nstart = {{ force = [-2.5, 0.0] }}\nend = {{ force = [2.5, 0.0] }}\n{TIME}"
        ),
        u64::MAX,
    );
    let tension = array2(&dir, "tension");
    assert_eq!(tension.dim(), (3, 11));
    for t in tension.rows().into_iter().skip(1).flatten() {
        assert!((t - 2.5).abs() < 1e-10, "tension {t}");
    }
    assert_eq!(array2(&dir, "vy").dim(), (3, 12));
    for dir in ["periodic", "line"] {
        let _ = std::fs::remove_dir_all(scratch(dir));
    }
}

#[test]
fn partial_outputs_of_another_format_are_not_resumed() {
    let dir = scratch("format");
    let text = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 16\n\
         perturbation = [{ mode = 2, amplitude = 0.01 }]\n\
         [time]\ndt = 0.01\nduration = 1\noutput_interval = 0.1\n\
         [output]\nplots = false\ncheckpoint_every = 10\n";
    run_into(&dir, text, 35);
    let path = dir.join("checkpoint.json");
    let mut checkpoint: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    // As an older build wrote it: no format recorded.
    checkpoint["outputs"]
        .as_object_mut()
        .unwrap()
        .remove("format");
    std::fs::write(&path, checkpoint.to_string()).unwrap();
    let before: Vec<(String, Vec<u8>)> = ["series.partial.csv", "frames.partial.bin"]
        .iter()
        .map(|f| (f.to_string(), std::fs::read(dir.join(f)).unwrap()))
        .collect();
    let checkpoint = Checkpoint::read(&dir).unwrap();
    assert_eq!(checkpoint.outputs.format, 0);
    let sim = Simulation::restore(checkpoint.simulation).unwrap();
    let error = RunFiles::reopen(&dir, &sim, checkpoint.outputs).unwrap_err();
    println!("{error}");
    assert!(
        error
            .to_string()
            .contains("format 0 and this oddrod writes format")
    );
    for (f, bytes) in before {
        assert_eq!(std::fs::read(dir.join(&f)).unwrap(), bytes, "{f} changed");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
