//! Open filaments converge at second order in Δs, ends included.
//!
//! Each case is solved at 16, 32, 64, 128 and 256 edges and compared with an answer
//! computed independently of the discretisation; the order is the least-squares slope of
//! log(error) against log(Δs):
//!
//! * a cantilever (clamped at s = 0, overdamped, relaxed to rest) under a dead end force,
//!   at small and at large deflection, and under its own weight, against the elastica
//!   integrated by shooting (RK4, 4000 steps);
//! * a cantilever under an end torque: an arc of curvature τ/A, which the discrete
//!   filament bends into exactly — the same curvature at every hinge, the clamp's
//!   included, its vertices on one circle tangent to the clamp — with the tip converging
//!   to the continuum arc's;
//! * the Euler loads of pinned–pinned (π²A/L²) and clamped–clamped (4π²A/L²) columns,
//!   from the discrete model's own transverse stiffness (its forces' Jacobians)
//!   and the compressive tension's geometric stiffness;
//! * a free filament (overdamped, no friction), whose hinge moments vanish, so that its
//!   curvature obeys `η κ̇ = −A κ − ζ ∂ₛκ` exactly: a curvature bump decays and travels
//!   at ζ/η out through one end and then the other (ζ of either sign), against
//!   `κ(s, t) = e^{−At/η} κ₀(s − ζt/η)`.

mod common;

use common::dense_jacobian;
use oddrod::Vec2;
use oddrod::constraints::Support;
use oddrod::forces::JacobianScale;
use oddrod::output::Recorder;
use oddrod::rod::Rod;
use oddrod::scenario::{RunStatus, Scenario, Simulation, build};

/// Edge counts of every convergence study.
const EDGES: [usize; 5] = [16, 32, 64, 128, 256];

/// The least-squares slope of `log error` against `log Δs`, and the pairwise orders.
fn orders(errors: &[f64]) -> (f64, Vec<f64>) {
    let points: Vec<(f64, f64)> = EDGES
        .iter()
        .zip(errors)
        .map(|(&n, &e)| ((1.0 / n as f64).ln(), e.ln()))
        .collect();
    let m = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / m, sy / m);
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    let pairwise = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    (sxy / sxx, pairwise)
}

/// Prints the error table of a study and asserts its order.
fn assert_second_order(case: &str, errors: &[f64]) {
    let (slope, pairwise) = orders(errors);
    println!("{case}:");
    for (n, e) in EDGES.iter().zip(errors) {
        println!("  {n:4} edges: error {e:.3e}");
    }
    println!("  pairwise orders {pairwise:.2?}, fitted order {slope:.3}");
    assert!(slope >= 1.9, "{case}: order {slope:.3} < 1.9 ({errors:?})");
}

