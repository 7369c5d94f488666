//! Stiff stability (DESIGN §3): with 512 vertices the viscous rates reach η q⁴ ~ 4·10⁹
//! and the nonreciprocal ones ζ q ~ 10³; an explicit treatment would need dt ≲ 10⁻⁶.
//! The implicit scheme runs ζ = 4, η = 1 at dt = 10⁻³ to t = 50, stays bounded, and
//! settles on the travelling-wave limit cycle: constant amplitude, steady rotation of
//! the mode phase.

mod common;

use common::*;
use oddrod::output::ring_modes;

#[test]
fn five_hundred_vertices_at_large_dt_reach_a_limit_cycle() {
    let mut model = model_from(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 512\nperturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
         [material]\nzeta = 4.0\nviscosity = 1.0\n[time]\ndt = 1e-3\nduration = 50\noutput_interval = 1\n",
    );
    let mut integrator = integrator_for(&model);
    let (mut amplitudes, mut phases) = (Vec::new(), Vec::new());
    for step in 1..=50_000 {
        let info = integrator.step(&mut model, 1e-3).expect("step");
        assert!(info.edge_error <= 1e-12);
        let rod = &model.rod;
        if step % 100 == 0 && rod.time > 40.0 {
            let modes = ring_modes(&rod.positions, &rod.rest.voronoi, rod.rest.length());
            amplitudes.push(modes.amp_rms);
            phases.push(modes.coefficients[0].arg());
        }
    }
    let mean = amplitudes.iter().sum::<f64>() / amplitudes.len() as f64;
    let spread = amplitudes
        .iter()
        .fold(0.0f64, |m, a| m.max((a - mean).abs()));
    println!("amp_rms over t ∈ [40, 50]: mean {mean:.4}, max deviation {spread:.2e}");
    assert!(
        mean > 0.1,
        "the ring should be in its nonlinear state, amp_rms = {mean}"
    );
    assert!(spread < 1e-3 * mean, "amplitude not steady: ±{spread:e}");
    // A travelling wave: the phase of û₂ turns steadily one way (towards increasing s,
    // i.e. decreasing arg û₂ for ζ > 0).
    let turns: Vec<f64> = phases
        .windows(2)
        .map(|w| {
            (w[1] - w[0] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI
        })
        .collect();
    assert!(
        turns.iter().all(|d| *d < 0.0),
        "mode phase must turn steadily: {turns:?}"
    );
}

const LARGE_WAVE: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\n\
    perturbation = [{ mode = 2, amplitude = 0.3 }]\n[material]\nzeta = 2.0\n\
    [time]\ndt = 0.2\nduration = 2\noutput_interval = 0.2\n";

/// A step too large for the Newton iteration (a large wave released from rest, at
/// dt = 0.4) is taken as two half steps — the same steps, to round-off, as a fresh
/// integrator stepping dt/2 twice from the same state — and the run continues at dt.
#[test]
fn a_step_newton_cannot_take_is_split_into_halves() {
    // (At dt = 0.25, 30 of the first 40 steps split until the predictor followed the
    // wave in its own frame; now none does.)
    let dt = 0.4;
    let mut model = model_from(LARGE_WAVE);
    let mut integrator = integrator_for(&model);
    let (before, info) = loop {
        let before = model.rod.clone();
        let info = integrator.step(&mut model, dt).expect("step");
        // The first step taken as exactly two halves (a half may itself split).
        if info.substeps == 2 {
            break (before, info);
        }
        assert!(model.rod.time < 10.0, "no step was split into halves");
    };
    assert_eq!(model.rod.time, before.time + dt);

    let mut halves = model_from(LARGE_WAVE);
    let before_positions = before.positions.clone();
    halves.rod = before;
    let mut fresh = integrator_for(&halves);
    let first = fresh.step(&mut halves, 0.5 * dt).expect("half step");
    let second = fresh.step(&mut halves, 0.5 * dt).expect("half step");
    // Both Newton iterations converge to round-off, from different starting multipliers.
    let gap = |a: &[oddrod::Vec2], b: &[oddrod::Vec2]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).amax()))
    };
    let moved = gap(&model.rod.positions, &before_positions);
    assert!(moved > 0.05, "the step moved the rod by {moved}");
    assert!(gap(&model.rod.positions, &halves.rod.positions) < 1e-13 * moved.max(1.0));
    // End velocities carry the stiff midpoint forces, (h/2) K Δx / m with K ~ Δs⁻⁴,
    // which amplify round-off in positions (measured gap 8e-12).
    assert!(gap(&model.rod.velocities, &halves.rod.velocities) < 1e-10);
    assert!(
        info.iterations > first.iterations + second.iterations,
        "the failed try counts"
    );

    // The run goes on at dt, each step exact, however often it has to split.
    for _ in 0..10 {
        let t = model.rod.time;
        let info = integrator.step(&mut model, dt).expect("step");
        assert!(info.edge_error <= 1e-12, "{info:?}");
        assert!((model.rod.time - (t + dt)).abs() < 1e-12, "{info:?}");
    }
}

