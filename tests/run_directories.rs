//! Run and sweep directories under concurrent processes and careless users.
//!
//! * Processes that would write the same run directory at once: one runs, the others
//!   are refused naming its pid, and the outputs are the uninterrupted run's.
//! * Shards started at once on a fresh sweep directory all run; `merge` counts points.
//! * `--force` and sweeps remove only the files an oddrod run wrote: never a user's.
//! * Resuming a failed run, or a run whose summary is gone, says what is the matter.

mod common;

use common::{assert_same_outputs, stop_after};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

const SCENARIO: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 48\n\
    perturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
    [material]\nzeta = 2.0\n[environment]\nfriction = 0.2\n\
    [time]\ndt = 1e-3\nduration = 20.0\noutput_interval = 0.05\n\
    [output]\ncheckpoint_every = 4\nplots = false\n";

const SWEEP: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 24\n\
    perturbation = [{ mode = 2, amplitude = 0.05 }]\n\
    [time]\ndt = 0.01\nduration = 0.5\noutput_interval = 0.1\n[output]\nframes = false\nplots = false\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oddrod-dirs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scratch directory `name` holding the scenario `text` as `s.toml`: (directory, file).
fn scenario_in(name: &str, text: &str) -> (PathBuf, PathBuf) {
    let base = scratch(name);
    let file = base.join("s.toml");
    std::fs::write(&file, text).unwrap();
    (base, file)
}

fn oddrod(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_oddrod"));
    c.args(args);
    c
}

fn spawn(args: &[&str]) -> Child {
    oddrod(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `oddrod ARGS` to the end and asserts that it succeeds; its output.
fn succeeds(args: &[&str]) -> Output {
    let o = oddrod(args).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    o
}

/// Resumes the run in `dir` and asserts that `oddrod resume` succeeds.
fn resume_succeeds(dir: &Path) {
    succeeds(&["resume", dir.to_str().unwrap(), "--quiet"]);
}

/// Asserts that a command was refused as bad input (exit 2), saying `mentions`.
fn assert_refused(o: &Output, mentions: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    assert!(stderr(o).contains(mentions), "{}", stderr(o));
}

fn status_of(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["status"].as_str().unwrap().to_string()
}

/// Three resumes started at once on one interrupted run: exactly one resumes; the
/// others exit 2 naming the pid of the one that holds the directory; the outputs are
/// bit for bit the uninterrupted run's. Likewise `run --force` on a running directory.
#[test]
fn concurrent_processes_on_one_run_directory_are_refused() {
    let (base, file) = scenario_in("concurrent", SCENARIO);
    let f = file.to_str().unwrap();
    let whole = base.join("whole");
    succeeds(&["run", f, "--out", whole.to_str().unwrap(), "--quiet"]);

    let mut trials = 0;
    for attempt in 0..6 {
        let dir = base.join(format!("run{attempt}"));
        let d = dir.to_str().unwrap();
        let mut first = spawn(&["run", f, "--out", d, "--quiet"]);
        // Once it has written its first checkpoint, it is running.
        let start = std::time::Instant::now();
        while !dir.join("checkpoint.json").exists() && start.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(2));
        }
        // A second run on the running directory, even with --force, is refused.
        let second = oddrod(&["run", f, "--out", d, "--force", "--quiet"])
            .output()
            .unwrap();
        let still_running = first.try_wait().unwrap().is_none();
        first.kill().unwrap();
        first.wait().unwrap();
        if !still_running || !dir.join("checkpoint.json").exists() {
            continue;
        }
        assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
        assert!(
            stderr(&second).contains(&format!("in use by process {}", first.id())),
            "{}",
            stderr(&second)
        );
        let resumes: Vec<Child> = (0..3).map(|_| spawn(&["resume", d, "--quiet"])).collect();
        let outputs: Vec<Output> = resumes
            .into_iter()
            .map(|c| c.wait_with_output().unwrap())
            .collect();
        let codes: Vec<Option<i32>> = outputs.iter().map(|o| o.status.code()).collect();
        let succeeded = codes.iter().filter(|&&c| c == Some(0)).count();
        // One resumes; the others either found it running (exit 2) or, started after it
        // ended, found the run complete (exit 0, nothing to do).
        assert!(succeeded >= 1, "{codes:?}");
        for o in outputs.iter().filter(|o| o.status.code() != Some(0)) {
            assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
            assert!(stderr(o).contains("is in use by process"), "{}", stderr(o));
        }
        assert_eq!(status_of(&dir), "completed");
        assert_same_outputs(&whole, &dir);
        trials += 1;
    }
    assert!(trials >= 3, "only {trials} runs were caught running");
}

