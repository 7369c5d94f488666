//! Bad input gets one clear line naming the problem and a non-zero exit, and leaves no
//! output directory behind that could pass for a finished run.

use std::path::PathBuf;
use std::process::Command;

const GOOD: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 16\n\
    [material]\nzeta = 1.0\n[time]\ndt = 1e-3\nduration = 0.01\noutput_interval = 0.005\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oddrod-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `oddrod run` on `scenario` with extra arguments; returns (exit code, stderr, out dir).
fn run(name: &str, scenario: &str, extra: &[&str]) -> (i32, String, PathBuf) {
    let dir = scratch(name);
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario).unwrap();
    let out = dir.join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        out,
    )
}

fn assert_refused(name: &str, scenario: &str, extra: &[&str], mentions: &str) {
    let (code, stderr, out) = run(name, scenario, extra);
    assert_ne!(code, 0, "{name}: should fail");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{name}: expected one line, got {stderr:?}");
    assert!(
        lines[0].contains(mentions),
        "{name}: {:?} does not mention {mentions:?}",
        lines[0]
    );
    assert!(
        !out.join("summary.json").exists(),
        "{name}: left a summary behind"
    );
}

#[test]
fn good_scenario_runs() {
    let (code, stderr, out) = run("good", GOOD, &["--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"completed\""));
    for f in ["series.csv", "frames.npz"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
}

#[test]
fn malformed_toml_is_refused() {
    assert_refused("malformed", "[filament\nshape = ring", &[], "line 1");
}

#[test]
fn unknown_key_is_refused_by_name() {
    let s = GOOD.replace("zeta = 1.0", "zeta = 1.0\nzetta = 2.0");
    assert_refused("unknown", &s, &[], "zetta");
}

#[test]
fn too_few_vertices_are_refused() {
    assert_refused(
        "vertices",
        &GOOD.replace("vertices = 16", "vertices = 2"),
        &[],
        "filament.vertices",
    );
}

#[test]
fn non_positive_time_step_is_refused() {
    assert_refused(
        "dt0",
        &GOOD.replace("dt = 1e-3", "dt = 0.0"),
        &[],
        "time.dt",
    );
    assert_refused(
        "dtneg",
        &GOOD.replace("dt = 1e-3", "dt = -1e-3"),
        &[],
        "time.dt",
    );
}

#[test]
fn nan_is_refused() {
    assert_refused(
        "nan",
        &GOOD.replace("zeta = 1.0", "zeta = nan"),
        &[],
        "material.zeta",
    );
    assert_refused(
        "nanset",
        GOOD,
        &["--set", "material.bending=nan"],
        "material.bending",
    );
}

/// The default contact stiffness is `bending / thickness³`: with no bending it would be
/// zero, and contact silently off.
#[test]
fn contact_without_bending_needs_a_stiffness() {
    let contact = GOOD.replace("zeta = 1.0", "zeta = 1.0\nbending = 0.0")
        + "[environment]\ncontact = { thickness = 0.05 }\n";
    assert_refused(
        "nostiffness",
        &contact,
        &[],
        "environment.contact.stiffness",
    );
    let (code, stderr, _) = run(
        "stiffness",
        &contact.replace("thickness = 0.05", "thickness = 0.05, stiffness = 100.0"),
        &["--quiet"],
    );
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn unknown_override_is_refused_by_name() {
    assert_refused("override", GOOD, &["--set", "material.zata=1"], "zata");
}

#[test]
fn existing_run_is_not_overwritten() {
    let (code, _, out) = run("twice", GOOD, &["--quiet"]);
    assert_eq!(code, 0);
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let file = out.parent().unwrap().join("scenario.toml");
    let output = Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_ne!(output.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&output.stderr).contains("not empty"));
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
}

#[test]
fn a_step_that_blows_up_fails_the_run_and_says_so() {
    // The implicit scheme does not blow up even at ζ = 10⁶, dt = 1; a Newton solve
    // allowed a single iteration cannot converge, which fails the first step.
    let s = GOOD.replace(
        "vertices = 16",
        "vertices = 16\nperturbation = [{ mode = 2, amplitude = 0.3 }]",
    ) + "[solver]\nmax_iterations = 1\n";
    let (code, stderr, out) = run("blowup", &s, &["--quiet"]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr:?}");
    assert!(stderr.contains("failed"), "{stderr}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"failed\""), "{summary}");
}

/// A contact the barrier cannot hold (a soft barrier against a hard collapse) fails the
/// run with exit 1, naming the vertex and segment it kept from crossing and when, and
/// leaves the outputs up to the failure (none of which crosses).
#[test]
fn an_unresolvable_contact_fails_the_run_naming_the_pair() {
    let collapse = include_str!("../examples/ring_collapse_contact.toml")
        .replace("chi = 10.0", "chi = 100.0")
        .replace("thickness = 0.05 }", "thickness = 0.05, stiffness = 1.0 }")
        .replace("duration = 40.0", "duration = 0.5")
        + "[solver]\nmax_splits = 3\n";
    let (code, stderr, out) = run("contact", &collapse, &["--quiet"]);
    assert_eq!(code, 1, "{stderr}");
    let line = stderr.lines().last().unwrap_or_default();
    assert!(
        line.contains("contact not resolved") && line.contains("vertex") && line.contains("t = "),
        "{stderr}"
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"failed\""), "{summary}");
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let crossing = series
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "self_intersecting");
    let crossing = crossing.expect("a self_intersecting column");
    assert!(
        series.lines().count() > 2,
        "the outputs before the failure are kept"
    );
    for row in series.lines().skip(1) {
        assert_eq!(
            row.split(',')
                .nth(crossing)
                .map(|v| v.parse::<f64>().unwrap()),
            Some(0.0)
        );
    }
}
