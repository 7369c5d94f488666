//! The spectrum of the discrete model about a ring.
//!
//! 1. The symmetry-reduced computation (`ring_spectrum`, one 2×2 problem per Fourier
//!    mode) equals a brute-force dense eigen-decomposition of the full linearised,
//!    constrained equations, pressure and base tension included.
//! 2. The discrete rates of modes 2–4 converge to the continuum ring dispersion at
//!    second order in Δs (the table for N = 32 … 256 is printed and in the README).
//! 3. The simulator's measured growth of a small perturbation is the discrete rate, to
//!    the time-discretisation error.

mod common;

use common::*;
use faer::Mat;
use num_complex::Complex64;
use oddrod::forces::{JacobianBlocks, JacobianScale};
use oddrod::linear::{Parameters, ring_roots, ring_spectrum};
use oddrod::model::Model;

fn ring(n: usize, zeta: f64, beta: f64, extra: &str) -> Model {
    model_from(&format!(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = {n}\n[material]\nzeta = {zeta}\n\
         [environment]\nfriction = {beta}\n{extra}[time]\ndt = 1e-3\nduration = 1\noutput_interval = 1\n"
    ))
}

/// All 2N rates of the full linearised system, by dense linear algebra.
fn dense_rates(model: &Model) -> Vec<Complex64> {
    let rod = &model.rod;
    let n = rod.positions.len();
    let geometry = model.geometry();
    // (At rest, at t = 0: the model is fresh.)
    let state = model.state(&geometry);
    let dense = |scale: JacobianScale| {
        let mut m = Mat::<f64>::zeros(2 * n, 2 * n);
        for f in &model.forces {
            let mut blocks = JacobianBlocks::new(rod.polyline());
            f.add_jacobian(&state, scale, &mut blocks);
            for (a, b, block) in blocks.iter() {
                for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    m[(2 * a + r, 2 * b + c)] += block[(r, c)];
                }
            }
        }
        m
    };
    let mut k = dense(JacobianScale {
        position: 1.0,
        velocity: 0.0,
    });
    let d = dense(JacobianScale {
        position: 0.0,
        velocity: 1.0,
    });
    // The pressure's rank-one term, which its banded Jacobian leaves out.
    for f in &model.forces {
        if f.name() == "pressure" {
            let a = oddrod::ddg::area(&rod.positions);
            let mut g = vec![oddrod::Vec2::zeros(); n];
            oddrod::ddg::area_gradient(&rod.positions, &mut g);
            let upp = 10.0 / (a * a);
            for r in 0..2 * n {
                for c in 0..2 * n {
                    k[(r, c)] -= upp * g[r / 2][r % 2] * g[c / 2][c % 2];
                }
            }
        }
    }
    // Constraints G (N × 2N) and the base tension from F + Gᵀλ₀ = 0 (least squares).
    let constraints = oddrod::constraints::EdgeLengths::new(&rod.rest, &[]);
    let mut gt = Mat::<f64>::zeros(2 * n, n);
    for j in 0..n {
        let (a, b) = constraints.vertices(j);
        let e = constraints.gradient(j, &rod.positions);
        for dd in 0..2 {
            gt[(2 * b + dd, j)] += e[dd];
            gt[(2 * a + dd, j)] -= e[dd];
        }
    }
    let mut force = vec![oddrod::Vec2::zeros(); n];
    for f in &model.forces {
        f.add_force(&state, &mut force);
    }
    // Uniform by symmetry: minimise |F + λ₀ w|² with w = Gᵀ 1.
    let lambda0: f64 = {
        let w: Vec<f64> = (0..2 * n)
            .map(|r| (0..n).map(|j| gt[(r, j)]).sum())
            .collect();
        let wf: f64 = w
            .iter()
            .enumerate()
            .map(|(r, wr)| wr * force[r / 2][r % 2])
            .sum();
        -wf / w.iter().map(|x| x * x).sum::<f64>()
    };
    for j in 0..n {
        let (a, b) = constraints.vertices(j);
        let c = lambda0 / constraints.rest_length(j);
        for dd in 0..2 {
            k[(2 * a + dd, 2 * a + dd)] += c;
            k[(2 * b + dd, 2 * b + dd)] += c;
            k[(2 * a + dd, 2 * b + dd)] -= c;
            k[(2 * b + dd, 2 * a + dd)] -= c;
        }
    }
    let q = gt.qr().compute_Q();
    let z = q.subcols(n, n).to_owned();
    let mass = rod.density * rod.rest.voronoi[0];
    let kr = z.transpose() * &k * &z;
    let dr = z.transpose() * &d * &z;
    let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = kr[(i, j)] / mass;
            a[(n + i, n + j)] = dr[(i, j)] / mass;
        }
    }
    a.eigenvalues()
        .unwrap()
        .into_iter()
        .map(|c| Complex64::new(c.re, c.im))
        .collect()
}

