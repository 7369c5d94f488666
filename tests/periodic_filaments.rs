//! Periodic flat filaments against the flat dispersion relation and the elastica.
//!
//! * Small modes `ŷ_k` of a filament of length 2π per period (so `q = 2πk/P ≈ k`) grow
//!   and travel at `λ₊` of `ρ λ² + (β + η q⁴) λ + A q⁴ + Λ₀ q² + i ζ q⁵ = 0` within 1% at
//!   128 vertices: the inertial instability, buckling under compression (real growth
//!   inside `q² < −Λ₀/A`, decay outside), its advection by ζ, friction, the overdamped
//!   limit; second order in Δs and in dt.
//! * The friction threshold `ζ* = (4/3) q*³`, `q* = (3β)^{1/4}`, found by a sweep over ζ.
//! * Under a compression beyond Euler's load the stress-controlled period settles at the
//!   periodic elastica's, `P/L = 2E(m)/K(m) − 1` with `Λ₀ = −16 A K(m)²/L²`, second order
//!   in Δs.
//! * Walls along the filament confine its travelling buckle to a channel, which it never
//!   enters, and it keeps travelling one way there.
//! * Momentum is conserved to round-off; with nothing dissipating, the energy
//!   `T + E_bend − Λ₀ P` is conserved to the scheme's order; a stopped run resumes bit for
//!   bit; bad input is refused naming the key.

mod common;

use num_complex::Complex64;
use oddrod::integrator::{Integrator, IntegratorParams};
use oddrod::model::Model;
use oddrod::output::periodic_modes;
use oddrod::scenario::{Scenario, build};
use std::f64::consts::{PI, TAU};

