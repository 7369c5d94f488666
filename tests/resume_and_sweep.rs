//! Checkpoints and sweeps.
//!
//! * A run killed with SIGKILL and resumed writes outputs identical, bit for bit, to an
//!   uninterrupted run's (frames included), with a ramp protocol in flight.
//! * An interrupted sweep, run again, skips the points already finished.
//! * A sweep split into shards and merged gives the same table as one unsharded sweep.
//! * A sweep's points start longest first (vertices × steps), equal estimates in index
//!   order, and its outcomes come back in point order.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use oddrod::sweep::{PointOutcome, Sweep};

const SCENARIO: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\n\
    perturbation = [{ mode = 2, amplitude = 1e-2 }, { mode = 3, amplitude = 5e-3 }]\n\
    [material]\nzeta = 2.0\n[environment]\nfriction = 0.2\n\
    [time]\ndt = 1e-3\nduration = 40.0\noutput_interval = 0.05\n\
    [output]\ncheckpoint_every = 40\nplots = false\n\
    [[protocol]]\nat = 2.0\nuntil = 30.0\nramp = { zeta = 3.0, friction = 0.0 }\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oddrod-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn oddrod() -> Command {
    Command::new(env!("CARGO_BIN_EXE_oddrod"))
}

/// `oddrod run FILE --out OUT --quiet`, not yet waited for.
fn run_command(file: &Path, out: &Path) -> Command {
    let mut c = oddrod();
    c.args([
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    c
}

fn checkpoint_step(dir: &Path) -> u64 {
    std::fs::read_to_string(dir.join("checkpoint.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["simulation"]["steps_taken"].as_u64())
        .unwrap_or(0)
}

#[test]
fn a_killed_run_resumes_bit_for_bit() {
    let base = scratch("kill");
    let file = base.join("s.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let (whole, cut) = (base.join("whole"), base.join("cut"));
    let status = run_command(&file, &whole).status().unwrap();
    assert!(status.success());

    let mut child = run_command(&file, &cut)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    // Kill it once a checkpoint beyond the ramp's start exists, between two checkpoints.
    while checkpoint_step(&cut) < 8000 && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(150));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let killed_at = checkpoint_step(&cut);
    assert!(
        killed_at > 0 && killed_at < 40_000,
        "killed at step {killed_at}"
    );
    let summary = std::fs::read_to_string(cut.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"running\""),
        "an interrupted run must not look finished"
    );

    let status = oddrod()
        .args(["resume", cut.to_str().unwrap(), "--quiet"])
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["series.csv", "frames.npz"] {
        let (a, b) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(cut.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs after resuming from step {killed_at}");
    }
    assert!(!cut.join("series.partial.csv").exists());
    let summary = std::fs::read_to_string(cut.join("summary.json")).unwrap();
    assert!(summary.contains("\"completed\""));
}

/// A run killed right after its first checkpoint (the one at step 0, before any step)
/// resumes: that checkpoint's integrator state has no time step yet, which must read back,
/// and the resumed run must not write the t = 0 row and frame again. Also killed by
/// SIGKILL at spread-out times within its first two checkpoint intervals.
#[test]
fn a_run_killed_before_its_second_checkpoint_resumes_bit_for_bit() {
    use oddrod::output::RunFiles;
    use oddrod::scenario::{Observer, Scenario, Simulation};
    let base = scratch("early");
    let file = base.join("s.toml");
    // Checkpoints every 2 outputs (200 steps): the first two intervals are short.
    let text = SCENARIO
        .replace("checkpoint_every = 40", "checkpoint_every = 2")
        .replace("duration = 40.0", "duration = 2.0");
    std::fs::write(&file, &text).unwrap();
    let whole = base.join("whole");
    let status = run_command(&file, &whole).status().unwrap();
    assert!(status.success());
    let resume_matches = |dir: &Path, what: &str| {
        let status = oddrod()
            .args(["resume", dir.to_str().unwrap(), "--quiet"])
            .status()
            .unwrap();
        assert!(status.success(), "{what}: resume failed");
        for f in ["series.csv", "frames.npz"] {
            let (a, b) = (
                std::fs::read(whole.join(f)).unwrap(),
                std::fs::read(dir.join(f)).unwrap(),
            );
            assert!(a == b, "{what}: {f} differs");
        }
    };

    // Stopped right after the step-0 checkpoint, as the run loop writes it.
    let cut = base.join("cut");
    std::fs::create_dir_all(&cut).unwrap();
    let sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
    let mut files = RunFiles::create(&cut, &sim).unwrap();
    files.observe(&sim).unwrap();
    files.checkpoint(&sim).unwrap();
    drop(files);
    resume_matches(&cut, "after the step-0 checkpoint");

    // SIGKILLed at spread-out times in the first two intervals (each about 10 ms).
    let mut resumed = 0;
    for (k, delay) in [2u64, 5, 9, 14, 20, 27].into_iter().enumerate() {
        let dir = base.join(format!("kill{k}"));
        let mut child = run_command(&file, &dir)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay));
        child.kill().unwrap();
        child.wait().unwrap();
        if checkpoint_step(&dir) < 400 && dir.join("checkpoint.json").exists() {
            resume_matches(&dir, &format!("killed after {delay} ms"));
            resumed += 1;
        }
    }
    println!("{resumed} of 6 kills fell within the first two checkpoint intervals");
}

const SWEEP: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 32\n\
    perturbation = [{ mode = 2, amplitude = 0.05 }]\n\
    [time]\ndt = 0.01\nduration = 3.0\noutput_interval = 0.1\n[output]\nframes = false\nplots = false\n";

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> String {
    let o = oddrod()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--param",
            "zeta=1:3:3",
            "--param",
            "beta=0:1:2",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out.join("sweep.csv")).unwrap_or_default()
}

#[test]
fn sharded_sweeps_merge_to_the_unsharded_table() {
    let base = scratch("shard");
    let file = base.join("s.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let whole = sweep(&file, &base.join("whole"), &[]);
    assert_eq!(whole.lines().count(), 1 + 6);
    assert!(
        whole.lines().skip(1).all(|l| l.contains(",completed,")),
        "{whole}"
    );
    let sharded = base.join("sharded");
    let first = sweep(&file, &sharded, &["--shard", "0/2"]);
    assert!(
        first.contains("pending"),
        "half the points are still pending after one shard"
    );
    sweep(&file, &sharded, &["--shard", "1/2"]);
    let o = oddrod()
        .args(["merge", sharded.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(
        std::fs::read_to_string(sharded.join("sweep.csv")).unwrap(),
        whole
    );
}

#[test]
fn an_interrupted_sweep_skips_finished_points() {
    let base = scratch("skip");
    let file = base.join("s.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let out = base.join("sweep");
    let table = sweep(&file, &out, &[]);
    // Pretend point 3 was interrupted: drop its outputs; note the others' summaries.
    std::fs::remove_dir_all(out.join("point-00003")).unwrap();
    let before: Vec<Vec<u8>> = (0..6)
        .filter(|&k| k != 3)
        .map(|k| std::fs::read(out.join(format!("point-{k:05}/summary.json"))).unwrap())
        .collect();
    let o = oddrod()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--param",
            "zeta=1:3:3",
            "--param",
            "beta=0:1:2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("1 ran, 5 already complete"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let after: Vec<Vec<u8>> = (0..6)
        .filter(|&k| k != 3)
        .map(|k| std::fs::read(out.join(format!("point-{k:05}/summary.json"))).unwrap())
        .collect();
    assert_eq!(before, after, "finished points were run again");
    assert_eq!(
        std::fs::read_to_string(out.join("sweep.csv")).unwrap(),
        table
    );
    // A different sweep in the same directory is refused.
    let o = oddrod()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--param",
            "zeta=1:2:3",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sweep_points_start_longest_first() {
    let sweep = Sweep {
        scenario: SWEEP.into(),
        overrides: vec!["time.duration=0.05".into()],
        parameters: vec![
            "vertices=16:48:3".parse().unwrap(),
            "zeta=1:2:2".parse().unwrap(),
        ],
    };
    let dir = scratch("longest-first");
    sweep.prepare(&dir).unwrap();
    let finished = Mutex::new(Vec::new());
    let outcomes = sweep
        .run(&dir, None, 1, |p, _| finished.lock().unwrap().push(p.index))
        .unwrap();
    // Point 2 i + k has 16 (i + 1) vertices; one thread finishes points as it starts them.
    assert_eq!(finished.into_inner().unwrap(), [4, 5, 2, 3, 0, 1]);
    let indices: Vec<usize> = outcomes.iter().map(|(p, _)| p.index).collect();
    assert_eq!(indices, [0, 1, 2, 3, 4, 5]);
    assert!(outcomes.iter().all(|(_, o)| *o == PointOutcome::Completed));
}
