//! A run reports what cannot be trusted. The energy budget `E − E₀ − W` — the stored
//! energy's change less the energy the active forces injected, the dissipation took, the
//! driven supports did and the protocol's changes of conservative parameters made — closes
//! at the scheme's order, and `summary.json` warns (as stderr does) when a filament passes
//! through itself without contact, steps had to be split, the budget is off, a limit
//! cycle has not saturated, or the outputs alias the wave's frequency. A parameter set
//! in code between steps is booked as a protocol's change is, and checked as one.

use oddrod::output::{Recorder, Summary};
use oddrod::scenario::{RunStatus, Scenario, Simulation};

/// Runs `text` with `overrides` to the end; its summary and budget errors.
fn run(text: &str, overrides: &[&str]) -> (Summary, Vec<f64>) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::parse(text, &overrides).expect("scenario");
    let mut sim = Simulation::new(scenario).expect("simulation");
    let mut recorder = Recorder::new(false);
    let status = sim.run(&mut recorder, |_| {});
    assert_eq!(status, RunStatus::Completed);
    let summary = Summary::of(&sim, Some(&status)).with_analyses(&sim, &recorder.series);
    let budget = recorder
        .series
        .column("budget_error")
        .expect("budget_error");
    (summary, budget)
}

/// Orders of convergence between successive halvings of dt, from the largest
/// `|budget_error|` at each.
fn orders(text: &str, dts: &[f64], extra: &[&str]) -> Vec<f64> {
    let errors: Vec<f64> = dts
        .iter()
        .map(|dt| {
            let dt = format!("time.dt={dt}");
            let overrides: Vec<&str> = extra.iter().copied().chain([dt.as_str()]).collect();
            let (_, budget) = run(text, &overrides);
            budget.iter().fold(0.0f64, |m, e| m.max(e.abs()))
        })
        .collect();
    println!("max |budget_error| at dt = {dts:?}: {errors:?}");
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

const ACTIVE_RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\n\
    perturbation = [{ mode = 2, amplitude = 0.2 }, { mode = 3, amplitude = 0.1 }]\n\
    [material]\nzeta = 2.0\n[environment]\nfriction = 1.0\n\
    [time]\ndt = 0.02\nduration = 4\noutput_interval = 0.04\n[output]\nframes = false\n";

#[test]
fn the_budget_of_an_active_dissipative_frictional_ring_closes_at_second_order() {
    // ζ = 2 injects about 220 energy units by t = 4, viscosity and friction take them
    // (the stored energy goes from 4.6 to 10.3). Measured: 9.4e-5, 2.4e-5, 5.9e-6.
    let orders = orders(ACTIVE_RING, &[0.02, 0.01, 0.005], &[]);
    println!("orders {orders:.2?}");
    assert!(orders.iter().all(|&p| p > 1.9), "{orders:?}");
}

#[test]
fn the_budget_counts_the_work_of_driven_supports_and_of_parameter_ramps() {
    // A clamped–clamped active filament compressed by a driven clamp: the clamp does the
    // work that buckles it. Measured: 3.7e-2, 9.5e-3 at dt = 1e-3, 5e-4 over t = 4.
    let clamped = include_str!("../examples/clamped_compression.toml");
    let orders_clamped = orders(clamped, &[1e-3, 5e-4], &["time.duration=4"]);
    // The active ring with its bending rigidity ramped from 1 to 3 over t ∈ [1, 3]: the
    // ramp's energy change at fixed shape is work done from outside (7.5 energy units,
    // which the budget would miss without it). Measured: 1.7e-4, 4.3e-5.
    let ramped =
        format!("{ACTIVE_RING}[[protocol]]\nat = 1.0\nuntil = 3.0\nramp = {{ bending = 3.0 }}\n");
    let orders_ramped = orders(&ramped, &[0.02, 0.01], &[]);
    println!("orders: clamped {orders_clamped:.2?}, ramped {orders_ramped:.2?}");
    assert!(orders_clamped[0] > 1.9 && orders_ramped[0] > 1.9);
}

#[test]
fn a_ring_passing_through_itself_without_contact_is_warned_about() {
    // The set-up example's ring at ζ = 4 (Fig. 5d's m = 2 regime) without contact: its
    // saturated wave folds it through itself.
    let (summary, _) = run(
        include_str!("../examples/ring_hopf.toml"),
        &["material.zeta=4", "time.duration=30", "output.plots=false"],
    );
    println!("{:#?}", summary.warnings);
    assert!(
        summary
            .warnings
            .iter()
            .any(|w| w.contains("passes through itself")),
        "{:?}",
        summary.warnings
    );
}

#[test]
fn a_wave_the_outputs_alias_is_warned_about_and_its_frequency_is_measured_by_steps() {
    // The set-up example's ring at ζ = 2, saturated by t ≈ 30, with outputs every 0.1
    // and every 1.2: at 1.2 its wave turns by more than π between rows, and the outputs
    // alone read the wrong frequency, of the wrong sign.
    let text = include_str!("../examples/ring_hopf.toml");
    let settings = ["material.zeta=2", "time.duration=60", "output.plots=false"];
    let (fine, _) = run(text, &settings);
    let sparse_settings: Vec<&str> = settings
        .iter()
        .copied()
        .chain(["time.output_interval=1.2"])
        .collect();
    let (sparse, _) = run(text, &sparse_settings);
    let (f, s) = (fine.limit_cycle.unwrap(), sparse.limit_cycle.unwrap());
    println!(
        "ω: {:?} (outputs {:.4}) at 0.1; {:?} (outputs {:.4}) at 1.2",
        f.angular_frequency, f.output_frequency, s.angular_frequency, s.output_frequency
    );
    let (wf, ws) = (f.angular_frequency.unwrap(), s.angular_frequency.unwrap());
    assert!((wf - f.output_frequency).abs() < 1e-3 * wf.abs());
    assert!(
        (ws - wf).abs() < 1e-3 * wf.abs(),
        "the steps see the same wave"
    );
    assert!(s.output_frequency * wf < 0.0, "the sparse outputs alias it");
    assert!(fine.warnings.is_empty(), "{:?}", fine.warnings);
    assert!(
        sparse.warnings.iter().any(|w| w.contains("aliases")),
        "{:?}",
        sparse.warnings
    );
}

#[test]
fn a_limit_cycle_still_growing_is_warned_about() {
    // Just above threshold (ζ_c = 1.3416 for r = 1), the wave grows for hundreds of time
    // units: at t = 100 it is far from saturated.
    let (summary, _) = run(
        include_str!("../examples/ring_hopf.toml"),
        &["material.zeta=1.36", "output.plots=false"],
    );
    let cycle = summary.limit_cycle.unwrap();
    println!(
        "drift {:+.3}: {:?}",
        cycle.amplitude_drift, summary.warnings
    );
    assert!(cycle.amplitude_drift > 0.01);
    assert!(summary.warnings.iter().any(|w| w.contains("not saturated")));
}

#[test]
fn split_steps_and_a_budget_off_by_more_than_a_permille_are_warned_about() {
    // The collapsing ring of the contact example at ten times its pressure and dt = 0.01:
    // its steps into contact split, and the barrier's impacts at that step break the
    // energy budget by more than 0.1% of the energy that flowed.
    let (summary, _) = run(
        include_str!("../examples/ring_collapse_contact.toml"),
        &[
            "environment.pressure.chi=100",
            "time.dt=0.01",
            "time.duration=2",
            "output.plots=false",
        ],
    );
    println!(
        "{} splits, relative budget error {:.2e}: {:?}",
        summary.split_steps, summary.relative_budget_error, summary.warnings
    );
    assert!(summary.warnings.iter().any(|w| w.contains("split")));
    assert!(summary.warnings.iter().any(|w| w.contains("energy budget")));
}

#[test]
fn momentum_drift_is_not_reported_where_momentum_is_not_conserved() {
    let (held, _) = run(
        include_str!("../examples/clamped_compression.toml"),
        &["time.duration=0.5", "output.plots=false"],
    );
    assert_eq!(held.momentum_drift, None);
    assert_eq!(
        held.conservation.as_deref(),
        Some("not conserved: held vertices")
    );
    let (free, _) = run(
        include_str!("../examples/ring_hopf.toml"),
        &["time.duration=1", "output.plots=false"],
    );
    assert!(free.momentum_drift.unwrap() < 1e-12);
    assert_eq!(free.conservation, None);
}

/// A parameter set between steps in code is booked as a protocol's is: bending doubled
/// on a bent passive ring doubles its stored energy (all bending), work from outside, and the
/// budget stays closed; an unknown name or a value outside the range is refused.
#[test]
fn a_parameter_set_in_code_is_booked_as_work_and_checked() {
    let scenario = Scenario::parse(ACTIVE_RING, &["material.zeta=0".into()]).unwrap();
    let mut sim = Simulation::new(scenario).unwrap();
    let mut recorder = Recorder::new(false);
    let stop_at = |n: u64| {
        move |step: u64| {
            if step >= n {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        }
    };
    sim.run_until(&mut recorder, stop_at(50));
    let before = sim.model.potential_energy();
    sim.set_parameter("bending", 2.0).unwrap();
    let booked = sim.stats.work.parameters;
    println!(
        "bending 1 → 2: stored energy {before:.6} → {:.6}, booked {booked:.6}",
        sim.model.potential_energy()
    );
    assert!(
        (booked - before).abs() < 1e-12 * before,
        "{booked} vs {before}"
    );
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    let budget = recorder.series.column("budget_error").unwrap();
    let worst = budget.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(
        worst < 1e-3 * booked,
        "the budget missed the change: {worst:e}"
    );
    let unknown = sim.set_parameter("bendig", 2.0).unwrap_err();
    assert!(
        unknown.0.contains("unknown parameter `bendig`") && unknown.0.contains("bending"),
        "{unknown}"
    );
    let negative = sim.set_parameter("bending", -1.0).unwrap_err();
    assert!(negative.0.contains("bending must be ≥ 0"), "{negative}");
    assert_eq!(sim.model.parameter("bending"), Some(2.0));
}
