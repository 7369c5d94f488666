//! Exact constraints and momentum conservation of the RATTLE scheme (DESIGN §3).
//!
//! A nonreciprocal ring (128 vertices, ζ = 1.5, β = 0) is launched with a rigid
//! translation and rotation on top of an m = 2 perturbation, so that momentum and
//! angular momentum are far from zero, and run for 10⁵ steps through the Hopf
//! instability into its travelling-wave limit cycle. Every step must keep every edge
//! length to 1e−12, and since all internal forces are force- and torque-free about the
//! configuration they act at, P and L must be conserved to round-off.

mod common;

use common::*;
use oddrod::Vec2;

#[test]
fn ring_keeps_edge_lengths_and_momenta_for_a_hundred_thousand_steps() {
    let mut model = model_from(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 128\nperturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
         [material]\nzeta = 1.5\n[time]\ndt = 1e-3\nduration = 100\noutput_interval = 1\n",
    );
    let (u, omega) = (Vec2::new(0.3, -0.2), 0.4);
    let rod = &mut model.rod;
    for (v, x) in rod.velocities.iter_mut().zip(&rod.positions) {
        *v = u + Vec2::new(-x.y, x.x) * omega;
    }
    let (p0, l0) = (rod.momentum(), rod.angular_momentum());
    let mut integrator = integrator_for(&model);
    let mut max_edge_error: f64 = 0.0;
    for _ in 0..100_000 {
        let info = integrator.step(&mut model, 1e-3).expect("step");
        max_edge_error = max_edge_error.max(model.rod.max_edge_error());
        assert!(
            info.edge_error <= 1e-12,
            "{info:?} at t = {}",
            model.rod.time
        );
    }
    let rod = &model.rod;
    let amplitude =
        oddrod::output::ring_modes(&rod.positions, &rod.rest.voronoi, rod.rest.length()).amp_rms;
    let (dp, dl) = (
        (rod.momentum() - p0).norm(),
        (rod.angular_momentum() - l0).abs(),
    );
    println!(
        "max edge error {max_edge_error:.2e}, |ΔP| = {dp:.2e} (|P| = {:.3}), |ΔL| = {dl:.2e} (L = {l0:.3}), amp_rms = {amplitude:.3}",
        p0.norm()
    );
    assert!(max_edge_error <= 1e-12, "edge error {max_edge_error:e}");
    assert!(
        amplitude > 0.05,
        "the ring should have reached its nonlinear travelling state"
    );
    // Round-off: ~1e−16 per operation, summed over 128 vertices and 10⁵ steps as a random walk.
    assert!(dp <= 1e-12 * p0.norm(), "momentum drift {dp:e}");
    assert!(dl <= 1e-11 * l0.abs(), "angular momentum drift {dl:e}");
}
