//! Obstacles moving at a prescribed velocity (`[[obstacle]] velocity = [vx, vy]`).
//!
//! * A conveyor: a filament dropped at rest on a wall moving along itself at u, with
//!   Coulomb friction μ, is accelerated at μ g while it slips, then carried at the belt's
//!   speed; the run's energy budget (the belt's work counted as active power) stays
//!   within 10⁻⁶ of the energy that flowed. Overdamped on a substrate it is carried at
//!   the speed where its drag balances the friction of its slip, or slips at μ g/β.
//! * A disc driven through a resting ring pushes it ahead without any of the ring's
//!   segments reaching the disc where it is at each step's end (checked by the test's own
//!   distances); the ring ends ahead of the disc, moving with it.
//! * A disc driven fast (0.2 a step, more than the thickness and an edge) into a coarse
//!   ring never passes through it: every step's motion is guarded in the disc's frame.
//! * So does a disc swept fast along a path whose corners fall inside steps: each
//!   step's motion is guarded stretch by stretch between the path's knots.

mod common;

use common::{barrier_rest_fraction, segment_distance};
use oddrod::Vec2;
use oddrod::output::Recorder;
use oddrod::output::warnings::relative_budget_error;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

/// The smallest gap between a ring's segments and a disc.
fn ring_gap(x: &[Vec2], center: Vec2, radius: f64) -> f64 {
    let n = x.len();
    (0..n)
        .map(|j| segment_distance(center, x[j], x[(j + 1) % n]) - radius)
        .fold(f64::INFINITY, f64::min)
}

/// The filament's mean velocity along x.
fn mean_vx(sim: &Simulation) -> f64 {
    let rod = &sim.model.rod;
    rod.momentum().x / (rod.density * rod.rest.length())
}

