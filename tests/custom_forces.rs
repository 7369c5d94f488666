//! Forces written outside the crate.
//!
//! * A force sees the time of the state it is evaluated at: the step's midpoint, and a
//!   split step's own midpoints.
//! * A force without an analytic Jacobian runs on the finite-difference default, and
//!   steps as its analytic twin does; the exported checker tells the two apart from a
//!   wrong Jacobian.
//! * A model whose forces change after its integrator was built is refused, not
//!   stepped with stale information.

mod common;

use std::sync::Mutex;

use common::*;
use oddrod::Vec2;
use oddrod::forces::*;

/// The example's force, `f = F₀ sin(k x − ω t) ŷ` per length, with its analytic
/// Jacobian.
#[path = "../examples/custom_force.rs"]
#[allow(dead_code)]
mod example;

use example::TravellingTraction as AnalyticTraction;

/// The same force without its Jacobian: the finite-difference default.
#[derive(Debug)]
struct TravellingTraction(AnalyticTraction);

impl Force for TravellingTraction {
    fn name(&self) -> &'static str {
        "travelling traction (finite differences)"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Active
    }

    fn exerts_net_load(&self) -> bool {
        true
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        self.0.add_force(state, out);
    }
}

const FILAMENT: &str = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 24\n\
    perturbation = [{ mode = 2, amplitude = 0.05 }]\n[environment]\nfriction = 1.0\n\
    [time]\ndt = 0.01\nduration = 1\noutput_interval = 0.1\n";

fn analytic() -> AnalyticTraction {
    AnalyticTraction {
        strength: 0.8,
        wavenumber: 2.0 * std::f64::consts::PI,
        frequency: 3.0,
    }
}

fn traction() -> TravellingTraction {
    TravellingTraction(analytic())
}

/// The finite-difference default matches the analytic Jacobian (to the checker's
/// accuracy), a deliberately wrong Jacobian does not, and the built-in forces pass.
#[test]
fn the_jacobian_checker_tells_right_from_wrong() {
    let model = model_from(FILAMENT);
    let geometry = model.geometry();
    let velocities: Vec<Vec2> = (0..24).map(|i| Vec2::new(0.1 * i as f64, -0.3)).collect();
    let state = RodState {
        rest: &model.rod.rest,
        positions: &model.rod.positions,
        velocities: &velocities,
        geometry: &geometry,
        time: 0.37,
    };
    let right = check_jacobian(&analytic(), &state);
    assert!(right.position < 1e-8 && right.velocity == 0.0, "{right:?}");
    // The default is the finite differences themselves.
    let default = check_jacobian(&traction(), &state);
    assert_eq!(default.position, 0.0, "{default:?}");

    /// The analytic traction with its Jacobian's sign flipped.
    #[derive(Debug)]
    struct Wrong(AnalyticTraction);
    impl Force for Wrong {
        fn name(&self) -> &'static str {
            "wrong"
        }
        fn kind(&self) -> ForceKind {
            ForceKind::Active
        }
        fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
            self.0.add_force(state, out);
        }
        fn add_jacobian(&self, s: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
            let flipped = JacobianScale {
                position: -scale.position,
                velocity: -scale.velocity,
            };
            self.0.add_jacobian(s, flipped, jac);
        }
    }
    let wrong = check_jacobian(&Wrong(analytic()), &state);
    assert!(wrong.position > 1.0, "{wrong:?}");

    for force in [
        Box::new(ElasticBending {
            rigidity: 1.3,
            spontaneous_curvature: -0.7,
        }) as Box<dyn Force>,
        Box::new(NonreciprocalMoment { zeta: 2.1 }),
        Box::new(BendingViscosity { eta: 0.8 }),
        Box::new(SubstrateFriction {
            tangential: 0.4,
            normal: 2.3,
        }),
    ] {
        let check = check_jacobian(force.as_ref(), &state);
        assert!(
            check.position < 1e-6 && check.velocity < 1e-6,
            "{}: {check:?}",
            force.name()
        );
    }
}

/// A force without an analytic Jacobian steps on the finite-difference default as its
/// analytic twin does (the Newton iteration converges to the same round-off).
#[test]
fn a_force_without_a_jacobian_steps_like_its_analytic_twin() {
    let run = |force: Box<dyn Force>| {
        let mut model = model_from(FILAMENT);
        model.forces.push(force);
        let mut integrator = integrator_for(&model);
        for _ in 0..100 {
            integrator.step(&mut model, 0.01).expect("step");
        }
        model.rod.positions
    };
    let numeric = run(Box::new(traction()));
    let twin = run(Box::new(analytic()));
    let gap = numeric
        .iter()
        .zip(&twin)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).norm()));
    let moved = numeric
        .iter()
        .zip(&model_from(FILAMENT).rod.positions)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).norm()));
    println!("moved {moved:.3e}, finite-difference and analytic runs differ by {gap:.1e}");
    assert!(moved > 1e-2, "the traction moved the filament");
    assert!(gap < 1e-10, "{gap:e}");
}

/// Records the time of every state the force is evaluated at (and exerts nothing).
#[derive(Debug, Default)]
struct Clock(Mutex<Vec<f64>>);

impl Force for Clock {
    fn name(&self) -> &'static str {
        "clock"
    }
    fn kind(&self) -> ForceKind {
        ForceKind::Conservative
    }
    fn add_force(&self, state: &RodState<'_>, _: &mut [Vec2]) {
        self.0.lock().unwrap().push(state.time);
    }
    fn add_jacobian(&self, _: &RodState<'_>, _: JacobianScale, _: &mut JacobianBlocks) {}
}

