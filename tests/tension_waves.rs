//! Tension waves. A filament under tension `T` carries transverse waves of speed
//! `c = √(T/ρ)`, up to `q = π/Δs`: constraint forces taken at the start of the step would
//! step them explicitly, stable only for `c·dt/Δs ≲ 1`, so that the stable time step
//! would halve every time the vertex count doubles. The constraint forces act at the
//! midpoint, where the quadratic edge constraints have an exact discrete gradient: they
//! do no work, and no time step limit comes from tension.
//!
//! Chains under gravity (`g = 9.81`, `ρ = 1`, `L = 1`, a small bending rigidity, no
//! dissipation) at `c·dt/Δs = 10`, with `c = √(g L)` the fastest wave (at the pin):
//! a hanging chain and a sagging pinned–pinned one keep a bounded energy error that
//! shrinks as dt², take no split steps, and a hanging chain swings at the period of its
//! small-amplitude theory. With friction, the pinned–pinned chain comes to rest on the
//! catenary, converging at second order in Δs.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::model::Model;

const GRAVITY: f64 = 9.81;

/// The first zero of the Bessel function `J₀`.
const BESSEL_ZERO: f64 = 2.404_825_557_695_773;

/// A chain of `vertices` vertices along +x from the origin, pinned at its start (and at
/// its end if `pinned_pinned`), under gravity `field`, with bending rigidity `bending`,
/// friction `friction` and no viscosity.
fn chain(
    vertices: usize,
    perturbation: &str,
    field: [f64; 2],
    pinned_pinned: bool,
    friction: f64,
) -> Model {
    let end = if pinned_pinned { "pinned" } else { "free" };
    model_from(&format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = {vertices}\n\
         perturbation = [{perturbation}]\n\
         [material]\nbending = 1e-3\nviscosity = 0.0\n\
         [boundary]\nstart = {{ condition = \"pinned\" }}\nend = {{ condition = \"{end}\" }}\n\
         [environment]\nfield = [{}, {}]\nfriction = {friction}\n\
         [time]\ndt = 1e-3\nduration = 1\noutput_interval = 1\n",
        field[0], field[1]
    ))
}

/// The time step at which the fastest tension wave, `c = √(g L)`, crosses ten edges.
fn ten_edges_per_step(vertices: usize) -> f64 {
    10.0 / (vertices - 1) as f64 / GRAVITY.sqrt()
}

/// The largest `|E(t) − E(0)|` over `duration`, after asserting that no step split, every
/// edge stayed exact and the steps took fewer than ten Newton iterations on average.
fn largest_energy_error(mut model: Model, dt: f64, duration: f64) -> f64 {
    let e0 = model.energy_budget().total();
    let mut integrator = integrator_for(&model);
    let steps = (duration / dt).round() as usize;
    let (mut largest, mut iterations) = (0.0f64, 0);
    for _ in 0..steps {
        let info = integrator.step(&mut model, dt).expect("step");
        assert_eq!(info.substeps, 1, "a split step at t = {}", model.rod.time);
        assert!(info.edge_error <= 1e-12, "{info:?}");
        largest = largest.max((model.energy_budget().total() - e0).abs());
        iterations += info.iterations;
    }
    let per_step = iterations as f64 / steps as f64;
    assert!(per_step < 10.0, "{per_step} Newton iterations per step");
    largest
}

/// Energy errors at 64–512 vertices with `c·dt/Δs = 10` are bounded (below `bound`,
/// with no split step), and at 128 vertices they shrink as dt² as dt is halved four times
/// from `c·dt/Δs = 10` (least-squares order over the five above 1.7, the last two
/// halvings' above 1.9).
fn assert_second_order_at_ten_edges_per_step(
    make: impl Fn(usize) -> Model,
    duration: f64,
    bound: f64,
) {
    for n in [64, 128, 256, 512] {
        let dt = ten_edges_per_step(n);
        let error = largest_energy_error(make(n), dt, duration);
        println!("N = {n}: dt = {dt:.4e}, max |ΔE| = {error:.3e}");
        assert!(error < bound, "N = {n}: {error:e}");
    }
    let errors: Vec<f64> = [1.0, 0.5, 0.25, 0.125, 0.0625]
        .iter()
        .map(|f| largest_energy_error(make(128), f * ten_edges_per_step(128), duration))
        .collect();
    let order = fitted_order(&errors);
    let last: Vec<f64> = errors[2..]
        .windows(2)
        .map(|w| (w[0] / w[1]).log2())
        .collect();
    println!("N = 128, dt halved four times: {errors:?}, order {order:.2}, last {last:.2?}");
    assert!(order > 1.7, "order {order}");
    assert!(last.iter().all(|&p| p > 1.9), "{last:?}");
}

/// Least-squares slope of `log₂ error` against halvings of the step.
fn fitted_order(errors: &[f64]) -> f64 {
    let k = errors.len() as f64;
    let xs: Vec<f64> = (0..errors.len()).map(|i| i as f64).collect();
    let ys: Vec<f64> = errors.iter().map(|e| -e.log2()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
    let cov: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    cov / var
}

#[test]
fn a_hanging_chain_keeps_its_energy_at_ten_edges_per_step() {
    // Hanging along +x from a pin, bent by a half sine of amplitude 0.05. Measured:
    // 7.0e-6, 2.8e-6, 6.5e-7, 1.6e-7 at 64–512 vertices; at 128, order 2.0 in dt from
    // the first halving. With the constraint forces at the start of the step the same
    // runs fail within 20 steps.
    assert_second_order_at_ten_edges_per_step(
        |n| {
            chain(
                n,
                "{ mode = 1, amplitude = 0.05 }",
                [GRAVITY, 0.0],
                false,
                0.0,
            )
        },
        3.4,
        3e-5,
    );
}

#[test]
fn a_sagging_chain_keeps_its_energy_at_ten_edges_per_step() {
    // Pinned at both ends, which the sag (a half sine of amplitude 0.2) brings 8%
    // closer than its length, released from rest under gravity along −y. Measured:
    // 8.8e-8, 3.6e-8, 1.3e-8, 5.2e-9 at 64–512 vertices; at 128 vertices 3.6e-8, 1.3e-8,
    // 5.3e-9, 1.2e-9, 2.9e-10 as dt halves (second order from c·dt/Δs = 2.5 down).
    assert_second_order_at_ten_edges_per_step(
        |n| {
            chain(
                n,
                "{ mode = 1, amplitude = -0.2 }",
                [0.0, -GRAVITY],
                true,
                0.0,
            )
        },
        2.0,
        1e-6,
    );
}

/// The catenary of length `length` hanging from pins at the origin and at `(span, rise)`:
/// `y(x) = a (cosh(x/a + v) − cosh v)`, with `4a² sinh²(span/2a) = length² − rise²` and
/// `v = atanh(rise/length) − span/2a`.
fn catenary(span: f64, rise: f64, length: f64) -> impl Fn(f64) -> f64 {
    // 2a sinh(D/2a) decreases from ∞ to D as a grows: bisect on a.
    let chord = (length * length - rise * rise).sqrt();
    let (mut lo, mut hi) = (1e-3f64, 1e3f64);
    for _ in 0..200 {
        let a = (lo * hi).sqrt();
        if 2.0 * a * (span / (2.0 * a)).sinh() > chord {
            lo = a;
        } else {
            hi = a;
        }
    }
    let a = lo;
    let v = (rise / length).atanh() - span / (2.0 * a);
    move |x: f64| a * ((x / a + v).cosh() - v.cosh())
}

#[test]
fn a_damped_sagging_chain_comes_to_rest_on_the_catenary() {
    // Without bending, with friction, from the half-sine sag to rest; the vertical
    // distance of every vertex from the catenary through the pins with the chain's
    // length, at 16–128 edges.
    let mut errors = Vec::new();
    for n in [17, 33, 65, 129] {
        let mut model = chain(
            n,
            "{ mode = 1, amplitude = -0.2 }",
            [0.0, -GRAVITY],
            true,
            4.0,
        );
        model.set_parameter("bending", 0.0);
        let mut integrator = integrator_for(&model);
        let dt = ten_edges_per_step(n) / 10.0;
        let steps = (30.0 / dt).round() as usize;
        for _ in 0..steps {
            integrator.step(&mut model, dt).expect("step");
        }
        let x = &model.rod.positions;
        let (span, rise) = (x[n - 1].x - x[0].x, x[n - 1].y - x[0].y);
        let shape = catenary(span, rise, 1.0);
        let error = x
            .iter()
            .map(|p| (p.y - x[0].y - shape(p.x - x[0].x)).abs())
            .fold(0.0, f64::max);
        let speed = model
            .tangential_velocities()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.norm()));
        println!(
            "{} edges: pins {span:.4}, {rise:.4} apart, max |y − y_catenary| = {error:.3e}, speed {speed:.1e}",
            n - 1
        );
        assert!(speed < 1e-8, "not at rest: {speed:e}");
        errors.push(error);
    }
    let order = fitted_order(&errors);
    println!("order in Δs {order:.2}");
    assert!(order > 1.9, "order {order}");
    assert!(errors[3] < 1e-3, "{errors:?}");
}

