//! Clamps that turn (`turn = [[t, angle], …]` on a clamped end).
//!
//! * A propped cantilever (clamped, roller at the other end) whose clamp is turned by a
//!   small angle θ settles to the beam-theory deflection `w = θ (s − 3s²/2L + s³/2L²)`,
//!   converging at second order in Δs; the held end stays where it was to round-off.
//! * A clamp turned back and forth along a path shakes a free filament: the energy
//!   budget (the clamp's work counted with the supports') closes to the scheme's second
//!   order in dt, without dissipation and with bending viscosity (whose hinge at the
//!   clamp the clamp drives), and without that work it would not.
//! * A viscous filament turns rigidly with its clamp: viscosity resists bending, not
//!   rotation.
//! * An inverted shallow arch whose clamps turn outward snaps where shallow-arch theory
//!   says, at α = 2√(ΔL/L) (extrapolated to a still turn: 1.995).
//! * A turn on an end that is not clamped is refused by key.

use oddrod::output::Recorder;
use oddrod::output::warnings::relative_budget_error;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

/// The largest deviation from beam theory of a propped cantilever of `n` vertices whose
/// clamp turned by `theta`, relative to the largest deflection; how far its clamped end
/// moved; and its bending energy relative to beam theory's `(3B/2L) θ²`.
fn propped_cantilever(n: usize, theta: f64) -> (f64, f64, f64) {
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = {n}\n\
         [material]\ndensity = 0.0\nviscosity = 0.0\n[environment]\nfriction = 1.0\n\
         [boundary]\nstart = {{ condition = \"clamped\", turn = [[0.5, {theta}]] }}\n\
         end = {{ condition = \"roller\" }}\n\
         [time]\ndt = 2e-3\nduration = 2.0\noutput_interval = 0.5\n[output]\nframes = false\n"
    );
    let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
    let start = sim.model.rod.positions[0];
    let mut recorder = Recorder::new(false);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    let x = &sim.model.rod.positions;
    let beam = |s: f64| theta * (s - 1.5 * s * s + 0.5 * s * s * s);
    let largest = beam(1.0 - 1.0 / 3f64.sqrt());
    let off = x
        .iter()
        .map(|p| (p.y - beam(p.x)).abs())
        .fold(0.0, f64::max);
    let energy = sim.model.potential_energy() / (1.5 * theta * theta);
    (off / largest, (x[0] - start).norm(), energy)
}

#[test]
fn a_turned_clamp_bends_a_propped_cantilever_as_beam_theory_says() {
    let theta = 1e-3;
    let runs: Vec<(usize, (f64, f64, f64))> = [17, 33, 65]
        .into_iter()
        .map(|n| (n, propped_cantilever(n, theta)))
        .collect();
    for w in runs.windows(2) {
        let ((n0, (e0, _, u0)), (n1, (e1, _, u1))) = (w[0], w[1]);
        let refined = ((n1 - 1) as f64 / (n0 - 1) as f64).ln();
        let order = (e0 / e1).ln() / refined;
        let energy_order = ((u0 - 1.0) / (u1 - 1.0)).abs().ln() / refined;
        println!(
            "N = {n0} → {n1}: deviation {e0:.3e} → {e1:.3e}, order {order:.2}; energy / \
             beam theory's − 1 {:.3e} → {:.3e}, order {energy_order:.2}",
            u0 - 1.0,
            u1 - 1.0
        );
        assert!(order > 1.8 && order < 2.3, "order {order}");
        assert!(
            energy_order > 1.8 && energy_order < 2.3,
            "energy order {energy_order}"
        );
    }
    let (finest, moved, _) = runs[2].1;
    assert!(finest < 2e-4, "{finest}");
    assert!(moved < 1e-15, "the clamped end moved by {moved:e}");
}

/// A free filament shaken by its clamp, with bending viscosity `eta`: the largest budget
/// error relative to the energy that flowed, the clamp's work over the run, and the
/// smallest dissipation of the series.
fn shaken(dt: f64, eta: f64) -> (f64, f64, f64) {
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 32\n\
         [material]\nviscosity = {eta}\n\
         [boundary]\nstart = {{ condition = \"clamped\", \
         turn = [[0.5, 0.3], [1.5, -0.3], [2.0, 0.0]] }}\n\
         [time]\ndt = {dt}\nduration = 3.0\noutput_interval = {dt}\n[output]\nframes = false\n"
    );
    let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
    let mut recorder = Recorder::new(false);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    let (_, budget) = relative_budget_error(&sim, &recorder.series);
    let dissipation = recorder.series.column("dissipation").unwrap();
    let least = dissipation.iter().fold(f64::INFINITY, |m, &d| m.min(d));
    (budget, sim.stats.work.supports, least)
}

#[test]
fn a_clamp_turned_along_a_path_does_work_that_the_budget_counts() {
    let (coarse, work, _) = shaken(4e-3, 0.0);
    let (fine, _, _) = shaken(2e-3, 0.0);
    println!(
        "without viscosity the clamp did work {work:.4e}; budget off by {coarse:.2e} at \
         dt = 4e-3, {fine:.2e} at dt = 2e-3 of the energy that flowed"
    );
    assert!(work.abs() > 1e-2, "the clamp did no work: {work:e}");
    assert!(coarse < 1e-3, "{coarse:e}");
    assert!(
        coarse / fine > 3.0,
        "not second order: {coarse:e} → {fine:e}"
    );
    // With bending viscosity the clamp also drives the viscous hinge at its end: that
    // power is the clamp's, and the dissipation stays the viscosity's 2R ≥ 0.
    let (coarse, work, least) = shaken(4e-3, 1.0);
    let (fine, _, _) = shaken(2e-3, 1.0);
    println!(
        "with viscosity the clamp did work {work:.4e}; budget off by {coarse:.2e}, \
         {fine:.2e}; least dissipation {least:.2e}"
    );
    assert!(
        coarse < 1e-3 && coarse / fine > 3.0,
        "{coarse:e} → {fine:e}"
    );
    assert!(least >= 0.0, "negative dissipation {least:e}");
}

#[test]
fn only_a_clamped_end_turns() {
    for (condition, says) in [
        ("pinned", "only a clamped end can be turned"),
        ("sliding", "a sliding clamp's rails do not turn"),
    ] {
        let text = format!(
            "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 8\n\
             [boundary]\nend = {{ condition = \"{condition}\", turn = [[1.0, 0.1]] }}\n\
             [time]\ndt = 0.01\nduration = 0.1\noutput_interval = 0.1\n"
        );
        let e = Scenario::parse(&text, &[]).expect_err(condition);
        assert!(
            e.0.contains("boundary.end.turn") && e.0.contains(says),
            "{condition}: {e}"
        );
    }
    let text = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 8\n\
         [boundary]\nstart = { condition = \"clamped\", turn = [[1.0, 0.1], [0.5, 0.0]] }\n\
         [time]\ndt = 0.01\nduration = 0.1\noutput_interval = 0.1\n";
    let e = Scenario::parse(text, &[]).expect_err("times out of order");
    assert!(e.0.contains("boundary.start.turn[1][0]"), "{e}");
}

/// The clamp angle α at which an inverted arch, compressed by `d` (end shortening over
/// length), snaps when both clamps turn outward at the rate α̇ = 3√d / `ramp`: the first
/// time its midpoint crosses zero.
fn snapping_angle(d: f64, ramp: f64, dt: f64) -> f64 {
    use oddrod::constraints::Path;
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 64\n\
         perturbation = [{{ mode = 1, amplitude = -1e-3 }}]\n\
         [material]\nviscosity = 0.0\n[environment]\nfriction = 1.0\n\
         [boundary]\nstart = {{ condition = \"clamped\" }}\n\
         end = {{ condition = \"clamped\", path = [[1.0, {}, 0.0]] }}\n\
         [time]\ndt = {dt}\nduration = 1.0\noutput_interval = 1.0\n",
        -d
    );
    let mut model = oddrod::scenario::build(&Scenario::parse(&text, &[]).unwrap()).unwrap();
    // Turned in code, from the initial shape's end tangents to horizontal by t = 1, then
    // outward (the arch's natural side is up) at a steady rate.
    let top = 3.0 * d.sqrt();
    let [a, b] = model.rod.rest.held_tangents.map(|t| t.y.atan2(t.x));
    let until = 1.0 + ramp;
    model.rod.rest.clamp_turns = [
        Path::new([(1.0, -a), (until, top - a)]),
        Path::new([(1.0, -b), (until, -top - b)]),
    ];
    let mut integrator = oddrod::integrator::Integrator::new(&model, Default::default()).unwrap();
    let middle = |m: &oddrod::model::Model| m.rod.positions[32].y;
    while model.rod.time < 1.0 - 0.5 * dt {
        integrator.step(&mut model, dt).unwrap();
    }
    assert!(
        middle(&model) < -0.5 * d.sqrt(),
        "not inverted: {}",
        middle(&model)
    );
    while middle(&model) < 0.0 {
        integrator.step(&mut model, dt).unwrap();
        assert!(model.rod.time < until, "never snapped");
    }
    top * (model.rod.time - 1.0) / ramp
}

/// Rotation-driven snapping. A shallow clamped–clamped arch compressed by d, its clamps
/// turned outward by ±α, is `w = C (cos τu − cos(τ/2))` (u = s − ½, L = 1) under the
/// compression τ²B, with `C = α / (τ sin(τ/2))` from the slopes and `½∫w′² = d`, so that
/// `α²/d = 4τ sin²(τ/2) / (τ − sin τ)`. Its inverted branch (2π < τ < 4π) loses
/// stability where the antisymmetric mode `tan(τ/2) = τ/2` (τ = 8.987) appears, and
/// there `α²/d − 4 ∝ cos(τ/2) (2 sin(τ/2) − τ cos(τ/2)) = 0`: it snaps at α = 2√d.
/// Turned at a finite rate it snaps late, by √rate (measured: halving the rate cuts the
/// delay by 1.43–1.48, about √2); extrapolated to rest, the simulation's threshold is
/// 2√d.
#[test]
fn an_inverted_arch_snaps_when_its_clamps_turn_past_twice_the_root_of_its_compression() {
    let d: f64 = 0.01;
    let (fast, slow) = (snapping_angle(d, 20.0, 2e-3), snapping_angle(d, 40.0, 2e-3));
    let (fast, slow) = (fast / d.sqrt(), slow / d.sqrt());
    let at_rest = slow - (fast - slow) / (2f64.sqrt() - 1.0);
    println!(
        "snaps at α/√d = {fast:.4} (ramp 20), {slow:.4} (ramp 40); extrapolated to a \
         still turn {at_rest:.4} (shallow-arch theory 2)"
    );
    assert!(2.0 < slow && slow < fast && fast < 2.1, "{fast} {slow}");
    assert!((at_rest - 2.0).abs() < 0.01, "{at_rest}");
}

/// A free filament whose clamp turns, with bending viscosity and nothing else to resist
/// it (overdamped, no friction), turns with the clamp as a rigid body: bending viscosity
/// resists the filament's bending, the rate of its turning angles relative to the clamp,
/// not its rotation. Checked against the initial line rotated by the clamp's angle.
#[test]
fn a_viscous_filament_turns_rigidly_with_its_clamp() {
    let text = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 32\n\
        [material]\ndensity = 0.0\nviscosity = 1.0\n\
        [boundary]\nstart = { condition = \"clamped\", turn = [[1.0, 1.0]] }\n\
        [time]\ndt = 0.01\nduration = 1.0\noutput_interval = 0.5\n[output]\nframes = false\n";
    let scenario = Scenario::parse(text, &[]).unwrap();
    let mut model = oddrod::scenario::build(&scenario).unwrap();
    let start = model.rod.positions.clone();
    let mut integrator = oddrod::integrator::Integrator::new(&model, Default::default()).unwrap();
    let mut off = 0.0f64;
    for _ in 0..100 {
        integrator.step(&mut model, 0.01).unwrap();
        let (s, c) = model.rod.time.sin_cos();
        for (x, x0) in model.rod.positions.iter().zip(&start) {
            let turned = oddrod::Vec2::new(c * x0.x - s * x0.y, s * x0.x + c * x0.y);
            off = off.max((x - turned).norm());
        }
    }
    println!("off the rigidly turned line by {off:.2e} at most (the tip travels 1.0)");
    assert!(off < 1e-5, "{off:e}");
}
