//! The solver's heuristics change the work, not the answer. The factorisation can be
//! refreshed at every Newton iteration (`reuse = "off"`), kept across iterations and
//! steps (`"lagged"`), or also applied under the cyclic shift a travelling wave has made
//! (`"shifted"`); each step can start from polynomial extrapolation or from the frame of
//! the travelling wave. A ring carried through its instability into a saturated,
//! travelling wave — the regime all of them were tuned on — reaches the same state with
//! every combination, to round-off accumulated over a thousand steps; so does a periodic
//! filament through a large transient, whose shifts carry the wave across the seam.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::integrator::{Integrator, IntegratorParams, Predictor, Reuse};

/// The final positions and velocities of `steps` steps of `dt` of `text`, and the
/// factorisations they made.
fn run(
    text: &str,
    dt: f64,
    steps: usize,
    reuse: Reuse,
    predictor: Predictor,
) -> (Vec<Vec2>, Vec<Vec2>, usize) {
    let mut model = model_from(text);
    let params = IntegratorParams {
        reuse,
        predictor,
        ..Default::default()
    };
    let mut integrator = Integrator::new(&model, params).expect("integrator");
    let (mut iterations, mut factorizations) = (0, 0);
    for _ in 0..steps {
        let info = integrator.step(&mut model, dt).expect("step");
        assert!(info.edge_error <= 1e-12, "{info:?}");
        iterations += info.iterations;
        factorizations += info.factorizations;
    }
    println!(
        "{reuse:?}, {predictor:?}: {:.2} iterations and {:.3} factorisations per step",
        iterations as f64 / steps as f64,
        factorizations as f64 / steps as f64
    );
    (model.rod.positions, model.rod.velocities, factorizations)
}

/// Runs every setting against the defaults': the largest differences of positions and
/// velocities must stay below `tolerance`. Returns the defaults' final positions, and
/// the factorisations made lagged and shifted (with polynomial prediction).
fn every_setting_agrees(
    text: &str,
    dt: f64,
    steps: usize,
    tolerance: f64,
) -> (Vec<Vec2>, (usize, usize)) {
    let (x, v, _) = run(text, dt, steps, Reuse::Shifted, Predictor::Travelling);
    let largest = |a: &[Vec2], b: &[Vec2]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).amax()))
    };
    let mut factorizations = (0, 0);
    for reuse in [Reuse::Off, Reuse::Lagged, Reuse::Shifted] {
        for predictor in [Predictor::Polynomial, Predictor::Travelling] {
            let (y, w, made) = run(text, dt, steps, reuse, predictor);
            let (dx, dv) = (largest(&x, &y), largest(&v, &w));
            println!("  largest difference: positions {dx:.2e}, velocities {dv:.2e}");
            assert!(
                dx < tolerance && dv < tolerance,
                "{reuse:?}, {predictor:?}: {dx:e}, {dv:e}"
            );
            match (reuse, predictor) {
                (Reuse::Lagged, Predictor::Polynomial) => factorizations.0 = made,
                (Reuse::Shifted, Predictor::Polynomial) => factorizations.1 = made,
                _ => {}
            }
        }
    }
    (x, factorizations)
}

#[test]
fn every_reuse_and_predictor_setting_reaches_the_same_wave() {
    // The reference problem (128 vertices, ζ = 2, dt = 0.04) to t = 40: a small m = 2
    // seed grows from t ≈ 10 and saturates into a travelling wave of amplitude 0.42.
    // Measured: positions and velocities agree to 1.2e-11 or better; per step, 3.91
    // iterations and 0.015 factorisations with the defaults, 2.78 and 2.78 with a fresh
    // factorisation at every iteration, 4.20 and 1.51 lagged with polynomial prediction.
    let text = include_str!("../examples/bench_reference.toml");
    let (x, _) = every_setting_agrees(text, 0.04, 1000, 1e-9);
    let amplitude = x.iter().fold(0.0f64, |m, p| m.max((p.norm() - 1.0).abs()));
    assert!(
        amplitude > 0.3,
        "the wave should have saturated: {amplitude}"
    );
}

#[test]
fn every_reuse_setting_takes_a_periodic_filament_to_the_same_state() {
    // The periodic step-cost workloads (128 vertices, ζ = 2, released with a large k = 2
    // wave) for 500 steps of 0.01: the wave travels across the seam many times.
    // Free, then held at its start's period.
    for text in [
        oddrod::bench::periodic_step_cost_text(128, 500),
        oddrod::bench::held_period_step_cost_text(128, 500),
    ] {
        let (_, (lagged, shifted)) = every_setting_agrees(&text, 0.01, 500, 1e-9);
        // The shift is used: it saves factorisations.
        assert!(shifted < lagged, "{shifted} against {lagged} lagged");
    }
}
