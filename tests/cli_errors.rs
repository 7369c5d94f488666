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

/// Values that would run, but not as asked: refused with the key and what is wrong.
#[test]
fn values_that_cannot_mean_what_they_say_are_refused() {
    let set = |kv: &'static str| vec!["--set", kv];
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        (
            "max_vertices",
            set("filament.vertices=1000000000"),
            "raise solver.max_vertices",
        ),
        (
            "mode",
            set("filament.perturbation=[{mode=4294967295, amplitude=0.01}]"),
            "perturbation[0].mode = 4294967295 is above 8",
        ),
        (
            "dt",
            set("time.dt=0.5"),
            "time.dt (0.5) must be ≤ time.duration",
        ),
        (
            "tolerance",
            set("solver.tolerance=1e-30"),
            "solver.tolerance must be between",
        ),
        (
            "protocol",
            set("protocol=[{at=5.0, set={zeta=2.0}}]"),
            "protocol[0].at = 5 is after time.duration",
        ),
        (
            "exclusion",
            set("environment.contact={thickness=2.5}"),
            "environment.contact.thickness = 2.5 leaves nothing to touch",
        ),
        (
            "field",
            set("environment.field=[0, 1, 2]"),
            "--set environment.field=[0, 1, 2]: invalid length 3, expected two numbers",
        ),
        (
            "type",
            set("material.zeta=abc"),
            "--set material.zeta=abc: invalid type",
        ),
    ];
    for (name, extra, mentions) in cases {
        assert_refused(name, GOOD, &extra, mentions);
    }
    // A vector with an extra element in the file, and the file's line kept under --set.
    let three = GOOD.replace("[time]", "[environment]\nfield = [0.0, 1.0, 2.0]\n[time]");
    assert_refused("file field", &three, &[], "line 8: invalid length 3");
    assert_refused(
        "file field with set",
        &three,
        &["--set", "material.zeta=2"],
        "line 8: invalid length 3",
    );
    let line = GOOD.replace(
        "vertices = 16",
        "vertices = 16\nperturbation = [{ mode = 2, amplitude = 0.01, phase = 0.0 }]\n\
         [boundary.start]\nforce = [1.0, 2.0, 3.0]",
    );
    assert_refused("force", &line, &[], "invalid length 3");
    // Loads a support would take itself.
    let held = |end: &str| {
        GOOD.replace("shape = \"ring\"", "shape = \"line\"")
            .replace("radius = 1.0", "length = 1.0")
            .replace("[time]", &format!("[boundary]\nend = {end}\n[time]"))
    };
    assert_refused(
        "force at a pin",
        &held("{ condition = \"pinned\", force = [1.0, 0.0] }"),
        &[],
        "boundary.end.force: a pinned end takes a force itself",
    );
    assert_refused(
        "torque at a clamp",
        &held("{ condition = \"sliding\", torque = 1.0 }"),
        &[],
        "boundary.end.torque: a clamp takes a torque itself",
    );
    // Paths a driven end cannot follow.
    let paths = [
        (
            "{ condition = \"free\", path = [[1.0, 0.1, 0.0]] }",
            "boundary.end.path: only a pinned or clamped end can be moved",
        ),
        (
            "{ condition = \"pinned\", path = [[1.0, 0.1, 0.0]], until = 2.0 }",
            "boundary.end.path: a path replaces velocity and until",
        ),
        (
            "{ condition = \"pinned\", path = [] }",
            "boundary.end.path: give at least one [t, dx, dy]",
        ),
        (
            "{ condition = \"clamped\", path = [[1.0, 0.1, 0.0], [0.5, 0.0, 0.0]] }",
            "boundary.end.path[1][0]: the times increase from 0, and 0.5 does not follow 1",
        ),
        (
            "{ condition = \"clamped\", path = [[0.0, 0.1, 0.0]] }",
            "boundary.end.path[0][0]: the times increase from 0",
        ),
        (
            "{ condition = \"clamped\", path = [[1.0, 0.1]] }",
            "invalid length 2",
        ),
    ];
    for (k, (end, mentions)) in paths.into_iter().enumerate() {
        assert_refused(&format!("path {k}"), &held(end), &[], mentions);
    }
}

/// The smallest ring runs; sweeps too large to list, or sweeping a key twice, are
/// refused at once, before anything is written.
#[test]
fn sizes_at_the_edges_are_handled_at_once() {
    let (code, stderr, _) = run(
        "triangle",
        GOOD,
        &["--quiet", "--set", "filament.vertices=3"],
    );
    assert_eq!(code, 0, "{stderr}");
    let dir = scratch("huge sweep");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, GOOD).unwrap();
    for (params, mentions) in [
        (
            ["zeta=1:2:100000000", "beta=0:1:1"],
            "more than a sweep's 1000000 points",
        ),
        (
            ["zeta=1:2:2000", "beta=0:1:2000"],
            "4000000 points, more than 1000000",
        ),
        (
            ["zeta=1:2:2", "material.zeta=1:2:3"],
            "material.zeta is swept twice",
        ),
    ] {
        let out = dir.join("out");
        let o = Command::new(env!("CARGO_BIN_EXE_oddrod"))
            .arg("sweep")
            .arg(&file)
            .args(["--param", params[0], "--param", params[1], "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(mentions), "{stderr}");
        assert!(!out.exists(), "{params:?} left a directory behind");
    }
}

/// A missing required argument is named, on one line.
#[test]
fn a_missing_argument_is_named() {
    let dir = scratch("missing");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, GOOD).unwrap();
    for (args, mentions) in [
        (vec!["run", file.to_str().unwrap()], "--out"),
        (
            vec!["sweep", file.to_str().unwrap(), "--out", "x"],
            "--param",
        ),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_oddrod"))
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(mentions), "{stderr}");
    }
}

/// `oddrod completions SHELL` prints a completion script that knows the subcommands;
/// an unknown shell is refused.
#[test]
fn completions_are_printed_for_each_shell() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let o = Command::new(env!("CARGO_BIN_EXE_oddrod"))
            .args(["completions", shell])
            .output()
            .unwrap();
        assert!(o.status.success(), "{shell}");
        let script = String::from_utf8_lossy(&o.stdout);
        assert!(
            script.contains("resume") && script.contains("sweep"),
            "{shell}"
        );
    }
    let o = Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .args(["completions", "tcsh"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