fn sweep_args<'a>(file: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "sweep",
        file,
        "--param",
        "zeta=1.0:3.0:4",
        "--param",
        "beta=0:2:4",
        "--out",
        out,
        "--jobs",
        "1",
        "--quiet",
    ]
}

/// Eight shards started at once on a fresh directory all run their points; `merge`
/// then counts 16 completed and exits 0. Before that, with half the shards run, it
/// counts the rest pending and exits 1 unless `--allow-incomplete`.
#[test]
fn shards_started_at_once_on_a_fresh_directory_all_run() {
    let (base, file) = scenario_in("shards", SWEEP);
    let f = file.to_str().unwrap();

    let half = base.join("half");
    let h = half.to_str().unwrap();
    for s in 0..2 {
        let shard = format!("{s}/4");
        let mut args = sweep_args(f, h);
        args.extend(["--shard", &shard]);
        succeeds(&args);
    }
    let merged = oddrod(&["merge", h]).output().unwrap();
    assert_eq!(merged.status.code(), Some(1), "{}", stderr(&merged));
    assert!(
        stderr(&merged).contains("8 completed, 0 failed, 8 pending"),
        "{}",
        stderr(&merged)
    );
    let allowed = oddrod(&["merge", h, "--allow-incomplete"])
        .output()
        .unwrap();
    assert!(allowed.status.success(), "{}", stderr(&allowed));

    let out = base.join("fresh");
    let o = out.to_str().unwrap();
    let shards: Vec<String> = (0..8).map(|s| format!("{s}/8")).collect();
    let children: Vec<Child> = shards
        .iter()
        .map(|shard| {
            let mut args = sweep_args(f, o);
            args.extend(["--shard", shard]);
            spawn(&args)
        })
        .collect();
    for (k, child) in children.into_iter().enumerate() {
        let result = child.wait_with_output().unwrap();
        assert!(result.status.success(), "shard {k}: {}", stderr(&result));
    }
    let merged = oddrod(&["merge", o]).output().unwrap();
    assert!(merged.status.success(), "{}", stderr(&merged));
    assert!(
        stderr(&merged).contains("16 completed, 0 failed, 0 pending"),
        "{}",
        stderr(&merged)
    );
    // Nothing but the definition, the table and the points.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with("point-"))
        .collect();
    names.sort();
    assert_eq!(names, ["sweep.csv", "sweep.json"]);
}

