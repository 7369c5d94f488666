//! Analytic gradients and Hessians of the discrete geometry against central finite
//! differences, on random edge pairs and random polylines (proptest): turning angles,
//! curvature (with held end tangents too), end tangents, enclosed area.

mod common;

use common::*;
use oddrod::ddg::{self, CurveGeometry, Polyline};
use oddrod::rod::RestShape;
use oddrod::{Mat2, Vec2};
use proptest::prelude::*;

const EPS: f64 = 1e-6;

fn vec2() -> impl Strategy<Value = Vec2> {
    (0.2f64..2.0, -3.1f64..3.1).prop_map(|(r, t)| Vec2::new(r * t.cos(), r * t.sin()))
}

/// The turning angle of the triple `(x_{i-1}, x_i, x_{i+1})`.
fn phi(p: &[Vec2; 3]) -> f64 {
    ddg::turning_angle(p[1] - p[0], p[2] - p[1])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn turning_angle_gradient_and_hessian(x0 in vec2(), a in vec2(), b in vec2()) {
        // Keep away from the branch cut at ±π.
        prop_assume!(ddg::turning_angle(a, b).abs() < 3.0);
        let p = [x0, x0 + a, x0 + a + b];
        let g = ddg::turning_angle_gradient(a, b);
        let h = ddg::turning_angle_hessian(a, b);
        for v in 0..3 {
            for d in 0..2 {
                let mut pp = p;
                let mut pm = p;
                pp[v][d] += EPS;
                pm[v][d] -= EPS;
                let fd = (phi(&pp) - phi(&pm)) / (2.0 * EPS);
                prop_assert!((fd - g[v][d]).abs() < 1e-6 * (1.0 + fd.abs()), "∇φ[{v}][{d}]: {fd} vs {}", g[v][d]);
                // Column (v, d) of the Hessian from finite differences of the gradient.
                let gp = ddg::turning_angle_gradient(pp[1] - pp[0], pp[2] - pp[1]);
                let gm = ddg::turning_angle_gradient(pm[1] - pm[0], pm[2] - pm[1]);
                for w in 0..3 {
                    for e in 0..2 {
                        let fd = (gp[w][e] - gm[w][e]) / (2.0 * EPS);
                        let an = h[w][v][(e, d)];
                        prop_assert!((fd - an).abs() < 1e-5 * (1.0 + fd.abs()), "∇²φ[{w}][{v}]({e},{d}): {fd} vs {an}");
                    }
                }
            }
        }
    }

    #[test]
    fn turning_angle_hessian_is_symmetric(a in vec2(), b in vec2()) {
        let h = ddg::turning_angle_hessian(a, b);
        for (v, row) in h.iter().enumerate() {
            for (w, block) in row.iter().enumerate() {
                let d: Mat2 = block - h[w][v].transpose();
                prop_assert!(d.amax() < 1e-12 * (1.0 + block.amax()));
            }
        }
    }

    /// On rings, and on open filaments with and without held end tangents (clamps),
    /// whose end hinges turn from a fixed ghost edge: `∇κ_i` over the hinge's stencil,
    /// and `∇²κ_i` against differences of the gradient.
    #[test]
    fn curvature_gradient_and_hessian_match_finite_differences(
        s in prop_oneof![sample(true), sample(false)],
        held in any::<[bool; 2]>(),
    ) {
        let polyline = if s.polyline.is_closed() { s.polyline } else { s.polyline.holding_tangents(held) };
        let rest = RestShape::from_points(polyline, &s.positions);
        let geometry_at = |x: &[Vec2]| {
            let mut g = rest.geometry();
            g.update(x, &rest.voronoi);
            g
        };
        let g = geometry_at(&s.positions);
        // Gradients summed per vertex (a held end's stencil names the end vertex twice).
        let per_vertex = |g: &CurveGeometry, i: usize| {
            let mut out = vec![Vec2::zeros(); s.positions.len()];
            for (&v, gv) in polyline.hinge_stencil(i).unwrap().iter().zip(&g.curvature_gradient[i]) {
                out[v] += gv;
            }
            out
        };
        for i in polyline.hinges() {
            let analytic = per_vertex(&g, i);
            let stencil = polyline.hinge_stencil(i).unwrap();
            let hessian = g.curvature_hessian(i, rest.voronoi[i]);
            for v in 0..s.positions.len() {
                for d in 0..2 {
                    let mut xp = s.positions.clone();
                    let mut xm = s.positions.clone();
                    xp[v][d] += EPS;
                    xm[v][d] -= EPS;
                    let (gp, gm) = (geometry_at(&xp), geometry_at(&xm));
                    let fd = (gp.curvature[i] - gm.curvature[i]) / (2.0 * EPS);
                    let an = analytic[v][d];
                    prop_assert!((fd - an).abs() < 1e-6 * (1.0 + fd.abs()), "∇κ_{i} at {v}: {fd} vs {an}");
                    // Column (v, d) of the Hessian, per vertex, from the gradient's differences.
                    let (dp, dm) = (per_vertex(&gp, i), per_vertex(&gm, i));
                    for w in 0..s.positions.len() {
                        let mut an = Vec2::zeros();
                        for (a, &sa) in stencil.iter().enumerate() {
                            for (b, &sb) in stencil.iter().enumerate() {
                                if sa == w && sb == v {
                                    an += hessian[a][b].column(d);
                                }
                            }
                        }
                        for e in 0..2 {
                            let fd = (dp[w][e] - dm[w][e]) / (2.0 * EPS);
                            prop_assert!((fd - an[e]).abs() < 1e-5 * (1.0 + fd.abs()), "∇²κ_{i}[{w}][{v}]({e},{d}): {fd} vs {}", an[e]);
                        }
                    }
                }
            }
        }
    }

    /// The end tangents are second-order estimates: on a sampled circular arc they are
    /// the arc's tangents at its ends to round-off (the estimate is exact for constant
    /// curvature).
    #[test]
    fn end_tangents_of_an_arc_are_exact(turn in -2.0f64..2.0, n in 3usize..40, tilt in -3.0f64..3.0) {
        let angle = |s: f64| tilt + turn * s;
        // Points of the arc θ(s) = tilt + turn s, s ∈ [0, 1], equally spaced: the chord
        // from the start to s has length 2 sin(turn s/2)/turn and direction θ(s/2).
        let point = |s: f64| {
            let half = 0.5 * turn * s;
            let chord = if half.abs() < 1e-8 { s } else { half.sin() / half * s };
            Vec2::new(angle(s / 2.0).cos(), angle(s / 2.0).sin()) * chord
        };
        let x: Vec<Vec2> = (0..n).map(|i| point(i as f64 / (n - 1) as f64)).collect();
        let [start, end] = ddg::end_tangents(&x);
        let expected = [angle(0.0), angle(1.0)];
        for (t, e) in [start, end].iter().zip(expected) {
            let err = ddg::turning_angle(Vec2::new(e.cos(), e.sin()), *t).abs();
            prop_assert!(err < 1e-12 && (t.norm() - 1.0).abs() < 1e-14, "tangent off by {err:e}");
        }
    }

    #[test]
    fn area_gradient_and_hessian(s in sample(true)) {
        let x = &s.positions;
        let mut g = vec![Vec2::zeros(); x.len()];
        ddg::area_gradient(x, &mut g);
        let fd = fd_jacobian(x, EPS, |xx| {
            let mut gg = vec![Vec2::zeros(); xx.len()];
            ddg::area_gradient(xx, &mut gg);
            gg
        });
        let n = x.len();
        let block = ddg::area_hessian_block();
        for i in 0..n {
            for d in 0..2 {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[i][d] += EPS;
                xm[i][d] -= EPS;
                let num = (ddg::area(&xp) - ddg::area(&xm)) / (2.0 * EPS);
                prop_assert!((num - g[i][d]).abs() < 1e-8, "∇Area");
            }
            for j in 0..n {
                let expected = if j == (i + 1) % n { block } else if i == (j + 1) % n { block.transpose() } else { Mat2::zeros() };
                for r in 0..2 {
                    for c in 0..2 {
                        prop_assert!((fd[2 * i + r][2 * j + c] - expected[(r, c)]).abs() < 1e-7, "∇²Area");
                    }
                }
            }
        }
    }
}

