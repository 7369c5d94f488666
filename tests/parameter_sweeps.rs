//! Sweeping the parameters forces declare (`parameter.NAME`).
//!
//! * Sweeping `parameter.zeta` runs every point bit for bit as sweeping the scenario key
//!   `material.zeta` does.
//! * A parameter no force owns, or a value outside its declared range, is refused before
//!   anything is written.
//! * A force written in code is swept through `Sweep::run_models`: each point equals a
//!   single run with the value set in code, also when the sweep is stopped and resumed.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use oddrod::output::RunFiles;
use oddrod::scenario::{RunStatus, Scenario, ScenarioError, Simulation};
use oddrod::sweep::{PointOutcome, Sweep, SweptParameter};

#[path = "../examples/custom_force.rs"]
#[allow(dead_code)]
mod example;

const RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 32\n\
    perturbation = [{ mode = 2, amplitude = 0.05 }]\n\
    [time]\ndt = 0.01\nduration = 2.0\noutput_interval = 0.1\n[output]\nplots = false\n";

const FILAMENT: &str = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 24\n\
    perturbation = [{ mode = 2, amplitude = 0.05 }]\n[environment]\nfriction = 1.0\n\
    [time]\ndt = 0.01\nduration = 1\noutput_interval = 0.1\n\
    [output]\nplots = false\ncheckpoint_every = 10\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oddrod-psweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sweep(file: &Path, param: &str, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .args(["sweep", file.to_str().unwrap(), "--param", param, "--out"])
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap()
}

#[test]
fn sweeping_a_forces_parameter_equals_sweeping_its_scenario_key() {
    let base = scratch("zeta");
    let file = base.join("ring.toml");
    std::fs::write(&file, RING).unwrap();
    let (by_key, by_parameter) = (base.join("key"), base.join("parameter"));
    for (param, out) in [
        ("zeta=1:3:3", &by_key),
        ("parameter.zeta=1:3:3", &by_parameter),
    ] {
        let o = sweep(&file, param, out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for k in 0..3 {
        let point = format!("point-{k:05}");
        assert_same_outputs(&by_key.join(&point), &by_parameter.join(&point));
    }
    // The points differ: ζ = 3 grows the mode where ζ = 1 lets it decay.
    let series = |k: usize| std::fs::read(by_key.join(format!("point-{k:05}/series.csv")));
    assert_ne!(series(0).unwrap(), series(2).unwrap());
    let table = |dir: &Path| std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let rows = |t: String| t.lines().skip(1).map(String::from).collect::<Vec<_>>();
    assert_eq!(rows(table(&by_key)), rows(table(&by_parameter)));
    assert!(table(&by_parameter).starts_with("point,parameter.zeta,status,"));
}

#[test]
fn an_unowned_or_out_of_range_parameter_is_refused_before_anything_is_written() {
    let base = scratch("refused");
    let file = base.join("ring.toml");
    std::fs::write(&file, RING).unwrap();
    for (param, says) in [
        ("parameter.tractor=0:1:2", "unknown parameter `tractor`"),
        ("parameter.bending=-1:1:3", "parameter.bending must be"),
    ] {
        let out = base.join("out");
        let o = sweep(&file, param, &out);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{param}: {stderr}");
        assert!(stderr.contains(says), "{param}: {stderr}");
        assert!(
            !out.exists(),
            "{param}: the refused sweep wrote {}",
            out.display()
        );
    }
}

/// The filament's model with the example's travelling traction added.
fn with_traction(scenario: &Scenario) -> Result<oddrod::model::Model, ScenarioError> {
    let mut model = oddrod::scenario::build(scenario)?;
    model.forces.push(Box::new(example::TravellingTraction {
        strength: 0.8,
        wavenumber: 2.0 * std::f64::consts::PI,
        frequency: 3.0,
    }));
    Ok(model)
}

#[test]
fn a_force_written_in_code_is_swept_and_resumed_like_a_built_in_one() {
    let base = scratch("traction");
    let sweep = Sweep {
        scenario: FILAMENT.into(),
        overrides: vec![],
        parameters: vec![SweptParameter {
            key: "parameter.traction".into(),
            values: vec![0.0, 0.5, 1.5],
        }],
    };
    let dir = base.join("sweep");
    // Without the force, no model owns the parameter.
    let refused = sweep
        .prepare(&dir)
        .expect_err("no traction in the built model");
    assert!(refused.contains("`traction`"), "{refused}");
    assert!(!dir.exists());
    sweep.prepare_models(&dir, &with_traction).unwrap();
    // Stopped part-way (every point interrupted, each with checkpoints), then resumed.
    let steps = AtomicUsize::new(0);
    let stopped = sweep
        .run_models(
            &dir,
            None,
            1,
            &with_traction,
            |_, _| {},
            || steps.fetch_add(1, Ordering::Relaxed) % 60 == 59,
        )
        .unwrap();
    assert!(
        stopped
            .iter()
            .all(|(_, o)| matches!(o, PointOutcome::Stopped(s) if *s > 10)),
        "{stopped:?}"
    );
    let resumed = sweep
        .run_models(&dir, None, 2, &with_traction, |_, _| {}, || false)
        .unwrap();
    assert!(
        resumed.iter().all(|(_, o)| *o == PointOutcome::Completed),
        "{resumed:?}"
    );
    // Each point is the single run with its traction set in code.
    let scenario = Scenario::parse(FILAMENT, &[]).unwrap();
    let mut endpoints = Vec::new();
    for point in sweep.points() {
        let single = base.join(format!("single-{}", point.index));
        std::fs::create_dir_all(&single).unwrap();
        let mut model = with_traction(&scenario).unwrap();
        assert!(model.set_parameter("traction", point.values[0]));
        let mut sim = Simulation::with_model(scenario.clone(), model).unwrap();
        let mut files = RunFiles::create(&single, &sim).unwrap();
        let status = sim.run(&mut files, |_| {});
        assert_eq!(status, RunStatus::Completed);
        files.finish(&sim, &status).unwrap();
        assert_same_outputs(&single, &Sweep::point_dir(&dir, &point));
        endpoints.push(sim.model.rod.positions[12]);
    }
    // The traction moved the filament, the more the stronger.
    let lift = |k: usize| (endpoints[k] - endpoints[0]).norm();
    assert!(lift(1) > 1e-3 && lift(2) > 2.0 * lift(1), "{endpoints:?}");
}