/// `--plan` prints the point count and each point's values, and runs nothing.
#[test]
fn a_sweep_plan_lists_its_points() {
    let (_, file) = scenario_in("plan", SWEEP);
    let o = succeeds(&[
        "sweep",
        file.to_str().unwrap(),
        "--param",
        "zeta=1:2:2",
        "--param",
        "vertices=16:32:3",
        "--plan",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "6 points");
    assert_eq!(lines[1], "0 material.zeta=1 filament.vertices=16");
    assert_eq!(lines[6], "5 material.zeta=2 filament.vertices=32");
}

/// A user's folder and files are never deleted: a sweep into a directory that holds
/// anything but a sweep is refused; `--force` removes the earlier run's files only, and
/// refuses to overwrite a user's file that has the name of an output.
#[test]
fn nothing_a_user_wrote_is_deleted() {
    let (base, file) = scenario_in("user", SWEEP);
    let f = file.to_str().unwrap();

    let out = base.join("sweep");
    std::fs::create_dir_all(out.join("point-00000")).unwrap();
    std::fs::write(out.join("point-00000/notes.txt"), "mine").unwrap();
    let o = oddrod(&sweep_args(f, out.to_str().unwrap()))
        .output()
        .unwrap();
    assert_refused(&o, "is not empty");
    assert_eq!(
        std::fs::read_to_string(out.join("point-00000/notes.txt")).unwrap(),
        "mine"
    );

    // A run is not mixed into a sweep's directory, even with --force.
    let swept = base.join("swept");
    succeeds(&sweep_args(f, swept.to_str().unwrap()));
    let o = oddrod(&["run", f, "--out", swept.to_str().unwrap(), "--force"])
        .output()
        .unwrap();
    assert_refused(&o, "is a sweep directory");
    assert!(!swept.join("summary.json").exists());

    // A run, then the user's files beside it, then --force.
    let run = base.join("run");
    let r = run.to_str().unwrap();
    succeeds(&["run", f, "--out", r, "--quiet"]);
    std::fs::write(run.join("notes.txt"), "mine").unwrap();
    std::fs::write(run.join("energy.png"), "my plot").unwrap();
    succeeds(&["run", f, "--out", r, "--force", "--quiet"]);
    assert_eq!(
        std::fs::read_to_string(run.join("notes.txt")).unwrap(),
        "mine"
    );
    // That run wrote no plots, so energy.png is not its file.
    assert_eq!(
        std::fs::read_to_string(run.join("energy.png")).unwrap(),
        "my plot"
    );
    // A run that would write energy.png refuses to overwrite the user's.
    let o = oddrod(&[
        "run",
        f,
        "--out",
        r,
        "--force",
        "--quiet",
        "--set",
        "output.plots=true",
    ])
    .output()
    .unwrap();
    assert_refused(&o, "energy.png exists and was not written by an oddrod run");
    assert_eq!(
        std::fs::read_to_string(run.join("energy.png")).unwrap(),
        "my plot"
    );
    // The earlier run is untouched by the refused one.
    assert_eq!(status_of(&run), "completed");
    assert!(run.join("series.csv").exists());
}

/// Resuming a failed run says it failed and why; a run whose summary is gone resumes
/// from its checkpoint.
#[test]
fn resume_says_what_is_the_matter() {
    let (base, file) = scenario_in("resume", SCENARIO);
    let f = file.to_str().unwrap();

    // A run whose steps cannot converge fails.
    let failed = base.join("failed");
    let o = oddrod(&[
        "run",
        f,
        "--out",
        failed.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.dt=0.05",
        "--set",
        "material.zeta=200",
        "--set",
        "solver.max_iterations=1",
        "--set",
        "solver.max_splits=0",
    ])
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let o = oddrod(&["resume", failed.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the run failed (") && stderr(&o).contains("cannot be resumed"),
        "{}",
        stderr(&o)
    );

    // Killed, then its summary lost: resumed from the checkpoint all the same.
    let dir = base.join("lost");
    let d = dir.to_str().unwrap();
    for delay in [100u64, 200, 400, 800] {
        let mut child = spawn(&["run", f, "--out", d, "--quiet", "--force"]);
        std::thread::sleep(Duration::from_millis(delay));
        child.kill().unwrap();
        child.wait().unwrap();
        if dir.join("checkpoint.json").exists() && status_of(&dir) == "running" {
            break;
        }
    }
    if status_of(&dir) != "running" {
        println!("no kill fell inside the run; nothing to resume");
        return;
    }
    // A copy without its partial series cannot be resumed, and says which file is gone.
    let gone = base.join("gone");
    std::fs::create_dir_all(&gone).unwrap();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), gone.join(entry.file_name())).unwrap();
    }
    std::fs::remove_file(gone.join("series.partial.csv")).unwrap();
    let o = oddrod(&["resume", gone.to_str().unwrap()])
        .output()
        .unwrap();
    assert_refused(&o, "cannot resume: series.partial.csv");

    std::fs::remove_file(dir.join("summary.json")).unwrap();
    resume_succeeds(&dir);
    assert_eq!(status_of(&dir), "completed");
}

