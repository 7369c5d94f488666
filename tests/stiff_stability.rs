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