/// A relaxed overdamped cantilever of unit length and rigidity, `edges` edges, clamped at
/// the origin along +x, with the given `[boundary] end` table and environment.
fn relaxed_cantilever(edges: usize, end: &str, environment: &str) -> Simulation {
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = {}\n\
         [material]\ndensity = 0.0\n\
         [environment]\n{environment}\n\
         [boundary]\nstart = {{ condition = \"clamped\" }}\nend = {end}\n\
         [time]\ndt = 0.25\nduration = 40.0\noutput_interval = 40.0\n\
         [output]\nframes = false\n",
        edges + 1
    );
    let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    sim
}

fn tip(sim: &Simulation) -> Vec2 {
    *sim.model.rod.positions.last().unwrap()
}

/// The elastica of a unit cantilever (A = 1, clamped at the origin along +x): tangent
/// angle θ, moment m = θ′, with `m′ = moment_slope(s, θ)` and m(1) = 0, by shooting on
/// m(0). Returns the tip.
fn elastica_tip(moment_slope: impl Fn(f64, f64) -> f64) -> Vec2 {
    const STEPS: usize = 4000;
    let integrate = |m0: f64| {
        let h = 1.0 / STEPS as f64;
        let rhs = |s: f64, y: [f64; 4]| [y[1], moment_slope(s, y[0]), y[0].cos(), y[0].sin()];
        let mut y = [0.0, m0, 0.0, 0.0];
        for k in 0..STEPS {
            let s = k as f64 * h;
            let k1 = rhs(s, y);
            let k2 = rhs(s + h / 2.0, std::array::from_fn(|j| y[j] + h / 2.0 * k1[j]));
            let k3 = rhs(s + h / 2.0, std::array::from_fn(|j| y[j] + h / 2.0 * k2[j]));
            let k4 = rhs(s + h, std::array::from_fn(|j| y[j] + h * k3[j]));
            y = std::array::from_fn(|j| {
                y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            });
        }
        y
    };
    // Secant iterations on m(1) = 0.
    let (mut a, mut b) = (0.0, 0.1);
    let (mut fa, mut fb) = (integrate(a)[1], integrate(b)[1]);
    for _ in 0..60 {
        if fb == fa || fb.abs() < 1e-15 {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = c;
        fb = integrate(b)[1];
    }
    assert!(
        fb.abs() < 1e-12,
        "elastica shooting did not converge: m(1) = {fb:e}"
    );
    let y = integrate(b);
    Vec2::new(y[2], y[3])
}

/// Tip error, relative to the tip's deflection, of cantilevers under an end force
/// `(0, force)` against the elastica (m′ = −F cos θ).
fn end_force_errors(force: f64) -> Vec<f64> {
    let exact = elastica_tip(|_, theta| -force * theta.cos());
    EDGES
        .iter()
        .map(|&n| {
            let sim = relaxed_cantilever(n, &format!("{{ force = [0.0, {force}] }}"), "");
            (tip(&sim) - exact).norm() / exact.y.abs()
        })
        .collect()
}

#[test]
fn cantilever_under_a_small_end_force() {
    // F L²/A = 0.01: the small-deflection tip F L³/(3A) to 1e-5.
    let errors = end_force_errors(0.01);
    assert_second_order("cantilever, end force F L²/A = 0.01", &errors);
}

#[test]
fn cantilever_under_a_large_end_force() {
    // F L²/A = 3: the tip turns by about 62°.
    let errors = end_force_errors(3.0);
    assert_second_order("cantilever, end force F L²/A = 3", &errors);
}

#[test]
fn cantilever_under_its_own_weight() {
    // w L³/A = 0.01 downwards: the small-deflection tip w L⁴/(8A).
    let w = 0.01;
    let exact = elastica_tip(|s, theta| w * (1.0 - s) * theta.cos());
    println!(
        "self-weight: elastica tip deflection {:.6e}, w L⁴/(8A) = {:.6e}",
        -exact.y,
        w / 8.0
    );
    let errors: Vec<f64> = EDGES
        .iter()
        .map(|&n| {
            let sim = relaxed_cantilever(n, "{}", &format!("field = [0.0, {}]", -w));
            (tip(&sim) - exact).norm() / exact.y.abs()
        })
        .collect();
    assert_second_order("cantilever, self-weight w L³/A = 0.01", &errors);
}

#[test]
fn cantilever_under_an_end_torque_is_an_arc() {
    let tau: f64 = 0.5;
    // The continuum: an arc of curvature τ/A (counter-clockwise), radius R = A/τ.
    let r = 1.0 / tau;
    let exact = Vec2::new(r * (1.0 / r).sin(), r * (1.0 - (1.0 / r).cos()));
    let mut worst: f64 = 0.0;
    let errors: Vec<f64> = EDGES
        .iter()
        .map(|&n| {
            let sim = relaxed_cantilever(n, &format!("{{ torque = {tau} }}"), "");
            let rod = &sim.model.rod;
            // Discretely the moment τ at every hinge, the clamp's included, turns each
            // by φ = τ ℓ̄ / A: the vertices lie on the circle through the clamp, tangent
            // to it, on which chords of length ℓ turn by τ ℓ / A.
            let h = 1.0 / n as f64;
            let radius = h / (2.0 * (tau * h / 2.0).sin());
            let centre = Vec2::new(0.0, radius);
            let off = rod
                .positions
                .iter()
                .map(|p| ((p - centre).norm() - radius).abs())
                .fold(0.0, f64::max);
            let bent = rod.curvatures()[..n]
                .iter()
                .map(|k| (k + tau).abs())
                .fold(0.0, f64::max);
            println!(
                "end torque, {n:4} edges: |κ + τ/A| ≤ {bent:.1e} at every hinge, vertices off \
                 their circle by ≤ {off:.1e}"
            );
            worst = worst.max(off).max(bent);
            (tip(&sim) - exact).norm() / exact.norm()
        })
        .collect();
    assert!(worst < 1e-9, "not a uniform arc: {worst:e}");
    assert_second_order("cantilever, end torque τL/A = 0.5: tip", &errors);
}

/// The compressive end load at which a straight unit column of `edges` edges with the
/// given ends first buckles: the smallest P with `K − P B` singular, where K is the
/// model's transverse stiffness (its forces' analytic Jacobians, all of them) and
/// B the geometric stiffness of the tension −P in every edge, over the transverse
/// displacements its supports leave free.
fn euler_load(edges: usize, start: &str, end: &str) -> f64 {
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = {}\n[material]\ndensity = 0.0\n\
         [boundary]\nstart = {{ condition = \"{start}\" }}\nend = {{ condition = \"{end}\" }}\n\
         [time]\ndt = 0.1\nduration = 1.0\noutput_interval = 1.0\n",
        edges + 1
    );
    let model = build(&Scenario::parse(&text, &[]).unwrap()).unwrap();
    let free: Vec<usize> = (0..=edges)
        .filter(|&i| match model.supports[i] {
            Support::Free => true,
            Support::Fixed { .. } => false,
            Support::Across { normal } => normal.y.abs() < 0.5,
        })
        .collect();
    let mut k = nalgebra::DMatrix::<f64>::zeros(free.len(), free.len());
    let x = &model.rod.positions;
    for force in &model.forces {
        let jacobian = dense_jacobian(
            force.as_ref(),
            &model.rod.rest,
            x,
            &model.rod.velocities,
            JacobianScale {
                position: 1.0,
                velocity: 0.0,
            },
        );
        for (r, &i) in free.iter().enumerate() {
            for (c, &j) in free.iter().enumerate() {
                k[(r, c)] -= jacobian[2 * i + 1][2 * j + 1];
            }
        }
    }
    let k = (&k + k.transpose()) * 0.5;
    // B = Σ_edges (y_{a} − y_{b})² / ℓ over the free displacements (held ones are zero).
    let h = 1.0 / edges as f64;
    let index = |i: usize| free.iter().position(|&f| f == i);
    let mut b = nalgebra::DMatrix::<f64>::zeros(free.len(), free.len());
    for e in 0..edges {
        let (ia, ib) = (index(e), index(e + 1));
        for (p, sp) in [(ia, 1.0), (ib, -1.0)] {
            for (q, sq) in [(ia, 1.0), (ib, -1.0)] {
                if let (Some(p), Some(q)) = (p, q) {
                    b[(p, q)] += sp * sq / h;
                }
            }
        }
    }
    let l = b.cholesky().expect("B is positive definite").l();
    let l_inv = l.clone().try_inverse().unwrap();
    let c = &l_inv * k * l_inv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    c.symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn euler_loads_of_pinned_and_clamped_columns() {
    let pi2 = std::f64::consts::PI.powi(2);
    for (case, start, end, exact) in [
        ("pinned–pinned column", "pinned", "roller", pi2),
        ("clamped–clamped column", "clamped", "sliding", 4.0 * pi2),
    ] {
        let loads: Vec<f64> = EDGES.iter().map(|&n| euler_load(n, start, end)).collect();
        println!("{case}: discrete Euler loads {loads:.6?} (continuum {exact:.6})");
        let errors: Vec<f64> = loads.iter().map(|p| (p / exact - 1.0).abs()).collect();
        assert_second_order(&format!("{case}, Euler load"), &errors);
    }
}

/// The initial curvature bump of the free filament, `κ₀(s) = a exp(−((s − c)/w)²)` (the
/// paper's sign): its height `a`, centre `c` and width `w`. At the ends it is 1.5·10⁻⁵ of
/// its height.
const BUMP: (f64, f64, f64) = (2.0, 0.5, 0.15);

/// `κ₀(s)` (1/length).
fn bump(s: f64) -> f64 {
    let (a, centre, width) = BUMP;
    a * (-((s - centre) / width).powi(2)).exp()
}

/// `∫₀ˢ κ₀`.
fn bump_integral(s: f64) -> f64 {
    let (a, centre, width) = BUMP;
    let root_pi = std::f64::consts::PI.sqrt();
    a * width * root_pi / 2.0 * (libm::erf((s - centre) / width) - libm::erf(-centre / width))
}

/// Largest curvature error, relative to the bump's height, of a free filament of
/// `edges` edges carrying the bump at t = 0, near its ends (within 0.25 of either) at
/// the times `times`, with nonreciprocity `zeta` (A = η = 1, overdamped, no friction).
fn advection_error(edges: usize, zeta: f64, times: &[f64]) -> f64 {
    let h = 1.0 / edges as f64;
    let dt = 0.25 * h;
    let text = format!(
        "[filament]\nshape = \"line\"\nlength = 1.0\nvertices = {}\n\
         [material]\ndensity = 0.0\nzeta = {zeta}\n\
         [time]\ndt = {dt}\nduration = {}\noutput_interval = {}\n[output]\nframes = false\n",
        edges + 1,
        times.last().unwrap() + 1.0,
        times.last().unwrap() + 1.0
    );
    let scenario = Scenario::parse(&text, &[]).unwrap();
    let mut model = build(&scenario).unwrap();
    // Edge k along the tangent at its midpoint, θ = −∫κ₀ (κ = −dθ/ds): the vertex
    // curvatures are κ₀(s_i) to O(Δs²).
    let mut points = vec![Vec2::zeros()];
    for k in 0..edges {
        let theta = -bump_integral((k as f64 + 0.5) * h);
        let last = *points.last().unwrap();
        points.push(last + Vec2::new(theta.cos(), theta.sin()) * h);
    }
    model.rod = Rod::at_rest(model.rod.polyline(), points, 0.0);
    let mut sim = Simulation::with_model(scenario, model).unwrap();
    let mut worst: f64 = 0.0;
    let mut done = 0.0;
    for &t in times {
        let steps = ((t - done) / dt).round() as u64;
        let start = sim.steps_taken;
        let status = sim.run_until(&mut Recorder::new(false), |step| {
            if step >= start + steps {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        });
        assert!(matches!(status, RunStatus::Stopped(_)), "{status:?}");
        done = t;
        let time = sim.model.rod.time;
        let kappa = sim.model.rod.curvatures();
        // The hinges within 0.25 of either end.
        for (i, k) in kappa.iter().enumerate().take(edges).skip(1) {
            let s = i as f64 * h;
            if s > 0.25 && s < 0.75 {
                continue;
            }
            let exact = (-time).exp() * bump(s - zeta * time);
            worst = worst.max((k - exact).abs() / BUMP.0);
        }
    }
    worst
}

#[test]
fn free_ends_let_curvature_waves_out() {
    for zeta in [1.0, -1.0] {
        // The bump reaches the outflow end at t ≈ 0.4 and has left by t ≈ 0.7.
        let times = [0.3, 0.45, 0.6];
        let errors: Vec<f64> = EDGES
            .iter()
            .map(|&n| advection_error(n, zeta, &times))
            .collect();
        assert_second_order(
            &format!("free filament, ζ = {zeta}: curvature near the ends"),
            &errors,
        );
    }
}