/// A force sees the midpoint time of the step that evaluates it; on a split step, the
/// midpoints of the halves it is taken as.
#[test]
fn a_force_sees_the_time_of_its_step() {
    let text = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\n\
        perturbation = [{ mode = 2, amplitude = 0.3 }]\n[material]\nzeta = 2.0\n\
        [time]\ndt = 0.2\nduration = 2\noutput_interval = 0.2\n";
    let clock = std::sync::Arc::new(Clock::default());
    #[derive(Debug)]
    struct Shared(std::sync::Arc<Clock>);
    impl Force for Shared {
        fn name(&self) -> &'static str {
            "clock"
        }
        fn kind(&self) -> ForceKind {
            ForceKind::Conservative
        }
        fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
            self.0.add_force(state, out);
        }
        fn add_jacobian(&self, _: &RodState<'_>, _: JacobianScale, _: &mut JacobianBlocks) {}
    }
    let mut model = model_from(text);
    model.forces.push(Box::new(Shared(clock.clone())));
    let mut integrator = integrator_for(&model);
    let dt = 0.4;
    let mut split = None;
    for _ in 0..25 {
        let t0 = model.rod.time;
        clock.0.lock().unwrap().clear();
        let info = integrator.step(&mut model, dt).expect("step");
        let times = clock.0.lock().unwrap().clone();
        if info.substeps == 1 {
            assert!(
                times.iter().all(|&t| t == t0 + 0.5 * dt),
                "a whole step evaluated at {times:?}, from t = {t0}"
            );
        } else if split.is_none() {
            split = Some((t0, info.substeps, times));
        }
    }
    let (t0, substeps, times) = split.expect("a step was split");
    println!("a step from t = {t0} split into {substeps}: forces at {times:?}");
    // The failed whole step at its midpoint, then each half at its own.
    assert!(times.contains(&(t0 + 0.25 * dt)), "{times:?}");
    let last = *times.last().unwrap();
    assert!(
        (last - (t0 + dt - 0.5 * dt / substeps as f64)).abs() < 1e-12,
        "{times:?}"
    );
}

/// Forces added to a model after its integrator was built are not stepped stale.
#[test]
fn a_model_changed_under_its_integrator_is_refused() {
    let mut model = model_from(FILAMENT);
    let mut integrator = integrator_for(&model);
    integrator.step(&mut model, 0.01).expect("step");
    model.forces.push(Box::new(traction()));
    let error = integrator
        .step(&mut model, 0.01)
        .expect_err("stale integrator");
    assert!(
        error.to_string().contains("build a new Integrator"),
        "{error}"
    );
    let mut fresh = integrator_for(&model);
    fresh
        .step(&mut model, 0.01)
        .expect("a new integrator steps");
}

/// A model extended in code runs as a simulation with outputs, checkpoints and a protocol
/// that ramps the custom force's own parameter: stopped inside the ramp and continued
/// from its checkpoint (the model rebuilt the same way), its outputs are bit for bit an
/// uninterrupted run's. A protocol naming a parameter no force of the model owns is
/// refused.
#[test]
fn a_model_built_in_code_runs_with_outputs_and_resumes() {
    use oddrod::output::{Checkpoint, RunFiles};
    use oddrod::scenario::{RunStatus, Scenario, Simulation};
    // The protocol ramps the custom force's own parameter; the stop falls inside the ramp.
    let text = FILAMENT.replace("duration = 1", "duration = 2")
        + "[[protocol]]\nat = 0.5\nuntil = 1.5\nramp = { traction = 0.0 }\n";
    let scenario = Scenario::parse(&text, &[]).unwrap();
    let model = || {
        let mut model = oddrod::scenario::build(&scenario).unwrap();
        model.forces.push(Box::new(analytic()));
        model
    };
    let base = std::env::temp_dir().join(format!("oddrod-custom-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (clean, stopped) = (base.join("clean"), base.join("stopped"));
    for (dir, stop) in [(&clean, u64::MAX), (&stopped, 77)] {
        std::fs::create_dir_all(dir).unwrap();
        let mut sim = Simulation::with_model(scenario.clone(), model()).unwrap();
        let mut files = RunFiles::create(dir, &sim).unwrap();
        let status = sim.run_until(&mut files, stop_after(stop));
        files.finish(&sim, &status).unwrap();
    }
    let checkpoint = Checkpoint::read(&stopped).unwrap();
    let mut sim = Simulation::restore_with_model(checkpoint.simulation, model()).unwrap();
    let mut files = RunFiles::reopen(&stopped, &sim, checkpoint.outputs).unwrap();
    let status = sim.run(&mut files, |_| {});
    assert_eq!(status, RunStatus::Completed);
    assert_eq!(
        sim.model.parameter("traction"),
        Some(0.0),
        "the ramp ended at 0"
    );
    files.finish(&sim, &status).unwrap();
    assert_same_outputs(&clean, &stopped);
    let orphan = Scenario::parse(&text.replace("traction", "tractor"), &[]).unwrap();
    let refused = Simulation::with_model(orphan, model()).expect_err("unknown parameter");
    assert!(
        refused.0.contains("unknown parameter `tractor`"),
        "{refused}"
    );
    // The traction did work on the filament: the series shows it in active_power.
    let series = std::fs::read_to_string(clean.join("series.csv")).unwrap();
    let header: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let column = header.iter().position(|&c| c == "active_power").unwrap();
    let powered = series.lines().skip(2).any(|l| {
        l.split(',')
            .nth(column)
            .unwrap()
            .parse::<f64>()
            .unwrap()
            .abs()
            > 1e-6
    });
    assert!(powered, "no active power from the custom force");
}
