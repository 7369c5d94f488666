//! Growth rates of small ring perturbations against the ring dispersion relation
//! (DESIGN §4): a ring seeded with a mode-m perturbation of amplitude 1e−6 is run until
//! the decaying root has died out, and the measured complex rate `d ln û_m / dt` (real
//! part: growth; imaginary part: travel direction and frequency) is compared with
//! `λ₊` of `(m − m³)² (r + iζm) + βλ(m²+1) r⁵ + λ²(m²+1) r⁵ + λ m²(m²−1)² r = 0`.

use num_complex::Complex64;
use oddrod::integrator::{Integrator, IntegratorParams};
use oddrod::output::ring_modes;
use oddrod::scenario::{Scenario, build};

/// The root with the larger real part of the ring dispersion relation (ρ = A = η = 1).
fn ring_lambda_plus(r: f64, zeta: f64, beta: f64, m: f64) -> Complex64 {
    let a = (m * m + 1.0) * r.powi(5);
    let b = beta * (m * m + 1.0) * r.powi(5) + m * m * (m * m - 1.0).powi(2) * r;
    let c = Complex64::new(r, zeta * m) * (m - m * m * m).powi(2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let roots = [(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)];
    if roots[0].re > roots[1].re {
        roots[0]
    } else {
        roots[1]
    }
}

/// Measures `d ln û_m / dt` on `[t_start, t_end]` from a simulation with `n` vertices.
fn measured_rate(
    r: f64,
    zeta: f64,
    beta: f64,
    m: u32,
    n: usize,
    t_start: f64,
    t_end: f64,
) -> Complex64 {
    let dt = 1e-3;
    let text = format!(
        "[filament]\nshape = \"ring\"\nradius = {r}\nvertices = {n}\nperturbation = [{{ mode = {m}, amplitude = 1e-6 }}]\n\
         [material]\nzeta = {zeta}\n[environment]\nfriction = {beta}\n\
         [time]\ndt = {dt}\nduration = {t_end}\noutput_interval = 0.01\n"
    );
    let scenario = Scenario::parse(&text, &[]).unwrap();
    let mut model = build(&scenario).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    let coefficient = |model: &oddrod::model::Model| {
        let rod = &model.rod;
        ring_modes(&rod.positions, &rod.rest.voronoi, rod.rest.length()).coefficients
            [m as usize - 2]
    };
    let every = 10;
    let (mut sum, mut samples) = (Complex64::new(0.0, 0.0), 0);
    let mut previous = coefficient(&model);
    let steps = (t_end / dt).round() as usize;
    for step in 1..=steps {
        integrator.step(&mut model, dt).unwrap();
        if step % every == 0 {
            let current = coefficient(&model);
            if model.rod.time > t_start {
                // Principal logarithm over one short interval (|Im λ| Δt ≪ π).
                sum += (current / previous).ln() / (every as f64 * dt);
                samples += 1;
            }
            previous = current;
        }
    }
    sum / samples as f64
}

/// Relative errors of the measured growth rate and frequency at `n` vertices.
fn errors(r: f64, zeta: f64, beta: f64, m: u32, n: usize) -> (f64, f64) {
    let expected = ring_lambda_plus(r, zeta, beta, f64::from(m));
    let measured = measured_rate(r, zeta, beta, m, n, 3.0, 8.0);
    let re_err = (measured.re - expected.re).abs() / expected.re.abs();
    let im_err = if expected.im == 0.0 {
        measured.im.abs()
    } else {
        (measured.im - expected.im).abs() / expected.im.abs()
    };
    println!(
        "r={r} ζ={zeta} β={beta} m={m} N={n}: measured {:.5}{:+.5}i, dispersion {:.5}{:+.5}i, errors {:.2e} / {:.2e}",
        measured.re, measured.im, expected.re, expected.im, re_err, im_err
    );
    (re_err, im_err)
}

/// Within 2% at 256 vertices, and second order in Δs: halving the spacing divides the
/// growth-rate error by about four.
fn check(r: f64, zeta: f64, beta: f64, m: u32) {
    let (re_coarse, _) = errors(r, zeta, beta, m, 128);
    let (re_err, im_err) = errors(r, zeta, beta, m, 256);
    assert!(re_err < 0.02, "growth rate off by {:.2}%", 100.0 * re_err);
    assert!(
        im_err < 0.02,
        "frequency off by {:.2}% (or wrong travel direction)",
        100.0 * im_err
    );
    let order = (re_coarse / re_err).log2();
    println!("  spatial order of the growth rate: {order:.2}");
    assert!(
        (1.7..2.3).contains(&order),
        "spatial order {order:.2}, expected 2"
    );
}

#[test]
fn passive_ring_relaxes_at_the_dispersion_rate() {
    check(1.0, 0.0, 0.0, 2);
}

#[test]
fn nonreciprocal_ring_grows_and_travels_at_the_dispersion_rate() {
    check(1.0, 2.0, 0.0, 2);
}

#[test]
fn friction_selects_mode_three_at_the_dispersion_rate() {
    check(1.0, 4.0, 15.0, 3);
}

#[test]
fn larger_ring_mode_three_at_the_dispersion_rate() {
    check(1.5, 2.0, 0.0, 3);
}
