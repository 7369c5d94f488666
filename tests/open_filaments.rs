//! Open filaments: supports, loads, prescribed motion and substrates.
//!
//! * Euler buckling: under a compressive end load P a pinned–pinned column (pinned and
//!   roller ends) buckles above π²A/L², a clamped–clamped one (clamped and sliding-clamp
//!   ends) above 4π²A/L²; 2% below, a small deflection decays, 2% above it grows.
//! * A clamp driven inward at a prescribed rate moves exactly as prescribed and holds.
//! * A cantilever under an end torque τ bends into an arc of curvature −τ/A, the clamp's
//!   hinge included.
//! * Friction: a ring's symmetric travelling wave does not move its centre of mass on an
//!   isotropic substrate (nor, by symmetry, on an anisotropic one).
//! * A free filament's travelling waves leave through its end rather than reflecting.
//! * A hanging chain is the catenary of its length, and its edges carry the catenary's
//!   tension, both to second order in Δs.

use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

fn run(text: &str, overrides: &[String]) -> Simulation {
    let mut sim = Simulation::new(Scenario::parse(text, overrides).unwrap()).unwrap();
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    sim
}

/// Largest transverse deflection from the chord through the first vertex.
fn deflection(sim: &Simulation) -> f64 {
    let x = &sim.model.rod.positions;
    x.iter().map(|p| (p.y - x[0].y).abs()).fold(0.0, f64::max)
}

const COLUMN: &str = "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 128\n\
    [material]\ndensity = 0.0\n[time]\ndt = 0.01\nduration = 10.0\noutput_interval = 1.0\n";

/// Deflection growth factor between t = 10 and t = 50 at load `fraction × critical`.
fn growth(ends: &str, seed: &str, critical: f64, fraction: f64) -> f64 {
    let load = fraction * critical;
    let text = format!("{COLUMN}[boundary]\n{ends}, force = [{}, 0.0] }}\n", -load).replace(
        "vertices = 128\n",
        &format!("vertices = 128\nperturbation = [{seed}]\n"),
    );
    let early = deflection(&run(&text, &[]));
    let late = deflection(&run(&text, &["time.duration=50".into()]));
    late / early
}

#[test]
fn pinned_column_buckles_at_the_euler_load() {
    let pc = std::f64::consts::PI.powi(2);
    let ends = "start = { condition = \"pinned\" }\nend = { condition = \"roller\"";
    let seed = "{ mode = 1, amplitude = 1e-4 }";
    let (below, above) = (growth(ends, seed, pc, 0.98), growth(ends, seed, pc, 1.02));
    println!("pinned–pinned: deflection ×{below:.3} at 0.98 P_c, ×{above:.3} at 1.02 P_c");
    assert!(below < 0.9 && above > 1.1);
}

#[test]
fn clamped_column_buckles_at_four_times_the_euler_load() {
    let pc = 4.0 * std::f64::consts::PI.powi(2);
    let ends = "start = { condition = \"clamped\" }\nend = { condition = \"sliding\"";
    // cos(2πx/L): zero slope at both ends, as the clamps require.
    let seed = "{ mode = 2, amplitude = 1e-4, phase = 1.5707963267948966 }";
    let (below, above) = (growth(ends, seed, pc, 0.98), growth(ends, seed, pc, 1.02));
    println!("clamped–clamped: deflection ×{below:.3} at 0.98 P_c, ×{above:.3} at 1.02 P_c");
    assert!(below < 0.9 && above > 1.1);
}

