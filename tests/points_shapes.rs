//! Filaments of any initial shape: `shape = "points"`, a polyline given inline or in a
//! CSV file, resampled to equal edges.
//!
//! * A square ring relaxes under bending (overdamped, inextensible) to the regular polygon
//!   of its perimeter: its area rises from 1 to that polygon's within 10⁻⁵, with every
//!   edge exact.
//! * A CSV file is read relative to the scenario file, a header row allowed, and the
//!   loaded scenario holds the points themselves.
//! * An open L-shaped filament, clamped at its start, runs with its supports.
//! * Bad polylines and bad files are refused with the key (and line) named.

use std::path::PathBuf;

use oddrod::Vec2;
use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oddrod-points-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const SQUARE: &str = "[filament]\nshape = \"points\"\n\
    points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]\nclosed = true\nvertices = 64\n\
    [material]\ndensity = 0.0\n\
    [time]\ndt = 0.02\nduration = 20.0\noutput_interval = 1.0\n[output]\nframes = false\n";

#[test]
fn a_square_ring_relaxes_towards_the_circle_of_its_perimeter() {
    let mut sim = Simulation::new(Scenario::parse(SQUARE, &[]).unwrap()).unwrap();
    let start = sim.model.rod.positions.clone();
    // 16 equal edges a side: the corners are vertices.
    for corner in [
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(0.0, 1.0),
    ] {
        assert!(start.iter().any(|p| (p - corner).norm() < 1e-14));
    }
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    // The discrete rod relaxes to the regular 64-gon of edge 1/16, area N ℓ² / (4 tan(π/N)),
    // which is within 8·10⁻⁴ of the circle of the perimeter, P²/4π.
    let area = oddrod::ddg::area(&sim.model.rod.positions);
    let n = 64.0;
    let polygon = n / 256.0 / (4.0 * (std::f64::consts::PI / n).tan());
    let circle = 16.0 / (4.0 * std::f64::consts::PI);
    println!(
        "area 1 → {area:.7} (regular polygon {polygon:.7}, circle {circle:.7}), edge error {:.1e}",
        sim.stats.max_edge_error
    );
    assert!((area / polygon - 1.0).abs() < 1e-5, "area {area}");
    assert!(sim.stats.max_edge_error < 1e-12);
}

#[test]
fn points_are_read_from_a_csv_file_beside_the_scenario() {
    let dir = scratch("csv");
    std::fs::write(dir.join("shape.csv"), "x,y\n0,0\n1,0\n1,1\n0,1\n").unwrap();
    let text = SQUARE.replace(
        "points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]",
        "file = \"shape.csv\"",
    );
    let file = dir.join("square.toml");
    std::fs::write(&file, &text).unwrap();
    // From another working directory: the file is found beside the scenario.
    let loaded = Scenario::load(&file, &[]).unwrap();
    assert_eq!(loaded.filament.file, None);
    assert_eq!(
        loaded.filament.points,
        Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    );
    let inline = Scenario::parse(SQUARE, &[]).unwrap();
    assert_eq!(loaded, inline, "a file's points are the inline points");
    // A bad row is named by its line.
    std::fs::write(dir.join("shape.csv"), "x,y\n0,0\n1;0\n").unwrap();
    let error = Scenario::load(&file, &[]).unwrap_err().0;
    assert!(
        error.contains("filament.file = \"shape.csv\": line 3: expected two finite numbers"),
        "{error}"
    );
}

#[test]
fn an_open_l_shaped_filament_runs_clamped() {
    let text = "[filament]\nshape = \"points\"\npoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]]\n\
        vertices = 31\n[material]\ndensity = 0.0\n\
        [boundary]\nstart = { condition = \"clamped\" }\n\
        [time]\ndt = 0.05\nduration = 30.0\noutput_interval = 1.0\n[output]\nframes = false\n";
    let mut sim = Simulation::new(Scenario::parse(text, &[]).unwrap()).unwrap();
    let rod = &sim.model.rod;
    assert_eq!(rod.positions.len(), 31);
    assert_eq!(*rod.positions.last().unwrap(), Vec2::new(1.0, 0.5));
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    // Without loads an elastic filament unbends: clamped along +x, it straightens along
    // +x, its end at (1.5, 0).
    let end = *sim.model.rod.positions.last().unwrap();
    println!("end {end:?}");
    assert!((end - Vec2::new(1.5, 0.0)).norm() < 1e-6, "end at {end:?}");
}