/// A step that fails at every halving reports it and leaves the rod where it was.
#[test]
fn a_failed_step_leaves_the_rod_untouched() {
    let mut model = model_from(LARGE_WAVE);
    let params = oddrod::integrator::IntegratorParams {
        max_iterations: 1,
        ..Default::default()
    };
    let mut integrator = oddrod::integrator::Integrator::new(&model, params).expect("integrator");
    let before = model.rod.clone();
    let error = integrator
        .step(&mut model, 0.2)
        .expect_err("one iteration cannot converge");
    let oddrod::integrator::StepError::NotConverged { time_step, .. } = error else {
        panic!("expected NotConverged, got {error:?}");
    };
    assert_eq!(time_step, 0.2 / 2f64.powi(params.max_splits as i32));
    assert_eq!(model.rod.positions, before.positions);
    assert_eq!(model.rod.velocities, before.velocities);
    assert_eq!(model.rod.time, before.time);
    // The integrator is still usable.
    let mut integrator = integrator_for(&model);
    integrator
        .step(&mut model, 0.05)
        .expect("a modest step converges");
}

/// A test force: `act` runs on the force output at every evaluation (and its Jacobian is
/// zero).
struct Probe<F>(F);

impl<F> std::fmt::Debug for Probe<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Probe")
    }
}

impl<F: Fn(&mut [oddrod::Vec2]) + Send + Sync> oddrod::forces::Force for Probe<F> {
    fn name(&self) -> &'static str {
        "probe"
    }
    fn kind(&self) -> oddrod::forces::ForceKind {
        oddrod::forces::ForceKind::Active
    }
    fn add_force(&self, _: &oddrod::forces::RodState<'_>, out: &mut [oddrod::Vec2]) {
        (self.0)(out);
    }
    fn add_jacobian(
        &self,
        _: &oddrod::forces::RodState<'_>,
        _: oddrod::forces::JacobianScale,
        _: &mut oddrod::forces::JacobianBlocks,
    ) {
    }
}

/// A step whose Newton correction is not finite fails as such and leaves the rod as it
/// was (the convergence tests compare largest magnitudes, which pass NaN over: the
/// correction must not reach them).
#[test]
fn a_non_finite_correction_fails_the_step() {
    let mut model = model_from(LARGE_WAVE);
    // NaN at one vertex, as a blown-up model's force would be.
    model
        .forces
        .push(Box::new(Probe(|out: &mut [oddrod::Vec2]| {
            out[3].x = f64::NAN;
        })));
    let mut integrator = integrator_for(&model);
    let before = model.rod.clone();
    let error = integrator.step(&mut model, 0.01).expect_err("a NaN force");
    assert!(
        matches!(error, oddrod::integrator::StepError::NonFinite { .. }),
        "{error:?}"
    );
    assert_eq!(model.rod.positions, before.positions);
    assert_eq!(model.rod.velocities, before.velocities);
}

