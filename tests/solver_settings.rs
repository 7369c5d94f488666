//! The solver's heuristics change the work, not the answer. The factorisation can be
//! refreshed at every Newton iteration (`reuse = "off"`), kept across iterations and
//! steps (`"lagged"`), or also applied under the cyclic shift a travelling wave has made
//! (`"shifted"`); each step can start from polynomial extrapolation or from the frame of
//! the travelling wave. A ring carried through its instability into a saturated,
//! travelling wave — the regime all of them were tuned on — reaches the same state with
//! every combination, to round-off accumulated over a thousand steps.

mod common;

use common::*;
use oddrod::integrator::{Integrator, IntegratorParams, Predictor, Reuse};

#[test]
fn every_reuse_and_predictor_setting_reaches_the_same_wave() {
    // The reference problem (128 vertices, ζ = 2, dt = 0.04) to t = 40: a small m = 2
    // seed grows from t ≈ 10 and saturates into a travelling wave of amplitude 0.42.
    // Measured: positions and velocities agree to 1.2e-11 or better; per step, 3.91
    // iterations and 0.015 factorisations with the defaults, 2.78 and 2.78 with a fresh
    // factorisation at every iteration, 4.20 and 1.51 lagged with polynomial prediction.
    let text = include_str!("../examples/bench_reference.toml");
    let run = |reuse, predictor| {
        let mut model = model_from(text);
        let params = IntegratorParams {
            reuse,
            predictor,
            ..Default::default()
        };
        let mut integrator = Integrator::new(&model, params).expect("integrator");
        let (mut iterations, mut factorizations) = (0, 0);
        for _ in 0..1000 {
            let info = integrator.step(&mut model, 0.04).expect("step");
            assert!(info.edge_error <= 1e-12, "{info:?}");
            iterations += info.iterations;
            factorizations += info.factorizations;
        }
        println!(
            "{reuse:?}, {predictor:?}: {:.2} iterations and {:.3} factorisations per step",
            iterations as f64 / 1000.0,
            factorizations as f64 / 1000.0
        );
        (model.rod.positions, model.rod.velocities)
    };
    let (x, v) = run(Reuse::Shifted, Predictor::Travelling);
    let amplitude = x.iter().fold(0.0f64, |m, p| m.max((p.norm() - 1.0).abs()));
    assert!(
        amplitude > 0.3,
        "the wave should have saturated: {amplitude}"
    );
    for reuse in [Reuse::Off, Reuse::Lagged, Reuse::Shifted] {
        for predictor in [Predictor::Polynomial, Predictor::Travelling] {
            let (y, w) = run(reuse, predictor);
            let dx = x
                .iter()
                .zip(&y)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).amax()));
            let dv = v
                .iter()
                .zip(&w)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).amax()));
            println!("  largest difference: positions {dx:.2e}, velocities {dv:.2e}");
            assert!(
                dx < 1e-9 && dv < 1e-9,
                "{reuse:?}, {predictor:?}: {dx:e}, {dv:e}"
            );
        }
    }
}