/// A periodic filament of length 2π with `n` vertices, mode `k` seeded at `amplitude`.
fn scenario(n: usize, k: u32, amplitude: f64, body: &str, dt: f64, duration: f64) -> Scenario {
    let text = format!(
        "[filament]\nshape = \"periodic\"\nlength = {TAU}\nvertices = {n}\n\
         perturbation = [{{ mode = {k}, amplitude = {amplitude} }}]\n{body}\n\
         [time]\ndt = {dt}\nduration = {duration}\noutput_interval = {duration}\n"
    );
    Scenario::parse(&text, &[]).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The period `P` of a model.
fn period(model: &Model) -> f64 {
    let p = model.rod.polyline();
    model.rod.positions[p.period_index().expect("periodic")].x
}

/// `ŷ_k` of a model.
fn mode(model: &Model, k: u32) -> Complex64 {
    let p = model.rod.polyline();
    periodic_modes(&model.rod.positions, p.vertices)[k as usize - 1]
}

/// The measured `d ln ŷ_k / dt` between `t_start` and `t_end`, and the period then.
fn measured_rate(s: &Scenario, k: u32, t_start: f64, t_end: f64) -> (Complex64, f64) {
    let mut model = build(s).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    let dt = s.time.dt;
    let steps = |t: f64| (t / dt).round() as usize;
    for _ in 0..steps(t_start) {
        integrator.step(&mut model, dt).unwrap();
    }
    let (before, t0) = (mode(&model, k), model.rod.time);
    for _ in steps(t_start)..steps(t_end) {
        integrator.step(&mut model, dt).unwrap();
    }
    let (after, t1) = (mode(&model, k), model.rod.time);
    // Unwrap the phase over the interval from its increments at every step would need
    // them; instead the interval is short enough that |Im λ| (t1 − t0) < π.
    ((after / before).ln() / (t1 - t0), period(&model))
}

/// One case: `(ζ, β, Λ₀, ρ, k)`.
struct Case {
    zeta: f64,
    beta: f64,
    tension: f64,
    density: f64,
    k: u32,
}

impl Case {
    /// The roots of the flat dispersion relation at `q` (A = η = 1), `λ₊` first.
    fn roots(&self, q: f64) -> oddrod::linear::Roots {
        let p = oddrod::linear::Parameters {
            density: self.density,
            zeta: self.zeta,
            friction: self.beta,
            ..Default::default()
        };
        oddrod::linear::flat_roots(&p, self.tension, q)
    }

    /// `λ₊` at `q`.
    fn lambda(&self, q: f64) -> Complex64 {
        self.roots(q)[0]
    }

    /// A window of measurement at wavenumber `q`: from when the other root has fallen
    /// to 1e−7 of `λ₊`'s mode (the seed excites both), over an interval short enough
    /// for the phase (`|Im λ| Δt < π/2`) and whole in steps of `dt`.
    fn window(&self, q: f64) -> (f64, f64) {
        let start = match self.roots(q)[..] {
            [plus, minus] => (16.0 / (plus.re - minus.re)).ceil(),
            _ => 0.5,
        };
        (start, start + 0.4)
    }

    fn body(&self) -> String {
        format!(
            "[material]\nzeta = {}\ndensity = {}\n[environment]\nfriction = {}\ntension = {}\n",
            self.zeta, self.density, self.beta, self.tension
        )
    }

    /// The relative errors of the measured growth rate and frequency at `n` vertices and
    /// step `dt`, against `λ₊` at the measured period's `q`.
    fn errors(&self, n: usize, dt: f64) -> (f64, f64, Complex64, Complex64) {
        let q = f64::from(self.k);
        let (t_start, t_end) = self.window(q);
        let s = scenario(n, self.k, 1e-6, &self.body(), dt, t_end);
        let (measured, p) = measured_rate(&s, self.k, t_start, t_end);
        let q = TAU * f64::from(self.k) / p;
        let expected = self.lambda(q);
        let re = (measured.re - expected.re).abs() / expected.re.abs();
        let im = if expected.im == 0.0 {
            measured.im.abs()
        } else {
            (measured.im - expected.im).abs() / expected.im.abs()
        };
        (re, im, measured, expected)
    }
}

const CASES: [Case; 6] = [
    // The inertial instability (q < ζ), no prestress.
    Case {
        zeta: 2.0,
        beta: 0.0,
        tension: 0.0,
        density: 1.0,
        k: 1,
    },
    // Reciprocal buckling: q² = 1 < −Λ₀ grows (real), q² = 4 > −Λ₀ decays.
    Case {
        zeta: 0.0,
        beta: 0.0,
        tension: -2.0,
        density: 1.0,
        k: 1,
    },
    Case {
        zeta: 0.0,
        beta: 0.0,
        tension: -2.0,
        density: 1.0,
        k: 2,
    },
    // Buckling advected by ζ.
    Case {
        zeta: 3.0,
        beta: 0.0,
        tension: -1.0,
        density: 1.0,
        k: 2,
    },
    // Friction.
    Case {
        zeta: 4.0,
        beta: 1.0,
        tension: 0.0,
        density: 1.0,
        k: 1,
    },
    // The overdamped limit, under tension.
    Case {
        zeta: 2.0,
        beta: 1.0,
        tension: 0.5,
        density: 0.0,
        k: 1,
    },
];

#[test]
fn small_modes_grow_and_travel_at_the_flat_dispersion_rate() {
    for case in &CASES {
        let (re, im, measured, expected) = case.errors(128, 1e-3);
        println!(
            "ζ = {}, β = {}, Λ₀ = {}, ρ = {}, k = {}: measured {measured:.6}, λ₊ {expected:.6}, \
             errors {re:.2e} / {im:.2e}",
            case.zeta, case.beta, case.tension, case.density, case.k
        );
        assert!(re < 0.01, "growth rate off by {:.2}%", 100.0 * re);
        assert!(
            im < 0.01 || (expected.im == 0.0 && im < 1e-9),
            "frequency off by {im:e} (or wrong travel direction)"
        );
        assert_eq!(measured.re > 0.0, expected.re > 0.0, "growth against decay");
    }
}

/// The discrete model's own spectrum (`flat_spectrum`) predicts what the simulation does
/// at the same resolution, far closer than the continuum (the difference left is the
/// time step's), and converges to the continuum at second order in Δs.
#[test]
fn the_discrete_flat_spectrum_predicts_the_simulation() {
    for case in &CASES {
        let s = scenario(32, case.k, 0.0, &case.body(), 1e-3, 1.0);
        let model = build(&s).unwrap();
        let q = TAU * f64::from(case.k) / period(&model);
        let discrete = oddrod::linear::flat_spectrum(&model, [q]).unwrap()[0].1[0];
        let (_, _, measured, continuum) = case.errors(32, 1e-3);
        let (to_discrete, to_continuum) =
            ((measured - discrete).norm(), (measured - continuum).norm());
        println!(
            "k = {}: measured {measured:.6}, discrete {discrete:.6}, continuum {continuum:.6}",
            case.k
        );
        assert!(to_discrete < 1e-5 * continuum.norm() && to_discrete < 0.01 * to_continuum);
    }
    let case = &CASES[3];
    let errors: Vec<f64> = [32, 64, 128]
        .iter()
        .map(|&n| {
            let model = build(&scenario(n, case.k, 0.0, &case.body(), 1e-3, 1.0)).unwrap();
            let q = f64::from(case.k);
            let discrete = oddrod::linear::flat_spectrum(&model, [q]).unwrap()[0].1[0];
            (discrete - case.lambda(q)).norm()
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("discrete against continuum: {errors:.3?}, orders {orders:.3?}");
    for order in orders {
        assert!((1.9..2.1).contains(&order), "order {order:.2}");
    }
    let ring = build(
        &Scenario::parse(
            "[filament]\nshape = \"ring\"\nradius = 1\nvertices = 32\n\
             [time]\ndt = 0.01\nduration = 1\noutput_interval = 1\n",
            &[],
        )
        .unwrap(),
    )
    .unwrap();
    assert!(oddrod::linear::flat_spectrum(&ring, [1.0]).is_err());
}

/// The period's inertia, a fictitious degree of freedom, does not change the small modes
/// (the period moves at second order in their amplitude).
#[test]
fn the_rates_do_not_depend_on_the_period_mass() {
    let case = &CASES[3];
    let (start, end) = case.window(2.0);
    let rate = |mass: &str| {
        let body = case
            .body()
            .replace("[material]", &format!("period_mass = {mass}\n[material]"));
        let s = scenario(64, 2, 1e-6, &body, 1e-3, end);
        measured_rate(&s, 2, start, end).0
    };
    let (light, heavy) = (rate("0.01"), rate("100.0"));
    println!("M_P = 0.01: {light:.9}, M_P = 100: {heavy:.9}");
    assert!(
        (light - heavy).norm() < 1e-6 * light.norm(),
        "{light} vs {heavy}"
    );
}

/// The rate's error against the continuum is second order in Δs (at a step small enough
/// not to matter), and its change with the step second order in dt (against the same
/// filament at dt/8).
#[test]
fn the_rates_converge_at_second_order_in_space_and_time() {
    let case = &CASES[3];
    let space: Vec<f64> = [32, 64, 128]
        .iter()
        .map(|&n| (case.errors(n, 1e-3).2 - case.errors(n, 1e-3).3).norm())
        .collect();
    let space_orders: Vec<f64> = space.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("Δs errors {space:.3?}, orders {space_orders:.3?}");
    // Differences of successive halvings: `λ(dt) − λ(dt/2) ∝ dt²`.
    let rates: Vec<Complex64> = [0.05, 0.025, 0.0125, 0.00625]
        .iter()
        .map(|&dt| case.errors(64, dt).2)
        .collect();
    let time: Vec<f64> = rates.windows(2).map(|r| (r[0] - r[1]).norm()).collect();
    let time_orders: Vec<f64> = time.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("dt errors {time:.3?}, orders {time_orders:.3?}");
    for order in space_orders.iter().chain(&time_orders) {
        assert!((1.8..2.3).contains(order), "order {order:.2}, expected 2");
    }
}

/// A sweep over ζ at β = 1/3, where `q* = (3β)^{1/4} = 1` is mode 1: the growth rate of
/// mode 1 changes sign at `ζ* = (4/3) q*³ = 4/3`.
#[test]
fn a_sweep_over_zeta_finds_the_friction_threshold() {
    let zetas = [1.2, 1.3, 1.4, 1.5];
    let rates: Vec<f64> = zetas
        .iter()
        .map(|&zeta| {
            let case = Case {
                zeta,
                beta: 1.0 / 3.0,
                tension: 0.0,
                density: 1.0,
                k: 1,
            };
            let (start, end) = case.window(1.0);
            let s = scenario(128, 1, 1e-6, &case.body(), 2e-3, end);
            measured_rate(&s, 1, start, end).0.re
        })
        .collect();
    println!("Re λ(ζ) = {rates:.5?}");
    let crossing = rates
        .windows(2)
        .zip(zetas.windows(2))
        .find(|(r, _)| r[0] < 0.0 && r[1] >= 0.0)
        .map(|(r, z)| z[0] + (z[1] - z[0]) * r[0] / (r[0] - r[1]))
        .expect("mode 1 turns unstable within the sweep");
    let (q_star, zeta_star) = oddrod::linear::friction_threshold(&oddrod::linear::Parameters {
        friction: 1.0 / 3.0,
        ..Default::default()
    });
    println!("threshold at ζ = {crossing:.5}; theory q* = {q_star:.5}, ζ* = {zeta_star:.5}");
    assert!((q_star - 1.0).abs() < 1e-12);
    assert!(
        (crossing - zeta_star).abs() < 0.01 * zeta_star,
        "threshold {crossing} vs {zeta_star}"
    );
}

/// Complete elliptic integrals `K(m)` and `E(m)` (parameter `m = k²`) by the AGM.
fn elliptic(m: f64) -> (f64, f64) {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    let mut sum = 0.5 * m;
    let mut power = 0.5;
    for _ in 0..40 {
        let c = 0.5 * (a - b);
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
        power *= 2.0;
        sum += power * c * c;
        if c.abs() < 1e-17 {
            break;
        }
    }
    let k = PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// The period of the periodic elastica of length `L` (one wave) under the compression
/// `F = −Λ₀ = 16 A K(m)²/L²`: `P = L (2E(m)/K(m) − 1)`.
fn elastica_period(length: f64, compression: f64) -> f64 {
    let target = (compression).sqrt() * length / 4.0;
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-15);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if elliptic(m).0 < target {
            lo = m;
        } else {
            hi = m;
        }
    }
    let (k, e) = elliptic(0.5 * (lo + hi));
    length * (2.0 * e / k - 1.0)
}

/// Beyond Euler's load `A (2π/L)² = 1` a compressed periodic filament buckles into the
/// elastica, and its period, free under the applied tension, settles at the elastica's.
#[test]
fn a_compressed_period_settles_at_the_elasticas() {
    let tension = -1.2;
    let expected = elastica_period(TAU, -tension);
    let body = format!(
        "[material]\ndensity = 0\nviscosity = 1\n[environment]\ntension = {tension}\nfriction = 1\n"
    );
    let errors: Vec<f64> = [32, 64, 128]
        .iter()
        .map(|&n| {
            let s = scenario(n, 1, 0.5, &body, 0.2, 600.0);
            let mut model = build(&s).unwrap();
            let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
            let mut last = period(&model);
            for step in 0..3000 {
                integrator.step(&mut model, 0.2).unwrap();
                if step == 2900 {
                    last = period(&model);
                }
            }
            let p = period(&model);
            assert!((p - last).abs() < 1e-12, "still moving: {last} → {p}");
            println!("N = {n}: P = {p:.12}, elastica {expected:.12}");
            (p - expected).abs() / expected
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("errors {errors:.3?}, orders {orders:.3?}");
    assert!(errors[2] < 1e-3, "{errors:?}");
    for order in orders {
        assert!((1.8..2.3).contains(&order), "order {order:.2}");
    }
    // Under tension the period opens to the full length.
    let s = scenario(64, 1, 0.3, &body.replace("-1.2", "0.5"), 0.05, 100.0);
    let mut model = build(&s).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    for _ in 0..2000 {
        integrator.step(&mut model, 0.05).unwrap();
    }
    let p = period(&model);
    assert!((p - model.rod.rest.length()).abs() < 1e-9, "P = {p}");
}

/// The nonlinear fate of a compressed nonreciprocal filament, overdamped and without
/// friction: the Euler elastica of the applied compression, advected along the filament
/// at exactly `c = ζ/η`, one way (the sign of ζ). For `κ(s − ct)` the moment
/// `A κ + ζ ∂ₛκ + η ∂ₜκ` is `A κ` when `c = ζ/η`, so the passive elastica is an exact
/// travelling solution: its period, amplitude and shape do not depend on ζ.
#[test]
fn the_buckled_nonreciprocal_filament_is_the_elastica_advected_at_zeta_over_eta() {
    let run = |zeta: f64| {
        let body =
            format!("[material]\ndensity = 0\nzeta = {zeta}\n[environment]\ntension = -1.2\n");
        let s = scenario(64, 1, 0.5, &body, 0.04, 120.0);
        let mut model = build(&s).unwrap();
        let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
        for _ in 0..2500 {
            integrator.step(&mut model, 0.04).unwrap();
        }
        let before = mode(&model, 1);
        let t0 = model.rod.time;
        for _ in 0..25 {
            integrator.step(&mut model, 0.04).unwrap();
        }
        let rate = (mode(&model, 1) / before).ln() / (model.rod.time - t0);
        (period(&model), mode(&model, 1).norm(), rate)
    };
    let (still, amplitude, _) = run(0.0);
    for zeta in [1.0, -2.0] {
        let (p, a, rate) = run(zeta);
        println!(
            "ζ = {zeta}: P = {p:.9} (ζ = 0: {still:.9}), |ŷ₁| = {a:.9} ({amplitude:.9}), λ = {rate:.6}"
        );
        assert!((p - still).abs() < 1e-4 * still, "period {p} vs {still}");
        assert!(
            (a - amplitude).abs() < 1e-4 * amplitude,
            "amplitude {a} vs {amplitude}"
        );
        assert!(rate.re.abs() < 1e-6, "steady: {rate}");
        // ŷ₁ ∝ e^{−i c q t}: travelling towards +s for ζ > 0 at c = ζ/η (q = 2π/L = 1),
        // to the discretisation error (2–3e-3 at 64 vertices and dt = 0.04, 4e-4 at 128).
        assert!(
            (-rate.im - zeta).abs() < 5e-3 * zeta.abs(),
            "speed {} vs ζ/η = {zeta}",
            -rate.im
        );
    }
}

/// Whether any segment of one period crosses another of it or of the neighbouring
/// periods (not sharing a vertex), checked pair by pair: independent of the library's
/// own flag.
fn crosses_itself_or_its_images(model: &Model) -> bool {
    let p = model.rod.polyline();
    let (n, x) = (p.vertices, &model.rod.positions);
    let w = x[n];
    let segment = |k: usize, image: f64| {
        let end = if k + 1 == n { x[0] + w } else { x[k + 1] };
        (x[k] + w * image, end + w * image)
    };
    let cross = |a: oddrod::Vec2, b: oddrod::Vec2| a.x * b.y - a.y * b.x;
    let proper = |(p0, p1): (oddrod::Vec2, oddrod::Vec2),
                  (q0, q1): (oddrod::Vec2, oddrod::Vec2)| {
        let d1 = cross(q1 - q0, p0 - q0);
        let d2 = cross(q1 - q0, p1 - q0);
        let d3 = cross(p1 - p0, q0 - p0);
        let d4 = cross(p1 - p0, q1 - p0);
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    };
    for k in 0..n {
        for image in [-1.0, 0.0, 1.0] {
            for l in 0..n {
                // Unwrapped indices k and l + image·n; neighbours share a vertex.
                let gap = (l as f64 + image * n as f64 - k as f64).abs();
                if gap > 1.5 && proper(segment(k, 0.0), segment(l, image)) {
                    return true;
                }
            }
        }
    }
    false
}

/// Under 1.8 Euler loads with friction the pulsating buckle reaches the neighbouring
/// periods: without contact it passes through them, with contact (which searches the
/// images) it never does, and the contact force's Jacobian, image pairs and the period's
/// entries included, matches finite differences.
#[test]
fn contact_keeps_a_buckled_filament_out_of_its_images() {
    let run = |contact: &str| {
        let body = format!(
            "[material]\ndensity = 0\nzeta = 1\n[environment]\ntension = -1.8\nfriction = 1\n{contact}"
        );
        let s = scenario(64, 1, 0.3, &body, 0.02, 40.0);
        let mut model = build(&s).unwrap();
        let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
        let probe = oddrod::forces::SelfContact::new(0.1, 1.0);
        let image_contacts = |model: &Model| {
            let rod = &model.rod;
            probe
                .contacts(rod.polyline(), &rod.positions, &rod.rest.edge_lengths)
                .iter()
                .filter(|c| c.image != 0.0)
                .count()
        };
        let (mut crossed, mut touching) = (0, None);
        for step in 1..=2000 {
            integrator.step(&mut model, 0.02).unwrap();
            if step % 10 == 0 && crosses_itself_or_its_images(&model) {
                crossed += 1;
            }
            if step % 10 == 0 && image_contacts(&model) > 0 {
                touching = Some((model.rod.clone(), image_contacts(&model)));
            }
        }
        (model, crossed, touching)
    };
    let (_, without, _) = run("");
    let (mut model, with, touching) = run("contact = { thickness = 0.1 }\n");
    println!("outputs crossing: {without} of 200 without contact, {with} with it");
    assert!(without > 20, "the test must reach the images");
    assert_eq!(with, 0);
    let (rod, images) = touching.expect("contacts with the neighbouring periods");
    model.rod = rod;
    let contact = model
        .forces
        .iter()
        .find(|f| f.name() == "self-contact")
        .expect("contact");
    let rod = &model.rod;
    // The force is −∇E, image pairs and the period's entry included (central differences
    // of the energy; the barrier's Newton matrix freezes the closest points, so it is
    // not the exact Hessian and is not compared).
    let energy = |x: &[oddrod::Vec2]| {
        let geometry = {
            let mut g = rod.rest.geometry();
            g.update(x, &rod.rest.voronoi);
            g
        };
        let state = oddrod::forces::RodState {
            rest: &rod.rest,
            positions: x,
            velocities: &rod.velocities,
            geometry: &geometry,
            time: rod.time,
        };
        (contact.energy(&state).unwrap(), {
            let mut out = vec![oddrod::Vec2::zeros(); x.len()];
            contact.add_force(&state, &mut out);
            out
        })
    };
    let (_, force) = energy(&rod.positions);
    let scale = force.iter().fold(0.0f64, |m, f| m.max(f.amax()));
    let eps = 1e-8;
    for i in 0..rod.positions.len() {
        for d in 0..2 {
            let (mut up, mut down) = (rod.positions.clone(), rod.positions.clone());
            up[i][d] += eps;
            down[i][d] -= eps;
            let fd = -(energy(&up).0 - energy(&down).0) / (2.0 * eps);
            assert!(
                (fd - force[i][d]).abs() <= 1e-5 * scale,
                "entry {i}.{d}: {fd} vs {}",
                force[i][d]
            );
        }
    }
    let period = force[rod.polyline().vertices];
    println!("{images} image contacts; force on the period {period:?} (largest force {scale:.3e})");
    assert!(
        period.x.abs() > 1e-3 * scale,
        "the image contacts push on the period"
    );
}

/// Momentum is conserved to round-off under active waves; with no dissipation the
/// energy `T + E_bend − Λ₀ P` stays within the midpoint rule's error.
#[test]
fn momentum_and_energy_are_conserved() {
    let s = scenario(
        64,
        2,
        0.05,
        "[material]\nzeta = 2.0\nviscosity = 0.3\n[environment]\ntension = -0.5\n",
        0.01,
        5.0,
    );
    let mut model = build(&s).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    let mut largest = 0.0f64;
    for _ in 0..500 {
        integrator.step(&mut model, 0.01).unwrap();
        largest = largest.max(model.rod.momentum().norm());
    }
    let speed = model
        .rod
        .velocities
        .iter()
        .fold(0.0f64, |m, v| m.max(v.norm()));
    println!("largest |Σ m v| {largest:e}, largest speed {speed:e}");
    assert!(speed > 1e-3, "the waves move the filament");
    assert!(largest < 1e-13, "momentum {largest:e}");

    let s = scenario(
        64,
        2,
        0.1,
        "[material]\nviscosity = 0\n[environment]\ntension = -0.5\n",
        0.01,
        5.0,
    );
    let mut model = build(&s).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    let energy = |m: &Model| m.energy_budget().total();
    let start = energy(&model);
    let mut drift = 0.0f64;
    for _ in 0..500 {
        integrator.step(&mut model, 0.01).unwrap();
        drift = drift.max((energy(&model) - start).abs());
    }
    // `E = T + E_bend − Λ₀ P`, from rest.
    let bending = start - 0.5 * build(&s).map(|m| period(&m)).unwrap();
    println!("energy {start:.12}, bending part {bending:e}, largest drift {drift:e}");
    assert!(drift < 1e-4 * bending, "energy drift {drift:e}");
}

/// A periodic run stopped between checkpoints and resumed writes what the whole run does,
/// with its period free under a tension ramp or held.
#[test]
fn a_stopped_periodic_run_resumes_bit_for_bit() {
    use oddrod::output::{Checkpoint, RunFiles, Series};
    use oddrod::scenario::{RunStatus, Simulation};
    let free = "[environment]\ntension = -0.5\n\
                [[protocol]]\nat = 0.5\nuntil = 1.5\nramp = { tension = -1.5 }\n";
    let held = "[[protocol]]\nat = 0.5\nuntil = 1.5\nramp = { zeta = 3.0 }\n";
    for (period, control) in [("", free), ("period = 5.5\n", held)] {
        let text = format!(
            "[filament]\nshape = \"periodic\"\nlength = {TAU}\nvertices = 48\n{period}\
             perturbation = [{{ mode = 1, amplitude = 0.05 }}]\n\
             [material]\nzeta = 2.0\n\
             [time]\ndt = 0.01\nduration = 2\noutput_interval = 0.1\n\
             [output]\ncheckpoint_every = 3\nplots = false\n{control}"
        );
        let scenario = Scenario::parse(&text, &[]).unwrap();
        let base = std::env::temp_dir().join(format!(
            "oddrod-periodic-{}-{}",
            std::process::id(),
            period.len()
        ));
        let _ = std::fs::remove_dir_all(&base);
        let (clean, stopped) = (base.join("clean"), base.join("stopped"));
        for (dir, stop) in [(&clean, u64::MAX), (&stopped, 77)] {
            std::fs::create_dir_all(dir).unwrap();
            let mut sim = Simulation::new(scenario.clone()).unwrap();
            let mut files = RunFiles::create(dir, &sim).unwrap();
            let status = sim.run_until(&mut files, common::stop_after(stop));
            files.finish(&sim, &status).unwrap();
        }
        let checkpoint = Checkpoint::read(&stopped).unwrap();
        let mut sim = Simulation::restore(checkpoint.simulation).unwrap();
        let mut files = RunFiles::reopen(&stopped, &sim, checkpoint.outputs).unwrap();
        let status = sim.run(&mut files, |_| {});
        assert_eq!(status, RunStatus::Completed);
        let summary = files.finish(&sim, &status).unwrap();
        common::assert_same_outputs(&clean, &stopped);
        // A periodic filament conserves momentum (reported), not angular momentum.
        assert!(
            summary.momentum_drift.unwrap() < 1e-12,
            "{:?}",
            summary.momentum_drift
        );
        assert_eq!(summary.angular_momentum_drift, None);
        assert_eq!(
            summary.conservation.as_deref(),
            Some("not conserved: angular momentum, by periodicity (momentum is)")
        );
        let text = std::fs::read_to_string(clean.join("series.csv")).unwrap();
        let header = text.lines().next().unwrap();
        assert!(header.ends_with(",period,tension,re_q1,im_q1,re_q2,im_q2,re_q3,im_q3,re_q4,im_q4,re_q5,im_q5,re_q6,im_q6,re_q7,im_q7,re_q8,im_q8"), "{header}");
        let series = Series::from_csv(&text).unwrap();
        let (p, tension) = (
            series.column("period").unwrap(),
            series.column("tension").unwrap(),
        );
        let last = tension.len() - 1;
        println!(
            "{period:?}: P {} → {}, tension {} → {}",
            p[0], p[last], tension[0], tension[last]
        );
        if period.is_empty() {
            // The applied tension, ramped.
            assert_eq!((tension[0], tension[last]), (-0.5, -1.5));
            assert_eq!(sim.model.parameter("tension"), Some(-1.5));
        } else {
            // Held: the force holding it, known once a step is taken.
            assert!(p.iter().all(|&x| x == 5.5));
            assert!(tension[0].is_nan() && tension[1..].iter().all(|t| t.is_finite()));
        }
        let _ = std::fs::remove_dir_all(&base);
    }
}

/// `tension` sweeps on the command line, and each point's period follows it (further
/// compression, a smaller period beyond Euler's load); so does a held period, each
/// point's tension following it.
#[test]
fn a_sweep_over_the_applied_tension_runs() {
    let base = std::env::temp_dir().join(format!("oddrod-tension-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("s.toml");
    std::fs::write(
        &file,
        format!(
            "[filament]\nshape = \"periodic\"\nlength = {TAU}\nvertices = 32\n\
             perturbation = [{{ mode = 1, amplitude = 0.3 }}]\n\
             [material]\ndensity = 0\n[environment]\nfriction = 1\n\
             [time]\ndt = 0.2\nduration = 200\noutput_interval = 10\n\
             [output]\nplots = false\nframes = false\n"
        ),
    )
    .unwrap();
    // Sweeps `param` into `dir`; the last row's `column` at each point.
    let sweep = |param: &str, dir: &str, column: &str| -> Vec<f64> {
        let out = base.join(dir);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_oddrod"))
            .args(["sweep", file.to_str().unwrap(), "--param", param])
            .args(["--out", out.to_str().unwrap(), "--quiet"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        assert_eq!(table.lines().count(), 3, "{table}");
        table
            .lines()
            .skip(1)
            .map(|line| {
                let index: usize = line.split(',').next().unwrap().parse().unwrap();
                let dir = out.join(format!("point-{index:05}"));
                let text = std::fs::read_to_string(dir.join("series.csv")).unwrap();
                let series = oddrod::output::Series::from_csv(&text).unwrap();
                *series.column(column).unwrap().last().unwrap()
            })
            .collect()
    };
    let periods = sweep("tension=-1.5:-1.2:2", "free", "period");
    println!("periods {periods:?}");
    let (p15, p12) = (elastica_period(TAU, 1.5), elastica_period(TAU, 1.2));
    assert!(
        (periods[0] - p15).abs() < 0.05 && (periods[1] - p12).abs() < 0.05,
        "{periods:?}"
    );
    // And the other way round: held at those periods, the filament takes those tensions
    // (a force–displacement curve).
    let tensions = sweep(&format!("period={p15}:{p12}:2"), "held", "tension");
    println!("tensions {tensions:?}");
    assert!(
        (tensions[0] + 1.5).abs() < 0.02 && (tensions[1] + 1.2).abs() < 0.02,
        "{tensions:?}"
    );
    let _ = std::fs::remove_dir_all(&base);
}

/// Bad input names the key.
#[test]
fn bad_periodic_input_is_refused_naming_the_key() {
    let periodic = format!("[filament]\nshape = \"periodic\"\nlength = {TAU}\nvertices = 32\n");
    let time = "[time]\ndt = 0.01\nduration = 1\noutput_interval = 0.1\n";
    let cases = [
        (
            "[filament]\nshape = \"ring\"\nradius = 1\nvertices = 32\n[environment]\ntension = 1\n"
                .to_string(),
            "environment.tension is for a periodic filament",
        ),
        (
            "[filament]\nshape = \"line\"\nlength = 1\nvertices = 32\n[environment]\ntension = 1\n"
                .to_string(),
            "environment.tension is for a periodic filament",
        ),
        (
            format!("{periodic}[environment]\ntension = nan\n"),
            "environment.tension must be a finite number",
        ),
        (
            format!("{periodic}perturbation = [{{ mode = 17, amplitude = 0.01 }}]\n"),
            "filament.perturbation[0].mode = 17 is above 16",
        ),
        (
            format!("{periodic}perturbation = [{{ mode = 1, amplitude = 5 }}]\n"),
            "filament.perturbation: the waves are too large",
        ),
        (
            format!("{periodic}[boundary]\nstart = {{ condition = \"pinned\" }}\n"),
            "boundary.start: a periodic filament has no ends",
        ),
        (
            format!(
                "{periodic}[environment]\ncontact = {{ thickness = 0.05 }}\n\
                 [[obstacle]]\nshape = \"wall\"\npoint = [-1, 0]\nnormal = [1, 0.2]\n"
            ),
            "obstacle[0].normal: a wall beside a periodic filament runs along it",
        ),
        (
            format!("{periodic}[environment]\npressure = {{ chi = 1, target_area = 1 }}\n"),
            "environment.pressure needs a ring",
        ),
        (
            format!("{periodic}period_mass = 0\n"),
            "filament.period_mass must be > 0",
        ),
        (
            format!("{periodic}period_mass = 1\n[material]\ndensity = 0\n"),
            "filament.period_mass is for an inertial filament",
        ),
        (
            "[filament]\nshape = \"line\"\nlength = 1\nvertices = 32\nperiod_mass = 1\n"
                .to_string(),
            "filament.period_mass is for a periodic filament",
        ),
        (
            "[filament]\nshape = \"periodic\"\nradius = 1\nvertices = 32\n".to_string(),
            "filament.length is required for a periodic filament",
        ),
        (
            "[filament]\nshape = \"ring\"\nradius = 1\nvertices = 32\n\
             [[protocol]]\nat = 0\nset = { tension = 1 }\n"
                .to_string(),
            "protocol[0].tension needs a periodic filament",
        ),
        (
            "[filament]\nshape = \"ring\"\nradius = 1\nvertices = 32\nperiod = 1\n".to_string(),
            "filament.period is for a periodic filament",
        ),
        (
            format!("{periodic}period = 7\nperturbation = [{{ mode = 1, amplitude = 0.1 }}]\n"),
            "filament.period = 7: a filament of length 6.28",
        ),
        (
            format!("{periodic}period = 5\n"),
            "filament.period = 5: a filament of length",
        ),
        (
            format!("{periodic}period = 0\n"),
            "filament.period must be > 0",
        ),
        (
            format!(
                "{periodic}period = 5\nperturbation = [{{ mode = 1, amplitude = 0.1 }}]\n\
                 [environment]\ntension = -1\n"
            ),
            "environment.tension: a held period (filament.period) takes whatever tension",
        ),
        (
            format!(
                "{periodic}period = 5\nperturbation = [{{ mode = 1, amplitude = 0.1 }}]\nperiod_mass = 1\n"
            ),
            "filament.period_mass: a held period (filament.period) does not move",
        ),
        (
            format!(
                "{periodic}period = 5\nperturbation = [{{ mode = 1, amplitude = 0.1 }}]\n\
                 [[protocol]]\nat = 0\nset = {{ tension = 1 }}\n"
            ),
            "protocol[0].tension needs a periodic filament whose period is free",
        ),
    ];
    for (text, expected) in cases {
        let text = format!("{text}{time}");
        let error = Scenario::parse(&text, &[]).expect_err(&text).to_string();
        assert!(error.contains(expected), "{error}\n  expected: {expected}");
    }
}

/// A channel: walls along the filament at `y = ±a` keep the compressed, travelling
/// buckle inside, every vertex at every step (checked here from the positions), where
/// without them it rises to twice `a`; inside it the pressed wave still travels one way,
/// steadily, with a steady period.
#[test]
fn walls_along_a_periodic_filament_confine_its_travelling_buckle() {
    let a = 0.5;
    let channel = format!(
        "contact = {{ thickness = 0.05 }}\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [0, {}]\nnormal = [0, 1]\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [0, {a}]\nnormal = [0, -1]\n",
        -a
    );
    // (highest |y| over the run; the mode's angular frequency over the second third and
    // the last; the period at both ends of the last third)
    let run = |walls: &str| {
        let body = format!(
            "[material]\ndensity = 0\nzeta = 1\n[environment]\ntension = -1.5\nfriction = 1\n{walls}"
        );
        let s = scenario(64, 1, 0.3, &body, 0.02, 30.0);
        let mut model = build(&s).unwrap();
        let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
        let n = model.rod.polyline().vertices;
        let (mut highest, mut phase, mut last) = (0.0f64, 0.0, mode(&model, 1));
        let mut marks = Vec::new();
        for step in 1..=1500 {
            integrator.step(&mut model, 0.02).unwrap();
            let x = &model.rod.positions[..n];
            highest = x.iter().fold(highest, |m, p| m.max(p.y.abs()));
            let now = mode(&model, 1);
            phase += (now / last).arg();
            last = now;
            if step % 500 == 0 {
                marks.push((model.rod.time, phase, period(&model)));
            }
        }
        let omega = |i: usize| -(marks[i].1 - marks[i - 1].1) / (marks[i].0 - marks[i - 1].0);
        (highest, [omega(1), omega(2)], [marks[1].2, marks[2].2])
    };
    let (free, ..) = run("");
    let (confined, omega, periods) = run(&channel);
    println!(
        "highest |y|: {free:.4} free, {confined:.4} in the channel |y| < {a}; there ω/ζ = \
         {omega:.5?}, P = {periods:.5?}"
    );
    assert!(
        free > 2.0 * a,
        "the free buckle does not reach the walls: {free}"
    );
    assert!(confined < a, "a vertex reached a wall: {confined}");
    assert!(omega[1] > 0.1, "not travelling towards +s: {omega:?}");
    assert!(
        (omega[0] / omega[1] - 1.0).abs() < 1e-2,
        "not steady: {omega:?}"
    );
    assert!(
        (periods[0] / periods[1] - 1.0).abs() < 1e-3,
        "not steady: {periods:?}"
    );
}

/// The same physical state with its seam `j` vertices further along: vertex `i` becomes
/// vertex `i + j`, seen a period back where that passes the seam (`x_{i+j−N} + W`, its
/// velocity plus the period's). `field` holds the vertices and then the period's entry.
fn reseamed(field: &[oddrod::Vec2], j: usize) -> Vec<oddrod::Vec2> {
    let n = field.len() - 1;
    let w = field[n];
    let mut moved: Vec<_> = (0..n)
        .map(|i| {
            if i + j < n {
                field[i + j]
            } else {
                field[i + j - n] + w
            }
        })
        .collect();
    moved.push(w);
    moved
}

/// Under strain control (a held period, `filament.period`) the filament's motion does not
/// depend on where its seam is: the same state, seamed `j` vertices along, evolves into
/// the same states, to round-off. Under stress control it does while the period moves:
/// the drag and the inertia are those of the vertices of one window, and an infinite
/// filament's images move at `v + nẆ` — the caveat docs/periodic.md states.
#[test]
fn a_held_period_makes_the_motion_independent_of_the_seam() {
    let j = 21;
    // (the largest distance between the two runs' vertices; their periods)
    let difference = |control: &str, density: f64| {
        let body = format!(
            "{control}[material]\ndensity = {density}\nzeta = 1\n[environment]\nfriction = 1\n{}",
            if control.is_empty() {
                "tension = -1.2\n"
            } else {
                ""
            }
        );
        let s = scenario(64, 1, 0.3, &body, 0.02, 20.0);
        let mut a = build(&s).unwrap();
        let mut b = build(&s).unwrap();
        b.rod.positions = reseamed(&b.rod.positions, j);
        b.rod.velocities = reseamed(&b.rod.velocities, j);
        for model in [&mut a, &mut b] {
            let mut integrator = Integrator::new(model, IntegratorParams::default()).unwrap();
            for _ in 0..1000 {
                integrator.step(model, 0.02).unwrap();
            }
        }
        let moved = reseamed(&a.rod.positions, j);
        let n = a.rod.polyline().vertices;
        let largest = (0..n)
            .map(|i| (moved[i] - b.rod.positions[i]).norm())
            .fold(0.0, f64::max);
        (largest, period(&a), period(&b))
    };
    for density in [0.0, 1.0] {
        let (held, p, _) = difference("period = 4.2343\n", density);
        let (free, pa, pb) = difference("", density);
        println!(
            "ρ = {density}: held period {p}: the runs differ by {held:.1e}; free period: by \
             {free:.2} (P = {pa:.6} and {pb:.6})"
        );
        assert!(
            held < 1e-10,
            "a held period's motion depends on the seam: {held:e}"
        );
        // The stress-controlled period's dependence on the seam, as docs/periodic.md
        // reports it (a change to the model that removed it would update both).
        assert!((pa / pb - 1.0).abs() > 1e-3, "P = {pa}, {pb}");
    }
}

/// A held period at the one a compression settles to (free under that tension) holds the
/// same buckled equilibrium, by that tension: strain and stress control agree.
#[test]
fn a_held_period_holds_the_equilibrium_of_the_tension_that_gives_it() {
    let settle = |control: &str, environment: &str| {
        let body = format!(
            "{control}[material]\ndensity = 0\nviscosity = 1\n[environment]\nfriction = 1\n{environment}"
        );
        let s = scenario(64, 1, 0.5, &body, 0.2, 600.0);
        let mut model = build(&s).unwrap();
        let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
        for _ in 0..3000 {
            integrator.step(&mut model, 0.2).unwrap();
        }
        (
            period(&model),
            mode(&model, 1).norm(),
            integrator.held_period_tension(),
        )
    };
    let (p, free, none) = settle("", "tension = -1.2\n");
    assert_eq!(none, None);
    let (held_p, held, tension) = settle(&format!("period = {p}\n"), "");
    let tension = tension.expect("held");
    println!("P = {p:.12}: |ŷ₁| = {free:.12} free, {held:.12} held, by a tension {tension:.12}");
    assert_eq!(held_p, p);
    assert!((held / free - 1.0).abs() < 1e-9, "{held} vs {free}");
    assert!(
        (tension + 1.2).abs() < 1e-9,
        "the held period's tension {tension}"
    );
}

/// The inertial nonreciprocal filament with a held period and no friction is the Euler
/// elastica of that period advected at `c = ζ/η` — the overdamped solution, which inertia
/// does not change but for the tension: material flowing at `c` along a steady curve
/// needs `ρc²` more tension along it (as a string does), so the force holding the period,
/// the x-force across the seam, is `Λ_s + ρc² cos θ` with `θ` the seam edge's angle
/// (over the step) and `Λ_s` the static elastica's.
#[test]
fn the_inertial_filament_with_a_held_period_is_the_advected_elastica() {
    let period_held = "period = 4.2343\n";
    // The static elastica of that period and the tension holding it.
    let body = format!("{period_held}[material]\ndensity = 0\n[environment]\nfriction = 1\n");
    let s = scenario(64, 1, 0.3, &body, 0.2, 600.0);
    let mut model = build(&s).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    for _ in 0..3000 {
        integrator.step(&mut model, 0.2).unwrap();
    }
    let (still, static_tension) = (
        mode(&model, 1).norm(),
        integrator.held_period_tension().unwrap(),
    );
    // The travelling one.
    let body = format!("{period_held}[material]\ndensity = 1\nzeta = 1\n");
    let s = scenario(64, 1, 0.3, &body, 0.01, 60.0);
    let mut model = build(&s).unwrap();
    let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
    let n = model.rod.polyline().vertices;
    let seam_cos = |x: &[oddrod::Vec2]| {
        let e = x[0] + x[n] - x[n - 1];
        e.x / e.norm()
    };
    let (mut phase, mut last) = (0.0, mode(&model, 1));
    let mut samples = Vec::new();
    for step in 1..=6000 {
        let before = seam_cos(&model.rod.positions);
        integrator.step(&mut model, 0.01).unwrap();
        let now = mode(&model, 1);
        if step > 3000 {
            phase += (now / last).arg();
            let cos = 0.5 * (before + seam_cos(&model.rod.positions));
            let tension = integrator.held_period_tension().unwrap();
            samples.push((now.norm(), cos, tension));
        }
        last = now;
    }
    // ŷ₁ ∝ e^{−i c q t}, q = 2π/L = 1.
    let c = -phase / (samples.len() as f64 * 0.01);
    let (amplitude, tension) = samples.iter().fold(
        ((f64::INFINITY, 0.0f64), (f64::INFINITY, f64::NEG_INFINITY)),
        |((alo, ahi), (tlo, thi)), s| ((alo.min(s.0), ahi.max(s.0)), (tlo.min(s.2), thi.max(s.2))),
    );
    let off = samples
        .iter()
        .map(|(_, cos, t)| (t - c * c * cos - static_tension).abs())
        .fold(0.0, f64::max);
    println!(
        "c = {c:.5} (ζ/η = 1); |ŷ₁| in [{:.7}, {:.7}], static {still:.7}; tension in \
         [{:.4}, {:.4}], from Λ_s + ρc² cos θ = {static_tension:.5} + … by {off:.1e} at most",
        amplitude.0, amplitude.1, tension.0, tension.1
    );
    assert!((c - 1.0).abs() < 3e-3, "speed {c}");
    assert!((amplitude.0 / still - 1.0).abs() < 1e-4 && (amplitude.1 / still - 1.0).abs() < 1e-4);
    assert!(
        tension.1 - tension.0 > 0.5 * c * c,
        "the tension should swing by ρc²(1 − cos θ_max)"
    );
    assert!(off < 1e-2 * c * c, "tension off Λ_s + ρc² cos θ by {off}");
}

/// A run whose free period moves far while drag or inertia act on the vertices warns
/// (how it moved depends on the seam); held, or barely moving, or overdamped without
/// friction, it does not.
#[test]
fn a_free_period_moving_under_drag_is_warned_about() {
    use oddrod::output::Recorder;
    use oddrod::output::warnings::warnings;
    use oddrod::scenario::{RunStatus, Simulation};
    let warned = |filament: &str, material: &str, environment: &str, amplitude: f64| {
        let text = format!(
            "[filament]\nshape = \"periodic\"\nlength = {TAU}\nvertices = 32\n{filament}\
             perturbation = [{{ mode = 1, amplitude = {amplitude} }}]\n\
             [material]\ndensity = 0\n{material}[environment]\n{environment}\
             [time]\ndt = 0.05\nduration = 20\noutput_interval = 1\n"
        );
        let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
        let mut recorder = Recorder::new(false);
        assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
        warnings(&sim, &recorder.series, None)
            .iter()
            .any(|w| w.starts_with("the free period moved by"))
    };
    let friction = "friction = 1\ntension = -1.5\n";
    assert!(
        warned("", "", friction, 0.3),
        "a buckling free period with friction"
    );
    assert!(!warned("period = 5\n", "", "friction = 1\n", 0.3), "held");
    assert!(!warned("", "", friction, 1e-4), "small modes");
    assert!(
        !warned("", "zeta = 1\n", "tension = -1.5\n", 0.3),
        "no drag, no inertia"
    );
}