/// `J₀(z √(1 − s/L))`: the lateral shape of a hanging chain's first mode, at arclength
/// `s` from the pin (zero there, largest at the free end).
fn first_mode(s: f64) -> f64 {
    libm::j0(BESSEL_ZERO * (1.0 - s).max(0.0).sqrt())
}

#[test]
fn a_hanging_chain_swings_at_the_period_of_its_first_mode() {
    // ω = (z/2) √(g/L), z = 2.4048 the first zero of J₀ (Bernoulli's hanging chain), from
    // the tip's zero crossings over five periods, started in the mode's shape with a
    // tip displacement of 1% of the length. Measured: +1.2e-2, +3.0e-3, +7.1e-4 at 32,
    // 64, 128 edges (second order in Δs).
    let omega = 0.5 * BESSEL_ZERO * GRAVITY.sqrt();
    let period = std::f64::consts::TAU / omega;
    let mut errors = Vec::new();
    for n in [33, 65, 129] {
        let mut model = chain(n, "", [GRAVITY, 0.0], false, 0.0);
        // Equal edges along the mode shape: tangent angle θ(s) = a u'(s).
        let ds = 1.0 / (n - 1) as f64;
        let amplitude = 0.01;
        let mut p = Vec2::zeros();
        for i in 0..n {
            model.rod.positions[i] = p;
            let s = (i as f64 + 0.5) * ds;
            let slope = amplitude * (first_mode(s + 1e-6) - first_mode(s - 1e-6)) / 2e-6;
            let theta = slope.atan();
            p += Vec2::new(theta.cos(), theta.sin()) * ds;
        }
        let mut integrator = integrator_for(&model);
        let dt = ten_edges_per_step(n);
        let mut crossings = Vec::new();
        let mut previous = (0.0, model.rod.positions[n - 1].y);
        while crossings.len() < 11 {
            integrator.step(&mut model, dt).expect("step");
            let now = (model.rod.time, model.rod.positions[n - 1].y);
            if previous.1.signum() != now.1.signum() {
                let t = previous.0 + (now.0 - previous.0) * previous.1 / (previous.1 - now.1);
                crossings.push(t);
            }
            previous = now;
            assert!(model.rod.time < 20.0 * period);
        }
        let measured = (crossings[10] - crossings[0]) / 5.0;
        let error = measured / period - 1.0;
        println!(
            "{} edges: period {measured:.6} against {period:.6} ({error:+.2e})",
            n - 1
        );
        errors.push(error.abs());
    }
    let order = fitted_order(&errors);
    println!("order in Δs {order:.2}");
    assert!(order > 1.9, "order {order}");
    assert!(errors[2] < 1e-3, "{errors:?}");
}
