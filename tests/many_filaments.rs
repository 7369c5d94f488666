//! Several filaments in one simulation (`[[filament]]` tables): one implicit step for
//! all of them, coupled only through contact.
//!
//! * Two rings thrown at each other (no dissipation, nothing external) collide and
//!   separate: total momentum and angular momentum are conserved to round-off, every
//!   edge keeps its length, and no segment of one ever reaches the other (checked at
//!   every output by the test's own distances). Two lines thrown crosswise do the same.
//! * Filaments are placed (`position`, `rotation`) and set moving (`velocity`) as given;
//!   the frames hold their offsets, the series each one's centroid, the summary each
//!   one's locomotion.
//! * Filaments that cross or touch at the start, of different topologies, periodic, with
//!   a boundary or a pressure, or moving when overdamped are refused by key.

mod common;

use common::{assert_refused, segment_distance};
use oddrod::Vec2;
use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

/// The smallest distance between a vertex of one of two filaments (vertices `0..n` and
/// `n..2n`) and a segment of the other.
fn gap_between(x: &[Vec2], n: usize, closed: bool) -> f64 {
    let segments = |f: usize| {
        let edges = if closed { n } else { n - 1 };
        (0..edges).map(move |j| (f * n + j, f * n + (j + 1) % n))
    };
    let mut gap = f64::INFINITY;
    for (f, other) in [(0, 1), (1, 0)] {
        for v in f * n..(f + 1) * n {
            for (a, b) in segments(other) {
                gap = gap.min(segment_distance(x[v], x[a], x[b]));
            }
        }
    }
    gap
}

fn run(text: &str) -> (Simulation, Recorder) {
    let mut sim = Simulation::new(Scenario::parse(text, &[]).unwrap()).unwrap();
    let mut recorder = Recorder::new(true);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    (sim, recorder)
}

/// Two filaments `a` and `b` (TOML of their shapes), placed and thrown, colliding with
/// nothing but each other (ρ = 1, no viscosity, no friction, no field).
fn collision(a: &str, b: &str, n: usize, closed: bool) {
    let text = format!(
        "[[filament]]\n{a}\n[[filament]]\n{b}\n[material]\nviscosity = 0.0\n\
         [environment]\ncontact = {{ thickness = 0.05 }}\n\
         [time]\ndt = 0.002\nduration = 1.6\noutput_interval = 0.02\n"
    );
    let (sim, recorder) = run(&text);
    let series = &recorder.series;
    let column = |name: &str| series.column(name).unwrap();
    let (px, py, l) = (
        column("momentum_x"),
        column("momentum_y"),
        column("angular_momentum"),
    );
    let drift = |c: &[f64]| c.iter().fold(0.0f64, |m, v| m.max((v - c[0]).abs()));
    let scale = sim.model.rod.rest.length() * 1.0;
    println!(
        "momentum drift {:.1e}, {:.1e}; angular momentum drift {:.1e} (of {:.4}); edge error {:.1e}",
        drift(&px),
        drift(&py),
        drift(&l),
        l[0],
        sim.stats.max_edge_error
    );
    assert!(drift(&px) < 1e-13 * scale && drift(&py) < 1e-13 * scale);
    assert!(drift(&l) < 1e-13 * scale);
    assert!(sim.stats.max_edge_error < 1e-12);
    // No vertex of one ever reaches the other's segments; they touched, and parted.
    let f = &recorder.frames;
    let gaps: Vec<f64> = (0..f.t.len())
        .map(|k| {
            let x: Vec<Vec2> = f.x[k]
                .iter()
                .zip(&f.y[k])
                .map(|(&x, &y)| Vec2::new(x, y))
                .collect();
            gap_between(&x, n, closed)
        })
        .collect();
    let closest = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "closest approach {closest:.4}, last gap {:.4}",
        gaps[gaps.len() - 1]
    );
    assert!(closest > 0.0 && closest < 0.05, "closest {closest}");
    assert!(gaps[gaps.len() - 1] > 0.05, "still touching");
    assert_eq!(f.offsets(), vec![0, n as i64, 2 * n as i64]);
}

#[test]
fn two_rings_collide_and_part_with_momentum_conserved() {
    collision(
        "shape = \"ring\"\nradius = 0.5\nvertices = 64\nposition = [-0.7, 0.1]\nvelocity = [1.0, 0.0]",
        "shape = \"ring\"\nradius = 0.5\nvertices = 64\nposition = [0.7, -0.1]\nvelocity = [-1.0, 0.0]",
        64,
        true,
    );
}