#[test]
fn counter_clockwise_circle_has_curvature_minus_one_over_r() {
    let r = 1.7;
    let n = 64;
    let x = oddrod::shapes::ring(r, n, &[]);
    let p = Polyline::ring(n);
    let kappa = oddrod::rod::Rod::at_rest(p, x.clone(), 1.0).curvatures();
    // φ = 2π/N exactly, ℓ̄ = 2 r sin(π/N): κ → −1/r with O(1/N²) error.
    let expected =
        -(std::f64::consts::TAU / n as f64) / (2.0 * r * (std::f64::consts::PI / n as f64).sin());
    for k in kappa {
        assert!((k - expected).abs() < 1e-12, "{k} vs {expected}");
    }
    assert!((expected + 1.0 / r).abs() < 1e-3);
    assert!(
        ddg::area(&x) > 0.0,
        "counter-clockwise rings have positive area"
    );
}

#[test]
fn voronoi_lengths_sum_to_total_length() {
    for p in [Polyline::ring(7), Polyline::open(7)] {
        let x: Vec<Vec2> = (0..7)
            .map(|i| Vec2::new(i as f64, (i * i) as f64 * 0.1))
            .collect();
        let l = ddg::edge_lengths(p, &x);
        let v = ddg::voronoi_lengths(p, &l);
        assert!((v.iter().sum::<f64>() - l.iter().sum::<f64>()).abs() < 1e-12);
    }
}