/// A run whose final outputs cannot be written (a full disk; here a directory in the
/// way of `series.csv`) ends `failed` with the error in its summary, not `running`; once
/// the obstacle is gone, `resume` writes the outputs, identical to an untroubled run's.
#[test]
fn outputs_that_cannot_be_written_fail_the_run_and_resume_later() {
    use oddrod::output::RunFiles;
    use oddrod::scenario::{RunStatus, Scenario, Simulation};
    let base = scratch("blocked");
    let text = SCENARIO.replace("duration = 20.0", "duration = 0.5");
    let simulate = |dir: &Path| {
        std::fs::create_dir_all(dir).unwrap();
        let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
        let mut files = RunFiles::create(dir, &sim).unwrap();
        let status = sim.run(&mut files, |_| {});
        assert_eq!(status, RunStatus::Completed);
        (sim, files, status)
    };
    let clean = base.join("clean");
    let (sim, files, status) = simulate(&clean);
    files.finish(&sim, &status).unwrap();

    let blocked = base.join("blocked");
    let (sim, files, status) = simulate(&blocked);
    std::fs::create_dir_all(blocked.join("series.csv/obstacle")).unwrap();
    assert!(files.finish(&sim, &status).is_err());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(blocked.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["status"], "failed");
    assert!(
        summary["error"]
            .as_str()
            .unwrap()
            .contains("writing outputs failed"),
        "{summary}"
    );

    std::fs::remove_dir_all(blocked.join("series.csv")).unwrap();
    resume_succeeds(&blocked);
    assert_eq!(status_of(&blocked), "completed");
    assert_same_outputs(&clean, &blocked);
}

/// Three identical sweeps started at once on one directory share its points: a point
/// another process is running is left to it (not counted as failed), every process
/// exits 0, and the points all complete once.
#[test]
fn identical_sweeps_at_once_share_their_points() {
    let (base, file) = scenario_in("same sweep", SWEEP);
    let out = base.join("sweep");
    let (f, o) = (file.to_str().unwrap(), out.to_str().unwrap());
    // Points long enough (2000 steps) that the processes meet at them.
    let mut args = sweep_args(f, o);
    args.extend(["--set", "time.duration=20"]);
    let children: Vec<Child> = (0..3).map(|_| spawn(&args)).collect();
    for child in children {
        let result = child.wait_with_output().unwrap();
        assert!(result.status.success(), "{}", stderr(&result));
    }
    let merged = oddrod(&["merge", o]).output().unwrap();
    assert!(
        stderr(&merged).contains("16 completed, 0 failed, 0 pending"),
        "{}",
        stderr(&merged)
    );
}

/// A run its caller stops (a cancellation flag, a budget) ends `Stopped` with its state
/// intact: run again, it continues bit for bit as if it had not stopped. A run writing
/// files is left resumable, and `oddrod resume` finishes it identically too.
#[test]
fn a_run_stopped_by_its_caller_continues_bit_for_bit() {
    use oddrod::output::{Recorder, RunFiles};
    use oddrod::scenario::{RunStatus, Scenario, Simulation};
    let text = SCENARIO.replace("duration = 20.0", "duration = 1.0");
    let scenario = || Scenario::parse(&text, &[]).unwrap();

    let mut whole = Recorder::new(true);
    let status = Simulation::new(scenario()).unwrap().run(&mut whole, |_| {});
    assert_eq!(status, RunStatus::Completed);

    let mut sim = Simulation::new(scenario()).unwrap();
    let mut parts = Recorder::new(true);
    let stop_at = 337;
    let status = sim.run_until(&mut parts, stop_after(stop_at));
    assert_eq!(status, RunStatus::Stopped(stop_at));
    assert_eq!(sim.run(&mut parts, |_| {}), RunStatus::Completed);
    assert!(parts.series.rows == whole.series.rows, "series differ");
    assert!(parts.frames.x == whole.frames.x, "frames differ");

    // With files: stopped, left running and resumable.
    let base = scratch("stopped");
    let (clean, stopped) = (base.join("clean"), base.join("stopped"));
    for (dir, stop) in [(&clean, u64::MAX), (&stopped, stop_at)] {
        std::fs::create_dir_all(dir).unwrap();
        let mut sim = Simulation::new(scenario()).unwrap();
        let mut files = RunFiles::create(dir, &sim).unwrap();
        let status = sim.run_until(&mut files, stop_after(stop));
        files.finish(&sim, &status).unwrap();
    }
    assert_eq!(status_of(&stopped), "running");
    resume_succeeds(&stopped);
    assert_same_outputs(&clean, &stopped);
}

