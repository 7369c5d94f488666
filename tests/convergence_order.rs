//! Order of accuracy in the time step (DESIGN §3): a nonlinear, active ring (ζ = 2,
//! 10% m = 2 perturbation) is run to t = 1 with dt, dt/2, dt/4 and compared with a run
//! at dt/32; the scheme is second order for both the inertial (ρ = 1) and the
//! overdamped (ρ = 0) stepper. (Order in Δs is measured in `linear_growth_rates.rs`.)

mod common;

use common::*;
use oddrod::Vec2;

fn positions_at_one(density: f64, dt: f64) -> Vec<Vec2> {
    let mut model = model_from(&format!(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{{ mode = 2, amplitude = 0.1 }}, {{ mode = 3, amplitude = 0.05 }}]\n\
         [material]\nzeta = 2.0\ndensity = {density}\n[environment]\nfriction = 0.5\n\
         [time]\ndt = {dt}\nduration = 1\noutput_interval = 1\n"
    ));
    let mut integrator = integrator_for(&model);
    for _ in 0..(1.0 / dt).round() as usize {
        integrator.step(&mut model, dt).expect("step");
    }
    model.rod.positions
}

fn distance(a: &[Vec2], b: &[Vec2]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

fn order(density: f64) -> Vec<f64> {
    let reference = positions_at_one(density, 0.04 / 32.0);
    let errors: Vec<f64> = [0.04, 0.02, 0.01]
        .iter()
        .map(|&dt| distance(&positions_at_one(density, dt), &reference))
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    let shown: Vec<String> = errors.iter().map(|e| format!("{e:.3e}")).collect();
    println!("ρ = {density}: errors at dt = 0.04, 0.02, 0.01: {shown:?}, orders {orders:.3?}");
    orders
}

#[test]
fn inertial_stepper_is_second_order_in_dt() {
    for p in order(1.0) {
        assert!((1.8..2.3).contains(&p), "order {p}");
    }
}

#[test]
fn overdamped_stepper_is_second_order_in_dt() {
    for p in order(0.0) {
        assert!((1.8..2.3).contains(&p), "order {p}");
    }
}
