//! Open filaments: supports, loads, prescribed motion and substrates.
//!
//! * Euler buckling: under a compressive end load P a pinned–pinned column (pinned and
//!   roller ends) buckles above π²A/L², a clamped–clamped one (clamped and sliding-clamp
//!   ends) above 4π²A/L²; 2% below, a small deflection decays, 2% above it grows.
//! * A clamp driven inward at a prescribed rate moves exactly as prescribed and holds.
//! * A cantilever under an end torque τ bends into an arc of curvature −τ/A.
//! * Friction: a ring's symmetric travelling wave does not move its centre of mass on an
//!   isotropic substrate (nor, by symmetry, on an anisotropic one); an open filament's
//!   wave makes it crawl on an anisotropic substrate, the same way every time.

use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

fn run(text: &str, overrides: &[String]) -> Simulation {
    let mut sim = Simulation::new(Scenario::parse(text, overrides).unwrap()).unwrap();
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    sim
}

/// Largest transverse deflection from the chord through the first vertex.
fn deflection(sim: &Simulation) -> f64 {
    let x = &sim.model.rod.positions;
    x.iter().map(|p| (p.y - x[0].y).abs()).fold(0.0, f64::max)
}

const COLUMN: &str = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 128\n\
    [material]\ndensity = 0.0\n[time]\ndt = 0.01\nduration = 10.0\noutput_interval = 1.0\n";

/// Deflection growth factor between t = 10 and t = 50 at load `fraction × critical`.
fn growth(ends: &str, seed: &str, critical: f64, fraction: f64) -> f64 {
    let load = fraction * critical;
    let text = format!("{COLUMN}[boundary]\n{ends}, force = [{}, 0.0] }}\n", -load).replace(
        "vertices = 128\n",
        &format!("vertices = 128\nperturbation = [{seed}]\n"),
    );
    let early = deflection(&run(&text, &[]));
    let late = deflection(&run(&text, &["time.duration=50".into()]));
    late / early
}

#[test]
fn pinned_column_buckles_at_the_euler_load() {
    let pc = std::f64::consts::PI.powi(2);
    let ends = "start = { condition = \"pinned\" }\nend = { condition = \"roller\"";
    let seed = "{ mode = 1, amplitude = 1e-4 }";
    let (below, above) = (growth(ends, seed, pc, 0.98), growth(ends, seed, pc, 1.02));
    println!("pinned–pinned: deflection ×{below:.3} at 0.98 P_c, ×{above:.3} at 1.02 P_c");
    assert!(below < 0.9 && above > 1.1);
}

#[test]
fn clamped_column_buckles_at_four_times_the_euler_load() {
    let pc = 4.0 * std::f64::consts::PI.powi(2);
    let ends = "start = { condition = \"clamped\" }\nend = { condition = \"sliding\"";
    // cos(2πx/L): zero slope at both ends, as the clamps require.
    let seed = "{ mode = 2, amplitude = 1e-4, phase = 1.5707963267948966 }";
    let (below, above) = (growth(ends, seed, pc, 0.98), growth(ends, seed, pc, 1.02));
    println!("clamped–clamped: deflection ×{below:.3} at 0.98 P_c, ×{above:.3} at 1.02 P_c");
    assert!(below < 0.9 && above > 1.1);
}

#[test]
fn driven_clamp_moves_as_prescribed_then_holds() {
    let text = format!(
        "{COLUMN}[boundary]\nstart = {{ condition = \"clamped\" }}\n\
         end = {{ condition = \"clamped\", velocity = [-0.02, 0.0], until = 5.0 }}\n"
    )
    .replace(
        "vertices = 128\n",
        "vertices = 128\nperturbation = [{ mode = 1, amplitude = 1e-3 }]\n",
    );
    let start = Simulation::new(Scenario::parse(&text, &[]).unwrap())
        .unwrap()
        .model
        .rod
        .positions
        .clone();
    let sim = run(&text, &[]);
    let x = &sim.model.rod.positions;
    let n = x.len();
    for i in [n - 2, n - 1] {
        let moved = x[i] - start[i];
        assert!(
            (moved.x + 0.1).abs() < 1e-12 && moved.y.abs() < 1e-12,
            "end vertex {i} moved {moved:?}"
        );
    }
    assert!((x[0] - start[0]).norm() < 1e-14);
    assert!(sim.stats.max_edge_error <= 1e-12);
    assert!(
        deflection(&sim) > 0.05,
        "compressed by 10%, the filament must bow out"
    );
}

#[test]
fn end_torque_bends_a_cantilever_into_an_arc() {
    let tau = 0.5;
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 64\n[material]\ndensity = 0.0\n\
         [boundary]\nstart = {{ condition = \"clamped\" }}\nend = {{ torque = {tau} }}\n\
         [time]\ndt = 0.05\nduration = 40.0\noutput_interval = 1.0\n"
    );
    let sim = run(&text, &[]);
    let kappa = sim.model.rod.curvatures();
    let interior = &kappa[2..kappa.len() - 1];
    let worst = interior.iter().map(|k| (k + tau).abs()).fold(0.0, f64::max);
    println!(
        "curvature along the cantilever: {:.6} … {:.6} (expected {:.6})",
        interior[0],
        interior[interior.len() - 1],
        -tau
    );
    assert!(worst < 1e-6, "not a uniform arc: deviation {worst:e}");
}

const RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
    [material]\nzeta = 3.0\n[time]\ndt = 5e-3\nduration = 40.0\noutput_interval = 0.1\n";

#[test]
fn a_ring_wave_does_not_move_its_centre_of_mass() {
    for friction in ["0.5", "{ tangential = 0.2, normal = 1.0 }"] {
        let sim = run(
            &format!("{RING}[environment]\nfriction = {friction}\n"),
            &[],
        );
        let drift = (sim.model.rod.centroid() - oddrod::Vec2::zeros()).norm();
        println!("friction {friction}: centre of mass moved {drift:.2e}");
        assert!(drift < 1e-9, "a symmetric wave must not crawl: {drift:e}");
    }
}

#[test]
fn an_open_filament_crawls_on_an_anisotropic_substrate() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/filament_crawling.toml"
    ))
    .unwrap();
    let short = [
        "time.duration=30".to_string(),
        "output.frames=false".to_string(),
    ];
    let (a, b) = (run(&text, &short), run(&text, &short));
    let (ca, cb) = (a.model.rod.centroid(), b.model.rod.centroid());
    assert_eq!(ca, cb, "runs must be reproducible");
    let x0 = Simulation::new(Scenario::parse(&text, &short).unwrap())
        .unwrap()
        .model
        .rod
        .centroid();
    let moved = ca - x0;
    println!("crawled {moved:?} in t = 30");
    // Waves travel towards +s (+x); the body crawls the other way.
    assert!(
        moved.x < -5.0,
        "the filament must crawl towards −x: {moved:?}"
    );
}