/// Steps a ring of `vertices` carrying a large wave `steps` times at dt = 0.01 and
/// asserts that every step converges at the full step, in at most 15 iterations, with
/// exact edge lengths.
fn fine_ring_steps_converge_quickly(vertices: usize, steps: usize) {
    let mut model =
        model_from(&LARGE_WAVE.replace("vertices = 64", &format!("vertices = {vertices}")));
    let mut integrator = integrator_for(&model);
    for _ in 0..steps {
        let info = integrator.step(&mut model, 0.01).expect("step");
        assert_eq!(info.substeps, 1, "{info:?}");
        assert!(info.iterations <= 15, "{info:?}");
        assert!(info.edge_error <= 1e-12, "{info:?}");
    }
}

/// Fine rods: at 8192 vertices the bending operator (∝ Δs⁻⁴ ~ 10¹³) amplifies round-off
/// in the residual; the iteration must recognise that floor and stop there rather than
/// polish forever (it used to fail every step of this run).
#[test]
fn fine_rings_converge_to_their_noise_floor() {
    fine_ring_steps_converge_quickly(8192, 3);
}

/// The linear solves stay accurate on the finest rings: through 40 steps of a large wave
/// on 16384 vertices (condition numbers ~10¹³), Newton converges in few iterations at
/// the full step. (Eliminating a ring's periodic wrap through a Schur complement lost
/// about nine digits here, so that Newton crawled and step 33 failed even when halved.)
#[test]
fn the_finest_rings_keep_newton_fast() {
    fine_ring_steps_converge_quickly(16384, 40);
}

/// On rings so long that their edge lengths cannot be computed to the default tolerance
/// from floating-point coordinates (65 536 vertices of unit radius: an ulp of the
/// coordinates is 2.3e−12 of an edge), every step converges to that round-off at the
/// full step (each failed, even halved ten times, when held to 1e−12).
#[test]
fn the_longest_rings_hold_their_edges_to_round_off() {
    let vertices = 65536;
    let mut model = model_from(&format!(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = {vertices}\n\
         perturbation = [{{ mode = 2, amplitude = 0.01 }}]\n[material]\nzeta = 2.0\n\
         [time]\ndt = 0.01\nduration = 1\noutput_interval = 0.1\n"
    ));
    let mut integrator = integrator_for(&model);
    let ulp = |x: &[oddrod::Vec2]| {
        let extent = x
            .iter()
            .fold(0.0f64, |m, p| m.max(p.x.abs()).max(p.y.abs()));
        let shortest = (0..x.len())
            .map(|i| (x[(i + 1) % x.len()] - x[i]).norm())
            .fold(f64::INFINITY, f64::min);
        f64::EPSILON * extent / shortest
    };
    assert!(4.0 * ulp(&model.rod.positions) > 1e-12);
    for _ in 0..3 {
        let info = integrator.step(&mut model, 0.01).expect("step");
        assert_eq!(info.substeps, 1, "{info:?}");
        assert!(info.iterations <= 15, "{info:?}");
        assert!(
            info.edge_error <= 4.0 * ulp(&model.rod.positions),
            "{info:?}"
        );
    }
}

/// Newton iterations and factorisations per step of `oddrod bench`'s reference problem
/// (128 vertices, dt = 0.04) over steps `from..to`, every step's edges checked.
fn reference_costs(from: usize, to: usize) -> (f64, f64) {
    let mut model = model_from(include_str!("../examples/bench_reference.toml"));
    let mut integrator = integrator_for(&model);
    let (mut iterations, mut factorizations) = (0, 0);
    for step in 0..to {
        let info = integrator.step(&mut model, 0.04).expect("step");
        assert!(info.edge_error <= 1e-12, "{info:?}");
        if step >= from {
            iterations += info.iterations;
            factorizations += info.factorizations;
        }
    }
    let per_step = |count: usize| count as f64 / (to - from) as f64;
    (per_step(iterations), per_step(factorizations))
}

/// In a saturated travelling wave a factorisation is reused for hundreds of steps,
/// applied under the cyclic shift by which the wave has travelled along the ring since
/// (the reference problem of `oddrod bench`, 128 vertices at dt = 0.04, saturated from
/// t ≈ 10; without the shift it refactorised in every step).
#[test]
fn saturated_waves_reuse_a_shifted_factorisation() {
    let (iterations, factorizations) = reference_costs(300, 800);
    println!(
        "t ∈ [12, 32]: {iterations:.2} iterations, {factorizations:.3} factorisations per step"
    );
    assert!(
        factorizations <= 0.1,
        "{factorizations} factorisations per step"
    );
    assert!(iterations <= 8.0, "{iterations} iterations per step");
}