#[test]
fn a_conveyor_belt_accelerates_a_filament_at_mu_g_then_carries_it() {
    let (g, h, mu, belt): (f64, f64, f64, f64) = (10.0, 0.05, 0.3, 0.5);
    let k = 1.0 / h.powi(3);
    // The wall where the barrier carries the weight, ρ g per length.
    let y0 = barrier_rest_fraction(g, h, k) * h;
    let text = format!(
        "[filament]\nshape = \"points\"\npoints = [[0.0, 0.0], [1.0, 0.0]]\nvertices = 17\n\
         [material]\nviscosity = 0.0\n\
         [environment]\nfield = [0.0, {}]\ncontact = {{ thickness = {h}, slip_velocity = 1e-4 }}\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [0.0, {}]\nnormal = [0.0, 1.0]\n\
         velocity = [{belt}, 0.0]\nfriction = {mu}\n\
         [time]\ndt = 1e-3\nduration = 1.0\noutput_interval = 0.01\n[output]\nframes = false\n",
        -g, -y0
    );
    let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
    let mut recorder = Recorder::new(false);
    // Slipping until u/(μg) = 1/6.
    let status = sim.run_until(&mut recorder, |step| {
        if step >= 100 {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    });
    assert!(matches!(status, RunStatus::Stopped(_)), "{status:?}");
    let slipping = mean_vx(&sim);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    let carried = mean_vx(&sim);
    let (_, budget) = relative_budget_error(&sim, &recorder.series);
    println!(
        "at t = 0.1: {slipping:.7} (μ g t = {:.7}); at t = 1: {carried:.7} (belt {belt}); \
         budget off by {budget:.1e} of the energy that flowed",
        mu * g * 0.1
    );
    assert!((slipping / (mu * g * 0.1) - 1.0).abs() < 1e-6, "{slipping}");
    assert!((carried - belt).abs() < 1e-6, "{carried}");
    assert!(
        budget < 1e-6,
        "the belt's work is not in the budget: {budget:e}"
    );
}

/// Overdamped (ρ = 0) on a substrate of drag β, a filament on the belt is carried at the
/// speed where the drag balances the smoothed friction of its slip `s = u − v`,
/// `β v = μ g (2 s/ε − s²/ε²)`, when the belt is slower than `μ g/β`, and slides behind
/// it at `μ g/β` when faster; at dt = 10⁻³ and 10⁻², from the first step (the belt starts
/// at full speed under a filament at rest), with the budget closed.
#[test]
fn an_overdamped_filament_on_a_conveyor_is_carried_or_slips_at_mu_g_over_beta() {
    let (g, h, mu, belt, slip): (f64, f64, f64, f64, f64) = (10.0, 0.05, 0.3, 0.5, 1e-4);
    let y0 = barrier_rest_fraction(g, h, 1.0 / h.powi(3)) * h;
    for (beta, dt) in [(2.0, 1e-3), (2.0, 1e-2), (10.0, 1e-3), (10.0, 1e-2)] {
        let text = format!(
            "[filament]\nshape = \"points\"\npoints = [[0.0, 0.0], [1.0, 0.0]]\nvertices = 17\n\
             [material]\nviscosity = 0.0\ndensity = 0.0\n\
             [environment]\nfriction = {beta}\nfield = [0.0, {}]\n\
             contact = {{ thickness = {h}, slip_velocity = {slip} }}\n\
             [[obstacle]]\nshape = \"wall\"\npoint = [0.0, {}]\nnormal = [0.0, 1.0]\n\
             velocity = [{belt}, 0.0]\nfriction = {mu}\n\
             [time]\ndt = {dt}\nduration = 0.5\noutput_interval = 0.1\n[output]\nframes = false\n",
            -g, -y0
        );
        let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
        let mut recorder = Recorder::new(false);
        assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
        let expected = if belt < mu * g / beta {
            // β (u − s) = μ g (2 s/ε − s²/ε²): the root s < ε.
            let (a, b, c) = (
                mu * g / (slip * slip),
                2.0 * mu * g / slip + beta,
                beta * belt,
            );
            belt - (b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
        } else {
            mu * g / beta
        };
        let v = sim.model.rod.velocities.iter().map(|v| v.x).sum::<f64>() / 17.0;
        let (_, budget) = relative_budget_error(&sim, &recorder.series);
        println!("β = {beta}, dt = {dt:e}: {v:.10} (expected {expected:.10}); budget {budget:.1e}");
        assert!((v / expected - 1.0).abs() < 1e-9, "{v} vs {expected}");
        assert!(budget < 1e-6, "budget off by {budget:e}");
    }
}

fn pushing(speed: f64, dt: f64, vertices: usize, duration: f64) -> String {
    format!(
        "[filament]\nshape = \"ring\"\nradius = 0.5\nvertices = {vertices}\n\
         [environment]\nfriction = 1.0\ncontact = {{ thickness = 0.05 }}\n\
         [[obstacle]]\nshape = \"disc\"\ncenter = [-1.0, 0.0]\nradius = 0.2\n\
         velocity = [{speed}, 0.0]\n\
         [time]\ndt = {dt}\nduration = {duration}\noutput_interval = {duration}\n\
         [output]\nframes = false\n"
    )
}

/// Steps `text`'s model for `steps` steps or until a step fails (with the reason, which
/// must name the disc); the smallest gap between the ring and the disc where it is at
/// each step's end, and the model.
fn step_and_check(text: &str, dt: f64, steps: usize) -> (f64, usize, oddrod::model::Model) {
    let scenario = Scenario::parse(text, &[]).unwrap();
    let spec = &scenario.obstacle[0];
    let [cx, cy] = spec.center.unwrap();
    // The disc's displacement at time t, computed here from the scenario's own numbers.
    let displacement = |t: f64| match (&spec.velocity, &spec.path) {
        (Some([vx, vy]), None) => Vec2::new(vx * t, vy * t),
        (None, Some(path)) => {
            let mut previous = [0.0, 0.0, 0.0];
            for &knot in path {
                if t < knot[0] {
                    let f = (t - previous[0]) / (knot[0] - previous[0]);
                    return Vec2::new(
                        previous[1] + f * (knot[1] - previous[1]),
                        previous[2] + f * (knot[2] - previous[2]),
                    );
                }
                previous = knot;
            }
            Vec2::new(previous[1], previous[2])
        }
        _ => panic!("a moving disc"),
    };
    let mut model = oddrod::scenario::build(&scenario).unwrap();
    let mut integrator = oddrod::integrator::Integrator::new(&model, Default::default()).unwrap();
    let radius = spec.radius.unwrap();
    let (mut closest, mut taken) = (f64::INFINITY, 0);
    for _ in 0..steps {
        match integrator.step(&mut model, dt) {
            Ok(_) => taken += 1,
            Err(e) => {
                println!("step {taken} failed: {e}");
                assert!(e.to_string().contains("obstacle 0"), "{e}");
                break;
            }
        }
        let center = Vec2::new(cx, cy) + displacement(model.rod.time);
        closest = closest.min(ring_gap(&model.rod.positions, center, radius));
    }
    (closest, taken, model)
}

#[test]
fn a_driven_disc_pushes_a_ring_ahead_of_it() {
    let (closest, steps, model) = step_and_check(&pushing(0.5, 1e-3, 64, 4.0), 1e-3, 4000);
    let rod = &model.rod;
    let centroid: Vec2 = rod.positions.iter().sum::<Vec2>() / rod.positions.len() as f64;
    let velocity = rod.momentum() / (rod.density * rod.rest.length());
    println!(
        "{steps} steps; closest approach {closest:.4}; the ring ends at ({:.4}, {:.2e}) moving \
         at ({:.5}, {:.1e}), the disc at (1.0, 0)",
        centroid.x, centroid.y, velocity.x, velocity.y
    );
    assert_eq!(steps, 4000);
    assert!(closest > 0.0, "a segment reached the disc");
    // Pushed ahead: past the disc's center by more than the two radii, carried at its
    // speed, and (by symmetry) straight on.
    assert!(centroid.x > 1.0 + 0.6, "{centroid:?}");
    assert!((velocity.x / 0.5 - 1.0).abs() < 1e-3, "{velocity:?}");
    assert!(centroid.y.abs() < 1e-9 && velocity.y.abs() < 1e-9);
}

#[test]
fn a_fast_disc_never_passes_through_a_coarse_ring() {
    // 20 per time unit at dt = 0.01: 0.2 a step, against a thickness of 0.05 and edges
    // of 0.195.
    let (closest, steps, _) = step_and_check(&pushing(20.0, 0.01, 16, 1.0), 0.01, 100);
    println!("{steps} steps; closest approach {closest:.3e}");
    assert!(steps > 10, "the disc must at least reach the ring");
    assert!(closest > 0.0, "the disc passed into the ring: {closest:e}");
}

#[test]
fn a_disc_swept_along_a_path_never_passes_through_a_coarse_ring() {
    // Along x at 15, then down at 15 and back up: corners at t = 0.1 and 0.14, inside
    // steps of 0.03 (0.45 a step, more than the disc's diameter).
    let text = pushing(0.0, 0.03, 16, 1.0)
        .replace("center = [-1.0, 0.0]", "center = [-1.5, 0.55]")
        .replace(
            "velocity = [0, 0.0]",
            "path = [[0.1, 1.5, 0.0], [0.14, 1.5, -0.6], [0.3, 1.5, 0.0]]",
        );
    assert!(text.contains("path = "), "{text}");
    let (closest, steps, _) = step_and_check(&text, 0.03, 33);
    println!("{steps} steps; closest approach {closest:.3e}");
    assert!(steps > 3, "the disc must at least reach the ring");
    assert!(closest > 0.0, "the disc passed into the ring: {closest:e}");
    // A dip into the ring and out again within one step, between two places far above
    // it: the chord of the step's motion misses the ring, the path does not.
    let dip = pushing(0.0, 0.03, 16, 0.03)
        .replace("center = [-1.0, 0.0]", "center = [-1.0, 1.0]")
        .replace("radius = 0.2", "radius = 0.1")
        .replace(
            "velocity = [0, 0.0]",
            "path = [[0.015, 1.0, -0.6], [0.03, 2.0, 0.0]]",
        );
    let (closest, steps, _) = step_and_check(&dip, 0.03, 1);
    println!("dip: {steps} steps; closest approach {closest:.3e}");
    assert!(closest > 0.0, "the disc passed into the ring: {closest:e}");
}