/// Outputs are written aside and renamed into place, but get the permissions of any
/// file the user creates there (temporary files default to owner-only).
#[cfg(unix)]
#[test]
fn outputs_are_as_readable_as_any_file() {
    use std::os::unix::fs::PermissionsExt;
    let (base, file) = scenario_in("modes", SWEEP);
    let out = base.join("run");
    succeeds(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let reference = base.join("reference");
    std::fs::write(&reference, "").unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    for name in ["summary.json", "series.csv", "checkpoint.json"] {
        assert_eq!(
            mode(&out.join(name)),
            mode(&reference),
            "{name}: {:o} against {:o}",
            mode(&out.join(name)),
            mode(&reference)
        );
    }
}

/// Ctrl-C stops a run after its current step with exit code 130, saying how to continue;
/// the run is left resumable, and `oddrod resume` finishes it as if never interrupted.
#[cfg(unix)]
#[test]
fn an_interrupted_run_stops_cleanly_and_resumes() {
    let (base, file) = scenario_in(
        "sigint",
        &SCENARIO.replace("duration = 20.0", "duration = 6.0"),
    );
    let f = file.to_str().unwrap();
    let whole = base.join("whole");
    succeeds(&["run", f, "--out", whole.to_str().unwrap(), "--quiet"]);
    let dir = base.join("interrupted");
    let child = spawn(&["run", f, "--out", dir.to_str().unwrap(), "--quiet"]);
    while !dir.join("checkpoint.json").exists() {
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(50));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    if o.status.code() == Some(0) {
        println!("the run ended before the interrupt arrived");
        return;
    }
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("interrupted after step") && stderr(&o).contains("oddrod resume"),
        "{}",
        stderr(&o)
    );
    assert_eq!(status_of(&dir), "running");
    resume_succeeds(&dir);
    assert_same_outputs(&whole, &dir);
}

/// Ctrl-C stops a sweep (exit 130): its running points stop after their current step,
/// no other starts, and the same sweep run again completes it with the uninterrupted
/// sweep's table and each point's series, bit for bit.
#[cfg(unix)]
#[test]
fn an_interrupted_sweep_continues_where_it_stopped() {
    let (base, file) = scenario_in("sweep sigint", SCENARIO);
    let f = file.to_str().unwrap();
    let args = |out: &Path| -> Vec<String> {
        [
            "sweep",
            f,
            "--param",
            "zeta=1:3:4",
            "--jobs",
            "1",
            "--quiet",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.to_str().unwrap().to_string()])
        .collect()
    };
    let run = |out: &Path| {
        let a = args(out);
        oddrod(&a.iter().map(String::as_str).collect::<Vec<_>>())
            .output()
            .unwrap()
    };
    let whole = base.join("whole");
    let o = run(&whole);
    assert!(o.status.success(), "{}", stderr(&o));

    let cut = base.join("cut");
    let a = args(&cut);
    let child = spawn(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let first = cut.join("point-00000/checkpoint.json");
    let start = std::time::Instant::now();
    while !first.exists() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    if o.status.code() == Some(0) {
        println!("the sweep ended before the interrupt arrived");
        return;
    }
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    let merged = oddrod(&["merge", cut.to_str().unwrap()]).output().unwrap();
    assert_eq!(merged.status.code(), Some(1), "{}", stderr(&merged));

    let o = run(&cut);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(whole.join("sweep.csv")).unwrap(),
        std::fs::read_to_string(cut.join("sweep.csv")).unwrap()
    );
    for k in 0..4 {
        let point = format!("point-{k:05}");
        assert_same_outputs(&whole.join(&point), &cut.join(&point));
    }
}