#[test]
fn slow_steps_stop_after_one_correction_once_its_rate_is_known() {
    // The near-linear workload of `oddrod bench`: from step ~12000 on, the predictor's
    // error (the first correction) is 8–10 ulps, just above the round-off bound, and the
    // second correction, 0.3 ulp, was computed only to show convergence.
    let steps = 20_000;
    let mut model = model_from(&oddrod::bench::near_linear_text(steps));
    let mut integrator = integrator_for(&model);
    let mut late_iterations = 0;
    for step in 0..steps {
        let info = integrator
            .step(&mut model, oddrod::bench::NEAR_LINEAR_DT)
            .expect("step");
        assert!(info.edge_error <= 1e-12, "{info:?}");
        if step >= 14_000 {
            late_iterations += info.iterations;
        }
    }
    let per_step = late_iterations as f64 / 6000.0;
    println!("steps 14000–20000: {per_step:.3} iterations per step");
    // Without the known rate: 1.87 (nine steps in ten took two).
    assert!(per_step <= 1.1, "{per_step} iterations per step");
}

#[test]
fn saturated_waves_are_predicted_in_their_own_frame() {
    // The reference problem's saturated wave, t ∈ [150, 200]: extrapolated along each
    // vertex, the predictor's error was 4·10⁻³ of |V| and steps took 7.0 iterations; in
    // the frame that moves and turns with the wave it is at round-off.
    let (iterations, factorizations) = reference_costs(3750, 5000);
    println!(
        "t ∈ [150, 200]: {iterations:.3} iterations, {factorizations:.3} factorisations per step"
    );
    assert!(iterations <= 1.2, "{iterations} iterations per step");
}

/// The Newton iteration evaluates the forces once per correction: the iterate its last
/// correction leads to is not evaluated again (the velocity update takes `(h/2) F` from
/// the momentum balance instead).
#[test]
fn each_newton_iteration_evaluates_the_forces_once() {
    let mut model = model_from(include_str!("../examples/bench_reference.toml"));
    let count = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let counter = count.clone();
    model
        .forces
        .push(Box::new(Probe(move |_: &mut [oddrod::Vec2]| {
            counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })));
    let mut integrator = integrator_for(&model);
    let mut iterations = 0;
    for _ in 0..300 {
        let info = integrator.step(&mut model, 0.04).expect("step");
        assert_eq!(info.substeps, 1, "{info:?}");
        iterations += info.iterations;
    }
    let evaluations = count.load(std::sync::atomic::Ordering::Relaxed);
    println!("{iterations} Newton iterations, {evaluations} force evaluations in 300 steps");
    assert_eq!(evaluations, iterations);
}