#[test]
fn driven_clamp_moves_as_prescribed_then_holds() {
    let text = format!(
        "{COLUMN}[boundary]\nstart = {{ condition = \"clamped\" }}\n\
         end = {{ condition = \"clamped\", velocity = [-0.02, 0.0], until = 5.0 }}\n"
    )
    .replace(
        "vertices = 128\n",
        "vertices = 128\nperturbation = [{ mode = 1, amplitude = 1e-3 }]\n",
    );
    let start = Simulation::new(Scenario::parse(&text, &[]).unwrap())
        .unwrap()
        .model
        .rod
        .positions
        .clone();
    let sim = run(&text, &[]);
    let x = &sim.model.rod.positions;
    let n = x.len();
    let moved = x[n - 1] - start[n - 1];
    assert!(
        (moved.x + 0.1).abs() < 1e-12 && moved.y.abs() < 1e-12,
        "the driven end moved {moved:?}"
    );
    assert!((x[0] - start[0]).norm() < 1e-14);
    assert!(sim.stats.max_edge_error <= 1e-12);
    assert!(
        deflection(&sim) > 0.05,
        "compressed by 10%, the filament must bow out"
    );
    // The clamps hold the tangent: the end edges leave the walls (along ±x) within one
    // hinge's turning, while the bowed filament's slope elsewhere is far larger.
    let angle = |e: oddrod::Vec2| e.y.atan2(e.x);
    let slopes: Vec<f64> = x.windows(2).map(|w| angle(w[1] - w[0])).collect();
    let turning = slopes
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let steepest = slopes.iter().map(|t| t.abs()).fold(0.0, f64::max);
    println!(
        "end edges at {:.4} and {:.4} rad; largest turning {turning:.4}, steepest {steepest:.3}",
        slopes[0],
        slopes[n - 2]
    );
    assert!(slopes[0].abs() <= turning && slopes[n - 2].abs() <= turning);
    assert!(steepest > 10.0 * turning);
}

/// A clamp driven along a path — compressed by 10% over t = 2, released by t = 4, then
/// held — with steps of 0.03 that straddle the path's knots: after every step the end is
/// where the path puts it, the other clamp stays, and the filament bows out compressed
/// and straightens again once released.
#[test]
fn a_clamp_follows_its_path_across_the_knots() {
    let text = format!(
        "{COLUMN}[boundary]\nstart = {{ condition = \"clamped\" }}\n\
         end = {{ condition = \"clamped\", path = [[2.0, -0.1, 0.0], [4.0, 0.0, 0.0]] }}\n"
    )
    .replace(
        "vertices = 128\n",
        "vertices = 64\nperturbation = [{ mode = 1, amplitude = 1e-3 }]\n",
    );
    let scenario = Scenario::parse(&text, &[]).unwrap();
    let mut model = oddrod::scenario::build(&scenario).unwrap();
    let mut integrator = oddrod::integrator::Integrator::new(&model, Default::default()).unwrap();
    let start = model.rod.positions.clone();
    let n = start.len();
    let path = |t: f64| {
        let dx = if t < 2.0 {
            -0.05 * t
        } else if t < 4.0 {
            -0.1 + 0.05 * (t - 2.0)
        } else {
            0.0
        };
        oddrod::Vec2::new(dx, 0.0)
    };
    let (mut off, mut bowed) = (0.0f64, 0.0f64);
    let bow = |x: &[oddrod::Vec2]| x.iter().map(|p| (p.y - x[0].y).abs()).fold(0.0, f64::max);
    for _ in 0..400 {
        integrator.step(&mut model, 0.03).unwrap();
        let x = &model.rod.positions;
        off = off
            .max((x[n - 1] - start[n - 1] - path(model.rod.time)).norm())
            .max((x[0] - start[0]).norm());
        if (model.rod.time - 2.0).abs() < 0.015 {
            bowed = bow(x);
        }
    }
    let straight = bow(&model.rod.positions);
    println!(
        "ends off their paths by {off:.1e} at most; bowed out {bowed:.4} at t = 2, \
         {straight:.1e} at t = {:.2}",
        model.rod.time
    );
    assert!(off < 1e-12, "an end left its path by {off:e}");
    assert!(
        bowed > 0.05,
        "compressed by 10%, the filament must bow out: {bowed}"
    );
    assert!(
        straight < 1e-2 * bowed,
        "released, it must straighten: {straight}"
    );
}

