//! The conservative limit (η = β = ζ = 0, ρ = 1): the scheme is a constrained
//! variational integrator, so the energy error stays bounded with no secular drift,
//! shrinks as dt² (second order), and the map is time-reversible.

mod common;

use common::*;

const RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 32\n\
    perturbation = [{ mode = 2, amplitude = 0.05 }, { mode = 3, amplitude = 0.02 }]\n\
    [material]\nviscosity = 0.0\nzeta = 0.0\n[time]\ndt = 1e-3\nduration = 1\noutput_interval = 1\n";

/// A longer ring (512 vertices), on which the lagged Newton iteration stops on a
/// prediction of its next correction against the noise floor (an ulp).
const LONG_RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 512\n\
    perturbation = [{ mode = 2, amplitude = 0.1 }]\n\
    [material]\nviscosity = 0.0\nzeta = 0.0\n[time]\ndt = 2e-3\nduration = 1\noutput_interval = 1\n";

/// Energy error `E(t) − E(0)` of the ring `scenario`, sampled every `every` steps.
fn energy_errors(scenario: &str, dt: f64, steps: usize, every: usize) -> Vec<f64> {
    let mut model = model_from(scenario);
    let e0 = model.energy_budget().total();
    let mut integrator = integrator_for(&model);
    let mut errors = Vec::new();
    for k in 1..=steps {
        integrator.step(&mut model, dt).expect("step");
        if k % every == 0 {
            errors.push(model.energy_budget().total() - e0);
        }
    }
    errors
}

/// Asserts that the energy errors stay in a band that does not grow, around a mean that
/// moves between the first and last quarters by less than `wander` times the band.
fn assert_bounded_without_drift(errors: &[f64], e0: f64, wander: f64) {
    let quarter = errors.len() / 4;
    let band = |s: &[f64]| s.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let (first, last) = (band(&errors[..quarter]), band(&errors[3 * quarter..]));
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let drift = mean(&errors[3 * quarter..]) - mean(&errors[..quarter]);
    println!(
        "E0 = {e0:.6}, max |ΔE| first quarter {first:.3e}, last quarter {last:.3e}, mean shift {drift:.3e}"
    );
    assert!(first / e0 < 1e-5, "energy error too large: {first:e}");
    assert!(
        last < 1.5 * first,
        "energy error grows: {first:e} → {last:e}"
    );
    assert!(
        drift.abs() < wander * first,
        "secular drift {drift:e} against fluctuation {first:e}"
    );
}

#[test]
fn energy_error_is_bounded_without_drift() {
    // 4·10⁵ steps (t = 400, about 60 periods of the m = 2 oscillation).
    let errors = energy_errors(RING, 1e-3, 400_000, 100);
    // The mean of a quasi-periodic error wanders a little between quarters; a drift (as
    // an under-converged solve produces, ~20× the band here) would not stay below this.
    assert_bounded_without_drift(&errors, model_from(RING).energy_budget().total(), 0.25);
}

#[test]
fn long_rods_stopping_at_the_noise_floor_do_not_drift() {
    // 4·10⁴ steps (t = 80, about 12 periods of the m = 2 oscillation).
    let errors = energy_errors(LONG_RING, 2e-3, 40_000, 20);
    // Measured: the mean moves by 0.012 of the band (0.003 with a fresh factorisation at
    // every correction); stopping the lagged iteration at a noise floor of 16 ulps
    // instead of one moves it by 0.29, and at 160 ulps by 2.
    let e0 = model_from(LONG_RING).energy_budget().total();
    assert_bounded_without_drift(&errors, e0, 0.05);
}

#[test]
fn energy_error_is_second_order_in_dt() {
    let amplitude = |dt: f64| {
        let steps = (20.0 / dt) as usize;
        energy_errors(RING, dt, steps, 1)
            .iter()
            .fold(0.0f64, |m, e| m.max(e.abs()))
    };
    let (coarse, fine) = (amplitude(4e-3), amplitude(2e-3));
    let order = (coarse / fine).log2();
    println!("max |ΔE|: dt = 4e-3 → {coarse:.3e}, dt = 2e-3 → {fine:.3e}, order {order:.2}");
    assert!((1.8..2.3).contains(&order), "order {order}");
}

#[test]
fn stepping_back_with_reversed_velocities_returns_to_the_start() {
    let mut model = model_from(RING);
    let start = model.rod.positions.clone();
    let mut integrator = integrator_for(&model);
    for _ in 0..2000 {
        integrator.step(&mut model, 1e-3).unwrap();
    }
    for v in &mut model.rod.velocities {
        *v = -*v;
    }
    let mut integrator = integrator_for(&model);
    for _ in 0..2000 {
        integrator.step(&mut model, 1e-3).unwrap();
    }
    let error = model
        .rod
        .positions
        .iter()
        .zip(&start)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    println!("distance from the start after 2000 steps forward and back: {error:.2e}");
    assert!(error < 1e-9, "not reversible: {error:e}");
}