/// The velocity update `u = 2 V − v_n` is the force form
/// `V + M⁻¹ ((h/2) F(x_*, V) + G(x_*)ᵀ λ)` of the scheme, with the force evaluated afresh
/// at the converged midpoint: `M (u − V) − (h/2) F` is a constraint force `G(x_*)ᵀ λ`
/// (nothing is left once its normal multipliers are removed); with viscosity, `v_{n+1}`
/// is `u` projected onto `G(x_{n+1}) v = 0`. Checked in the saturated wave of the
/// reference problem, where the last Newton corrections stop well above round-off.
#[test]
fn the_velocity_update_matches_the_midpoint_force() {
    use oddrod::constraints::{EdgeLengths, ProjectionScratch};
    use oddrod::forces::{RodState, add_forces};
    let mut model = model_from(include_str!("../examples/bench_reference.toml"));
    let mut integrator = integrator_for(&model);
    let h = 0.04;
    let constraints = EdgeLengths::new(&model.rod.rest, &[]);
    let mut scratch = ProjectionScratch::default();
    let mut geometry = model.rod.rest.geometry();
    let mut worst: f64 = 0.0;
    let mut worst_rate: f64 = 0.0;
    for step in 0..400 {
        let x0 = model.rod.positions.clone();
        let v0 = model.rod.velocities.clone();
        integrator.step(&mut model, h).expect("step");
        if step < 300 {
            continue;
        }
        let rod = &model.rod;
        let big_v: Vec<_> = rod
            .positions
            .iter()
            .zip(&x0)
            .map(|(x1, x0)| (x1 - x0) / h)
            .collect();
        let mid: Vec<_> = x0
            .iter()
            .zip(&big_v)
            .map(|(x, v)| x + v * (0.5 * h))
            .collect();
        geometry.update(&mid, &rod.rest.voronoi);
        let mut force = vec![oddrod::Vec2::zeros(); mid.len()];
        let state = RodState {
            rest: &rod.rest,
            positions: &mid,
            velocities: &big_v,
            geometry: &geometry,
            time: 0.0,
        };
        add_forces(&model.forces, &state, &mut force);
        let inverse_mass: Vec<f64> = (0..mid.len()).map(|i| 1.0 / rod.mass(i)).collect();
        let update: Vec<_> = (0..mid.len()).map(|i| big_v[i] * 2.0 - v0[i]).collect();
        let impulse: Vec<_> = (0..mid.len())
            .map(|i| (update[i] - big_v[i]) * rod.mass(i) - force[i] * (0.5 * h))
            .collect();
        let lambda = constraints
            .normal_multipliers(&mid, &inverse_mass[..], |i| impulse[i], &mut scratch)
            .to_vec();
        let mut left = impulse.clone();
        constraints.multiplier_forces(&mid, &lambda, |i, pull| left[i] -= pull);
        let scale = (0..mid.len()).fold(0.0f64, |m, i| {
            m.max((rod.velocities[i] * rod.mass(i)).amax())
        });
        let error = left.iter().fold(0.0f64, |m, v| m.max(v.amax()));
        worst = worst.max(error / scale);
        let mut projected = update.clone();
        constraints.project_velocities(
            &rod.positions,
            &inverse_mass[..],
            &mut projected,
            &mut scratch,
        );
        let speed = projected.iter().fold(0.0f64, |m, v| m.max(v.amax()));
        let gap = projected
            .iter()
            .zip(&rod.velocities)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).amax()));
        worst_rate = worst_rate.max(gap / speed);
    }
    println!(
        "largest relative difference over t ∈ [12, 16]: {worst:.2e} (force form), \
         {worst_rate:.2e} (projection)"
    );
    assert!(worst < 1e-8, "velocity update differs by {worst:e}");
    assert!(
        worst_rate < 1e-12,
        "projected velocities differ by {worst_rate:e}"
    );
}

#[test]
fn a_restored_integrator_follows_the_wave_as_the_saved_one_would() {
    // Into the reference problem's travelling wave, then on from a checkpoint: the
    // restored integrator (fresh factorisation) and the saved one after `invalidate`
    // take the same steps, bit for bit, both still following the wave.
    let text = include_str!("../examples/bench_reference.toml");
    let mut model = model_from(text);
    let mut saved = integrator_for(&model);
    for _ in 0..800 {
        saved.step(&mut model, 0.04).expect("step");
    }
    let state = saved.state();
    assert!(
        state.follows_waves,
        "the saturating wave is followed by t = 32"
    );
    let mut copy = model_from(text);
    copy.rod = model.rod.clone();
    let mut restored =
        oddrod::integrator::Integrator::restore(&copy, saved.params(), &state).expect("restore");
    saved.invalidate();
    let (mut iterations, mut factorizations) = (0, 0);
    for _ in 0..200 {
        let a = saved.step(&mut model, 0.04).expect("step");
        let b = restored.step(&mut copy, 0.04).expect("step");
        assert_eq!(a, b);
        (iterations, factorizations) =
            (iterations + a.iterations, factorizations + a.factorizations);
    }
    assert_eq!(model.rod.positions, copy.rod.positions);
    assert_eq!(model.rod.velocities, copy.rod.velocities);
    // Following the wave from the first step on: one factorisation, few iterations.
    println!(
        "200 steps after the checkpoint: {iterations} iterations, {factorizations} factorisations"
    );
    assert!(factorizations <= 2, "{factorizations} factorisations");
}