#[test]
fn symmetry_reduced_spectrum_equals_the_dense_one() {
    for extra in ["", "pressure = { chi = 10.0, target_area = 2.5 }\n"] {
        let model = ring(12, 1.3, 0.7, extra);
        let dense = dense_rates(&model);
        let reduced: Vec<Complex64> = ring_spectrum(&model, 0..12)
            .unwrap()
            .into_iter()
            .flat_map(|(_, r)| r)
            .collect();
        assert_eq!(reduced.len(), dense.len());
        let scale = dense.iter().fold(1.0f64, |m, l| m.max(l.norm()));
        for l in &reduced {
            let nearest = dense
                .iter()
                .map(|d| (d - l).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-8 * scale,
                "{extra}: reduced rate {l} has no dense partner ({nearest:e})"
            );
        }
    }
}

#[test]
fn discrete_rates_converge_to_the_dispersion_at_second_order() {
    let (zeta, beta) = (2.0, 1.0);
    let p = Parameters {
        zeta,
        friction: beta,
        ..Default::default()
    };
    println!("| m | N = 32 | N = 64 | N = 128 | N = 256 | order |");
    println!("|---|---|---|---|---|---|");
    for m in 2..=4 {
        let exact = ring_roots(&p, 1.0, m)[0];
        let errors: Vec<f64> = [32, 64, 128, 256]
            .iter()
            .map(|&n| {
                let discrete = ring_spectrum(&ring(n, zeta, beta, ""), [m]).unwrap()[0].1[0];
                (discrete - exact).norm() / exact.norm()
            })
            .collect();
        let order = (errors[2] / errors[3]).log2();
        println!(
            "| {m} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {order:.2} |",
            errors[0], errors[1], errors[2], errors[3]
        );
        for w in errors.windows(2) {
            let o = (w[0] / w[1]).log2();
            assert!((1.9..2.1).contains(&o), "m = {m}: order {o:.3}");
        }
    }
}

#[test]
fn simulated_growth_is_the_discrete_rate() {
    let (n, m) = (48, 2);
    let mut model = model_from(&format!(
        "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = {n}\nperturbation = [{{ mode = {m}, amplitude = 1e-7 }}]\n\
         [material]\nzeta = 2.0\n[time]\ndt = 1e-3\nduration = 1\noutput_interval = 1\n"
    ));
    let predicted = ring_spectrum(&ring(n, 2.0, 0.0, ""), [m]).unwrap()[0].1[0];
    let mut integrator = integrator_for(&model);
    let coefficient = |model: &Model| {
        let rod = &model.rod;
        oddrod::output::ring_modes(&rod.positions, &rod.rest.voronoi, rod.rest.length())
            .coefficients[0]
    };
    for _ in 0..3000 {
        integrator.step(&mut model, 1e-3).unwrap();
    }
    let before = coefficient(&model);
    for _ in 0..100 {
        integrator.step(&mut model, 1e-3).unwrap();
    }
    let measured = (coefficient(&model) / before).ln() / 0.1;
    println!("N = {n}, m = {m}: measured {measured:.6}, discrete spectrum {predicted:.6}");
    assert!((measured - predicted).norm() < 1e-4 * predicted.norm());
}