#[test]
fn end_torque_bends_a_cantilever_into_an_arc() {
    let tau = 0.5;
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = 64\n[material]\ndensity = 0.0\n\
         [boundary]\nstart = {{ condition = \"clamped\" }}\nend = {{ torque = {tau} }}\n\
         [time]\ndt = 0.05\nduration = 40.0\noutput_interval = 1.0\n"
    );
    let sim = run(&text, &[]);
    let kappa = sim.model.rod.curvatures();
    let hinges = &kappa[..kappa.len() - 1];
    let worst = hinges.iter().map(|k| (k + tau).abs()).fold(0.0, f64::max);
    println!(
        "curvature along the cantilever: {:.6} … {:.6} (expected {:.6})",
        hinges[0],
        hinges[hinges.len() - 1],
        -tau
    );
    assert!(worst < 1e-6, "not a uniform arc: deviation {worst:e}");
}

const RING: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
    [material]\nzeta = 3.0\n[time]\ndt = 5e-3\nduration = 40.0\noutput_interval = 0.1\n";

#[test]
fn a_ring_wave_does_not_move_its_centre_of_mass() {
    for friction in ["0.5", "{ tangential = 0.2, normal = 1.0 }"] {
        let sim = run(
            &format!("{RING}[environment]\nfriction = {friction}\n"),
            &[],
        );
        let drift = (sim.model.rod.centroid() - oddrod::Vec2::zeros()).norm();
        println!("friction {friction}: centre of mass moved {drift:.2e}");
        assert!(drift < 1e-9, "a symmetric wave must not crawl: {drift:e}");
    }
}

/// Largest second difference of the curvature at the hinges of an open filament relative
/// to its largest possible value for their amplitude (1 for a pure sawtooth `±κ`
/// alternating hinge by hinge).
fn sawtooth(kappa: &[f64]) -> f64 {
    let kappa = &kappa[1..kappa.len() - 1];
    let top = kappa.iter().map(|k| k.abs()).fold(0.0, f64::max);
    let second = kappa
        .windows(3)
        .map(|w| (w[0] - 2.0 * w[1] + w[2]).abs())
        .fold(0.0, f64::max);
    if top == 0.0 {
        0.0
    } else {
        second / (4.0 * top)
    }
}

#[test]
fn a_free_filaments_waves_leave_through_its_end() {
    // A free inertial filament on an anisotropic substrate, ζ = 6 (waves travel to +s):
    // they leave through the end at s = L, and the filament straightens and stays put.
    // Taking κ = 0 beyond that end instead reflects them into a sawtooth that travels
    // back, is amplified, and makes the filament crawl at about one length unit per time
    // unit at any resolution (at t = 2 it was 0.87 of a pure sawtooth).
    let text = "[filament]\nshape = \"line\"\nlength = 8.0\nvertices = 128\n\
        perturbation = [{ mode = 5, amplitude = 0.02 }]\n[material]\nzeta = 6.0\n\
        [environment]\nfriction = { tangential = 0.5, normal = 4.0 }\n\
        [time]\ndt = 1e-3\nduration = 2.0\noutput_interval = 0.1\n[output]\nframes = false\n";
    let start = Simulation::new(Scenario::parse(text, &[]).unwrap()).unwrap();
    let (x0, e0) = (
        start.model.rod.centroid(),
        start.model.energy_budget().total(),
    );
    let early = run(text, &[]);
    let late = run(text, &["time.duration=30".to_string()]);
    let (early_saw, late_saw) = (
        sawtooth(&early.model.rod.curvatures()),
        sawtooth(&late.model.rod.curvatures()),
    );
    let energy = late.model.energy_budget().total();
    let moved = (late.model.rod.centroid() - x0).norm();
    println!(
        "energy {e0:.3e} → {energy:.3e} at t = 30, centre moved {moved:.3e}; \
         sawtooth {early_saw:.2} at t = 2, {late_saw:.2} at t = 30"
    );
    assert!(
        energy < 1e-2 * e0,
        "the waves must leave: energy {e0:e} → {energy:e}"
    );
    assert!(
        moved < 0.1,
        "a filament without waves cannot crawl: moved {moved}"
    );
    assert!(early_saw < 0.5, "a grid-scale wave at t = 2: {early_saw}");
}

#[test]
fn a_clamped_run_restored_from_its_state_continues_bit_for_bit() {
    // The clamps' tangents come from the initial shape, which the restored run rebuilds.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_compression.toml"
    ))
    .unwrap();
    let settings = [
        "time.duration=8".to_string(),
        "output.frames=false".to_string(),
    ];
    let whole = run(&text, &settings);
    let mut first = Simulation::new(Scenario::parse(&text, &settings).unwrap()).unwrap();
    let status = first.run_until(&mut Recorder::new(false), |step| {
        if step >= 3000 {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    });
    assert!(matches!(status, RunStatus::Stopped(_)), "{status:?}");
    let mut second = Simulation::restore(first.state()).unwrap();
    assert_eq!(
        second.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    assert_eq!(second.model.rod.positions, whole.model.rod.positions);
    assert_eq!(second.model.rod.velocities, whole.model.rod.velocities);
}

/// A chain (no bending) hanging under gravity w between pins D apart settles into the
/// catenary of its length L, `y = a cosh((x − D/2)/a) − a cosh(D/2a)` with
/// `L = 2a sinh(D/2a)`, and carries the tension `T = w a cosh((x − D/2)/a)` — shape and
/// edge tensions second order in Δs. Started from a parabola, overdamped on a substrate
/// (and without bending viscosity, whose drag on the links' turning slows the settling: by
/// 180 times for five vertices).
#[test]
fn a_hanging_chain_is_the_catenary_and_carries_its_tension() {
    let span = 1.5;
    let parabola: Vec<String> = (0..=400)
        .map(|i| {
            let x = span * f64::from(i) / 400.0;
            format!("[{x}, {}]", x * (x - span))
        })
        .collect();
    let errors: Vec<(f64, f64)> = [17, 33, 65]
        .iter()
        .map(|&n| {
            let sim = run(
                &format!(
                    "[filament]\nshape = \"points\"\npoints = [{}]\nvertices = {n}\n\
                     [material]\nbending = 0\ndensity = 0\nviscosity = 0\n\
                     [environment]\nfield = [0.0, -1.0]\nfriction = 1\n\
                     [boundary]\nstart = {{ condition = \"pinned\" }}\n\
                     end = {{ condition = \"pinned\" }}\n\
                     [time]\ndt = 0.05\nduration = 40\noutput_interval = 40\n\
                     [output]\nframes = false\n",
                    parabola.join(", ")
                ),
                &[],
            );
            let rod = &sim.model.rod;
            let settled = rod.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
            assert!(settled < 1e-9, "still moving at {settled:e}");
            // The catenary of the chain's own length, by bisection on a.
            let length = rod.rest.length();
            let (mut lo, mut hi) = (0.01f64, 100.0f64);
            for _ in 0..200 {
                let a = 0.5 * (lo + hi);
                if 2.0 * a * (span / (2.0 * a)).sinh() > length {
                    lo = a
                } else {
                    hi = a
                }
            }
            let a = 0.5 * (lo + hi);
            let height = |x: f64| a * ((x - span / 2.0) / a).cosh();
            let x = &rod.positions;
            let shape = x
                .iter()
                .map(|p| (p.y - height(p.x) + height(0.0)).abs())
                .fold(0.0, f64::max);
            let tensions = sim.edge_tensions();
            let tension = (0..n - 1)
                .map(|k| {
                    let expected = height(0.5 * (x[k].x + x[k + 1].x));
                    (tensions[k] / expected - 1.0).abs()
                })
                .fold(0.0, f64::max);
            println!(
                "N = {n}: a = {a:.8}, shape off by {shape:.3e}, tensions by {tension:.3e} \
                 (lowest {:.8})",
                tensions[n / 2]
            );
            (shape, tension)
        })
        .collect();
    for pair in errors.windows(2) {
        let orders = (
            (pair[0].0 / pair[1].0).log2(),
            (pair[0].1 / pair[1].1).log2(),
        );
        println!("orders: shape {:.2}, tension {:.2}", orders.0, orders.1);
        assert!((1.8..2.3).contains(&orders.0) && (1.8..2.3).contains(&orders.1));
    }
    assert!(errors[2].0 < 1e-4 && errors[2].1 < 1e-4, "{errors:?}");
}