#[test]
fn two_lines_thrown_crosswise_collide_and_part_with_momentum_conserved() {
    // A horizontal line falling onto the middle of a vertical one moving right.
    collision(
        "shape = \"line\"\nlength = 1.0\nvertices = 33\nposition = [-0.5, 0.3]\nvelocity = [0.0, -1.0]",
        "shape = \"line\"\nlength = 1.0\nvertices = 33\nposition = [0.1, -0.9]\nrotation = 1.5707963267948966\nvelocity = [0.3, 0.0]",
        33,
        false,
    );
}

/// A ring is centred at its `position`, a line starts there along its `rotation`, and
/// both move at their `velocity`; the series gives each one's centroid.
#[test]
fn filaments_are_placed_and_set_moving_as_given() {
    let text = "[[filament]]\nshape = \"ring\"\nradius = 0.5\nvertices = 32\n\
                position = [2.0, 1.0]\nrotation = 0.3\nvelocity = [0.5, -0.25]\n\
                [[filament]]\nshape = \"ring\"\nradius = 0.25\nvertices = 32\n\
                position = [-2.0, 0.0]\n\
                [time]\ndt = 0.01\nduration = 0.1\noutput_interval = 0.02\n";
    let (sim, recorder) = run(text);
    let row = recorder.series.rows.last().unwrap();
    let at = |name: &str| {
        row[recorder
            .series
            .columns
            .iter()
            .position(|c| c == name)
            .unwrap()]
    };
    let (cx, cy) = (at("centroid_x_0"), at("centroid_y_0"));
    println!(
        "ring 0 at ({cx:.12}, {cy:.12}); ring 1 at ({}, {})",
        at("centroid_x_1"),
        at("centroid_y_1")
    );
    assert!((cx - 2.05).abs() < 1e-12 && (cy - 0.975).abs() < 1e-12);
    assert!((at("centroid_x_1") + 2.0).abs() < 1e-12 && at("centroid_y_1").abs() < 1e-12);
    // The summary's locomotion of each: the first moved by its velocity over 0.1.
    let summary = oddrod::output::Summary::of(&sim, None).with_analyses(&sim, &recorder.series);
    let moved: Vec<[f64; 2]> = summary
        .filament_locomotion
        .iter()
        .map(|l| l.displacement)
        .collect();
    assert_eq!(moved.len(), 2);
    assert!((moved[0][0] - 0.05).abs() < 1e-12 && (moved[0][1] + 0.025).abs() < 1e-12);
    assert!(moved[1][0].abs() < 1e-12 && moved[1][1].abs() < 1e-12);
    // Vertex 0 of the first ring, turned by 0.3 about its centre.
    let x0 = sim.model.rod.positions[0] - Vec2::new(2.05, 0.975);
    assert!((x0.y.atan2(x0.x) - 0.3).abs() < 1e-12);
    let line = "[filament]\nshape = \"line\"\nlength = 2.0\nvertices = 17\n\
                position = [1.0, -1.0]\nrotation = 1.0\n\
                [time]\ndt = 0.01\nduration = 0.01\noutput_interval = 0.01\n";
    let (sim, _) = run(line);
    let x = &sim.model.rod.positions;
    let d = x[16] - x[0];
    assert!((x[0] - Vec2::new(1.0, -1.0)).norm() < 1e-12);
    assert!((d.y.atan2(d.x) - 1.0).abs() < 1e-12 && (d.norm() - 2.0).abs() < 1e-12);
}