#[test]
fn bad_polylines_are_refused_by_key() {
    let with = |from: &str, to: &str| SQUARE.replace(from, to);
    let points = "points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]";
    let cases = [
        (
            with(
                points,
                "points = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]",
            ),
            "filament.points: the polyline crosses itself",
        ),
        (
            with(points, "points = [[0.0, 0.0], [1.0, 0.0]]"),
            "filament.points: 2 distinct points; a closed polyline needs at least 3",
        ),
        (
            with(points, "points = [[0.0, 0.0], [1.0, 0.0, 2.0]]"),
            "invalid length 3, expected two numbers",
        ),
        (
            with(points, ""),
            "filament.points (or filament.file) is required",
        ),
        (
            with("closed = true\n", "closed = true\nradius = 1.0\n"),
            "filament.radius is for rings and lines",
        ),
        (
            with(
                "closed = true\n",
                "closed = true\nperturbation = [{ mode = 2, amplitude = 0.1 }]\n",
            ),
            "filament.perturbation is for rings and lines",
        ),
        (
            with(points, &format!("{points}\nfile = \"shape.csv\"")),
            "give the points or a file, not both",
        ),
        (
            with(
                "[material]",
                "[boundary]\nstart = { condition = \"pinned\" }\n[material]",
            ),
            "boundary.start: a ring has no ends",
        ),
        (
            with("vertices = 64", "vertices = 3").replace(
                points,
                "points = [[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [0.0, 1.0]]",
            ),
            "3 vertices are too few to follow the polyline",
        ),
        (
            "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 16\nclosed = true\n\
             [time]\ndt = 0.1\nduration = 1.0\noutput_interval = 1.0\n"
                .to_string(),
            "filament.closed is for shape = \"points\"",
        ),
    ];
    for (text, mentions) in cases {
        let error = Scenario::parse(&text, &[]).unwrap_err().0;
        assert!(
            error.contains(mentions),
            "expected {mentions:?}, got {error:?}"
        );
    }
}

#[test]
fn a_sweep_reads_the_file_beside_its_scenario_from_anywhere() {
    let dir = scratch("sweep");
    std::fs::write(dir.join("shape.csv"), "0,0\n1,0\n1,1\n0,1\n").unwrap();
    let text = SQUARE
        .replace(
            "points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]",
            "file = \"shape.csv\"",
        )
        .replace("duration = 20.0", "duration = 0.2");
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    std::fs::rename(dir.join("shape.csv"), dir.join("scenarios/shape.csv")).unwrap();
    std::fs::write(dir.join("scenarios/square.toml"), text).unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .current_dir(&dir)
        .args([
            "sweep",
            "scenarios/square.toml",
            "--param",
            "zeta=0:1:2",
            "--out",
            "sweep",
            "--quiet",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let table = std::fs::read_to_string(dir.join("sweep/sweep.csv")).unwrap();
    assert_eq!(table.matches(",completed,").count(), 2, "{table}");
}

#[test]
fn a_run_starts_from_a_frame_of_an_earlier_run() {
    let dir = scratch("frame");
    let first = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\n\
        perturbation = [{ mode = 2, amplitude = 0.1 }]\n[material]\nzeta = 2.0\n\
        [time]\ndt = 0.01\nduration = 2.0\noutput_interval = 0.5\n[output]\nplots = false\n";
    std::fs::write(dir.join("first.toml"), first).unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_oddrod"))
        .current_dir(&dir)
        .args(["run", "first.toml", "--out", "first", "--quiet"])
        .status()
        .unwrap();
    assert!(status.success());
    let mut npz =
        ndarray_npy::NpzReader::new(std::fs::File::open(dir.join("first/frames.npz")).unwrap())
            .unwrap();
    let x: ndarray::Array2<f64> = npz.by_name("x.npy").unwrap();
    let y: ndarray::Array2<f64> = npz.by_name("y.npy").unwrap();
    let second = |extra: &str| {
        format!(
            "[filament]\nshape = \"points\"\nfile = \"first/frames.npz\"\nclosed = true\n{extra}\n\
             [time]\ndt = 0.01\nduration = 1.0\noutput_interval = 0.5\n"
        )
    };
    for (frame, row) in [
        ("", x.nrows() - 1),
        ("frame = 1\n", 1),
        ("frame = -2\n", x.nrows() - 2),
    ] {
        std::fs::write(
            dir.join("second.toml"),
            second(&format!("{frame}vertices = 64")),
        )
        .unwrap();
        let scenario = Scenario::load(&dir.join("second.toml"), &[]).unwrap();
        let sim = Simulation::new(scenario).unwrap();
        // Equal edges already: the frame's own vertices, to round-off.
        let off = sim
            .model
            .rod
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| (p - Vec2::new(x[(row, i)], y[(row, i)])).norm())
            .fold(0.0, f64::max);
        assert!(
            off < 1e-12,
            "frame {row}: {off:e} off the earlier run's vertices"
        );
    }
    std::fs::write(dir.join("second.toml"), second("frame = 9\nvertices = 64")).unwrap();
    let error = Scenario::load(&dir.join("second.toml"), &[]).unwrap_err().0;
    assert!(
        error.contains("filament.frame = 9 is not one of its 5 frames"),
        "{error}"
    );
}
