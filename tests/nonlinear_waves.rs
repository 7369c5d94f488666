//! The paper's nonlinear results (Figs. 6 and 7), as a user would run them.
//!
//! * Hopf bifurcation of the ring (r = 1, β = 0): seeded with a small m = 2 mode, the
//!   saturated amplitude follows √(ζ − ζ_c) with ζ_c within 1% of 3/√5, and the
//!   frequency near threshold is the linear prediction within 2%.
//! * A ring buckled by pressure (χ = 10, A₀ = 0.3 π r²) is static at ζ = 0 and travels
//!   after a step to ζ = 1, with its length conserved to 1e−12.
//! * A friction quench β: 15 → 0 at ζ = 4 takes the ring from an m = 3 to a saturated
//!   m = 2 travelling wave.

use oddrod::linear::{Parameters, ring_roots};
use oddrod::output::{Recorder, limit_cycle};
use oddrod::scenario::{RunStatus, Scenario, Simulation};
use oddrod::sweep::{PointOutcome, Sweep, SweptParameter};

fn run(text: &str, overrides: &[&str]) -> (Simulation, Recorder) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let mut sim = Simulation::new(Scenario::parse(text, &overrides).unwrap()).unwrap();
    let mut recorder = Recorder::new(false);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    (sim, recorder)
}

#[test]
fn hopf_bifurcation_of_the_ring() {
    let base = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{ mode = 2, amplitude = 1e-3 }]\n\
        [time]\ndt = 0.02\nduration = 800.0\noutput_interval = 0.1\n[output]\nframes = false\nplots = false\n";
    let sweep = Sweep {
        scenario: base.to_string(),
        overrides: vec![],
        parameters: vec!["zeta=1.37:1.40:4".parse::<SweptParameter>().unwrap()],
    };
    let dir = std::env::temp_dir().join(format!("oddrod-hopf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    sweep.prepare(&dir).unwrap();
    let outcomes = sweep.run(&dir, None, 2, |_, _| {}).unwrap();
    assert!(outcomes.iter().all(|(_, o)| *o == PointOutcome::Completed));
    let mut points = Vec::new();
    for (p, _) in &outcomes {
        let series = oddrod::output::Series::from_csv(
            &std::fs::read_to_string(Sweep::point_dir(&dir, p).join("series.csv")).unwrap(),
        )
        .unwrap();
        let cycle = limit_cycle(&series, 0.25, None).unwrap();
        assert!(
            cycle.amplitude_spread < 1e-3,
            "ζ = {}: not saturated ({:e})",
            p.values[0],
            cycle.amplitude_spread
        );
        assert_eq!(cycle.mode, 2);
        points.push((p.values[0], cycle.amplitude, cycle.output_frequency));
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Least squares of amp² = a (ζ − ζ_c).
    let n = points.len() as f64;
    let (mz, ma) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1 * p.1).sum::<f64>() / n,
    );
    let slope = points
        .iter()
        .map(|p| (p.0 - mz) * (p.1 * p.1 - ma))
        .sum::<f64>()
        / points.iter().map(|p| (p.0 - mz).powi(2)).sum::<f64>();
    let zeta_c = mz - ma / slope;
    let exact = 3.0 / 5f64.sqrt();
    println!("ζ, amplitude, ω: {points:?}");
    println!(
        "fitted ζ_c = {zeta_c:.5} (3/√5 = {exact:.5}, {:+.2}%), amplitude ≈ {:.3} √(ζ − ζ_c)",
        100.0 * (zeta_c / exact - 1.0),
        slope.sqrt()
    );
    assert!((zeta_c / exact - 1.0).abs() < 0.01);
    let (zeta, _, omega) = points[0];
    let linear = ring_roots(
        &Parameters {
            zeta,
            ..Default::default()
        },
        1.0,
        2,
    )[0];
    println!(
        "ω at ζ = {zeta}: {omega:.5}, linear Im λ₊ = {:.5}",
        linear.im
    );
    assert!(
        (omega / linear.im - 1.0).abs() < 0.02,
        "frequency {omega} vs linear {}",
        linear.im
    );
    let _ = std::fs::remove_dir_all(&dir);
}

const PRESSURE: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
    [environment]\npressure = { chi = 10.0, target_area = 0.9424777960769379 }\n\
    [time]\ndt = 5e-3\nduration = 60.0\noutput_interval = 0.1\n";

#[test]
fn pressure_buckled_ring_is_static_then_travels() {
    let (buckled, rec) = run(PRESSURE, &[]);
    let area = rec.series.column("area").unwrap();
    let kinetic = rec.series.column("kinetic").unwrap();
    let last = rec.series.rows.len() - 1;
    println!(
        "buckled: area {:.4} (circle {:.4}), kinetic energy {:.2e}",
        area[last],
        std::f64::consts::PI,
        kinetic[last]
    );
    assert!(
        area[last] < 0.6 * std::f64::consts::PI,
        "the ring must buckle"
    );
    assert!(
        kinetic[last] < 1e-10,
        "the passive buckled ring must come to rest"
    );
    let still = limit_cycle(&rec.series, 0.2, None).unwrap();
    assert!(
        still.output_frequency.abs() < 1e-6,
        "static at ζ = 0: ω = {}",
        still.output_frequency
    );
    assert!(buckled.stats.max_edge_error <= 1e-12);

    let steps = "[[protocol]]\nat = 60.0\nset = { zeta = 1.0 }\n";
    let (sim, rec) = run(&format!("{PRESSURE}{steps}"), &["time.duration=120"]);
    let moving = limit_cycle(&rec.series, 0.25, None).unwrap();
    println!(
        "after ζ → 1: ω = {:.3}, max edge error {:.1e}, length change {:.1e}",
        moving.output_frequency,
        sim.stats.max_edge_error,
        sim.model.rod.length() / sim.initial.length - 1.0
    );
    assert!(
        moving.output_frequency < -0.5,
        "the buckled shape must travel towards increasing s"
    );
    assert!(sim.stats.max_edge_error <= 1e-12);
    assert!((sim.model.rod.length() / sim.initial.length - 1.0).abs() <= 1e-12);
}

#[test]
fn friction_quench_hops_from_three_to_two() {
    let text = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\n\
        perturbation = [{ mode = 3, amplitude = 1e-3 }, { mode = 2, amplitude = 1e-4, phase = 0.7 }]\n\
        [material]\nzeta = 4.0\n[environment]\nfriction = 15.0\n\
        [time]\ndt = 5e-3\nduration = 100.0\noutput_interval = 0.05\n";
    let (_, before) = run(text, &[]);
    let three = limit_cycle(&before.series, 0.25, None).unwrap();
    assert_eq!(three.mode, 3, "β = 15 selects m = 3");
    assert!(three.amplitude_spread < 1e-3);
    let quench = "[[protocol]]\nat = 100.0\nset = { friction = 0.0 }\n";
    let (_, after) = run(&format!("{text}{quench}"), &["time.duration=200"]);
    let two = limit_cycle(&after.series, 0.2, None).unwrap();
    println!(
        "before: m = {} (amp {:.3}); after: m = {} (amp {:.3}, spread {:.1e}, ω {:.3})",
        three.mode,
        three.amplitude,
        two.mode,
        two.amplitude,
        two.amplitude_spread,
        two.output_frequency
    );
    assert_eq!(two.mode, 2, "β = 0 selects m = 2");
    assert!(two.amplitude_spread < 1e-3, "the m = 2 wave must saturate");
}