#[test]
fn bad_sets_of_filaments_are_refused_by_key() {
    let ring = |x: f64| {
        format!(
            "[[filament]]\nshape = \"ring\"\nradius = 0.5\nvertices = 32\nposition = [{x}, 0.0]\n"
        )
    };
    let time = "[time]\ndt = 0.01\nduration = 0.1\noutput_interval = 0.1\n";
    let contact = "[environment]\ncontact = { thickness = 0.05 }\n";
    let two = format!("{}{}{contact}{time}", ring(-0.6), ring(0.6));
    let cases = [
        (
            format!("{}{}{contact}{time}", ring(-0.52), ring(0.52)),
            "filament[0] and filament[1] start closer than the contact thickness",
        ),
        (
            format!("{}{}{time}", ring(-0.3), ring(0.3)),
            "filament[0] and filament[1] cross at the start",
        ),
        (
            two.replacen("vertices = 32", "vertices = 48", 1),
            "filament[1]: several filaments must all be rings or all lines, with the same number of vertices",
        ),
        (
            two.replacen(
                "shape = \"ring\"\nradius = 0.5",
                "shape = \"line\"\nlength = 1.0",
                1,
            ),
            "filament[1]: several filaments must all be rings or all lines",
        ),
        (
            two.replacen("radius = 0.5", "radius = -0.5", 2).replacen(
                "radius = -0.5",
                "radius = 0.5",
                1,
            ),
            "filament[1].radius",
        ),
        (
            format!("{two}[boundary]\nstart = {{ condition = \"pinned\" }}\n"),
            "boundary: ends are held or loaded on a single filament",
        ),
        (
            two.replace(
                "[environment]",
                "[environment]\npressure = { chi = 1.0, target_area = 0.5 }",
            ),
            "environment.pressure is for a single ring",
        ),
        (
            two.replacen("position = [0.6, 0.0]", "position = [0.6, nan]", 1),
            "filament[1].position",
        ),
        (
            two.replacen(
                "position = [0.6, 0.0]",
                "position = [0.6, 0.0]\nvelocity = [1.0, 0.0]",
                1,
            )
            .replace(
                "[environment]",
                "[material]\ndensity = 0.0\n[environment]\nfriction = 1.0",
            ),
            "filament[1].velocity is an initial velocity; an overdamped filament",
        ),
        (
            format!(
                "{}[[filament]]\nshape = \"periodic\"\nlength = 1.0\nvertices = 32\n{contact}{time}",
                ring(0.0)
            ),
            "filament[1]: a periodic filament is the only filament of its scenario",
        ),
    ];
    assert_refused(&cases);
}

/// A run of colliding rings killed (SIGKILL) between two checkpoints, during the
/// collision, resumes to the same files, bit for bit, as the run left alone.
#[test]
fn a_killed_run_of_colliding_rings_resumes_bit_for_bit() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let base = std::env::temp_dir().join(format!("oddrod-filaments-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("two.toml");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/two_rings_collide.toml"),
    )
    .unwrap()
    .replace(
        "output_interval = 0.02",
        "output_interval = 0.002\n[output]\ncheckpoint_every = 5\nplots = false",
    );
    std::fs::write(&file, text).unwrap();
    let run = |out: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_oddrod"))
            .args([
                "run",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ])
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    };
    let checkpoint_step = |dir: &std::path::Path| {
        std::fs::read_to_string(dir.join("checkpoint.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["simulation"]["steps_taken"].as_u64())
            .unwrap_or(0)
    };
    let (whole, cut) = (base.join("whole"), base.join("cut"));
    assert!(run(&whole).wait().unwrap().success());
    let mut child = run(&cut);
    let start = Instant::now();
    // The rings touch from about step 170: kill it after a checkpoint in the collision.
    while checkpoint_step(&cut) < 250 && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(7));
    child.kill().unwrap();
    child.wait().unwrap();
    let killed_at = checkpoint_step(&cut);
    assert!(
        (250..1600).contains(&killed_at),
        "killed at step {killed_at}"
    );
    let status = Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .args(["resume", cut.to_str().unwrap(), "--quiet"])
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["series.csv", "frames.npz"] {
        let same = std::fs::read(whole.join(f)).unwrap() == std::fs::read(cut.join(f)).unwrap();
        assert!(same, "{f} differs after resuming from step {killed_at}");
    }
    println!("resumed from step {killed_at}");
}

/// `--set filament.KEY=…` on several `[[filament]]` tables sets it in every one.
#[test]
fn an_override_of_a_filament_key_sets_it_in_every_filament() {
    let text = "[[filament]]\nshape = \"ring\"\nradius = 0.5\nvertices = 32\nposition = [-0.6, 0.0]\n\
                [[filament]]\nshape = \"ring\"\nradius = 0.5\nvertices = 32\nposition = [0.6, 0.0]\n\
                [time]\ndt = 0.01\nduration = 0.1\noutput_interval = 0.1\n";
    let scenario = Scenario::parse(text, &["filament.vertices=48".into()]).unwrap();
    assert!(scenario.filament.all().iter().all(|f| f.vertices == 48));
    assert_eq!(scenario.filament.all()[1].position, Some([0.6, 0.0]));
}
