//! Shared helpers for the integration tests: random shapes, finite differences, and
//! assembled dense Jacobians.
#![allow(dead_code)]

use oddrod::Vec2;
use oddrod::ddg::Polyline;
use oddrod::forces::{Force, JacobianBlocks, JacobianScale, RodState};
use oddrod::rod::RestShape;
use proptest::prelude::*;

/// A random polyline: a regular polygon (ring) or a gently bent line, with vertices
/// jittered by up to 30% of the edge length, and random velocities.
#[derive(Clone, Debug)]
pub struct Sample {
    pub polyline: Polyline,
    pub positions: Vec<Vec2>,
    pub velocities: Vec<Vec2>,
}

pub fn sample(closed: bool) -> impl Strategy<Value = Sample> {
    (5usize..12).prop_flat_map(move |n| {
        let jitter = proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3), n);
        let vel = proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), n);
        (Just(n), jitter, vel, 0.3f64..2.0, -3.0f64..3.0).prop_map(move |(n, jit, vel, r, rot)| {
            let (polyline, base): (Polyline, Vec<Vec2>) = if closed {
                let pts = (0..n)
                    .map(|i| {
                        let t = std::f64::consts::TAU * i as f64 / n as f64 + rot;
                        Vec2::new(r * t.cos(), r * t.sin())
                    })
                    .collect();
                (Polyline::ring(n), pts)
            } else {
                let pts = (0..n)
                    .map(|i| {
                        let s = i as f64 / (n - 1) as f64;
                        Vec2::new(r * s, 0.3 * r * (2.0 * s + rot).sin())
                    })
                    .collect();
                (Polyline::open(n), pts)
            };
            // The jitter is at most 0.3 of the spacing of the base points, so that no
            // edge is much shorter than the others (finite differences of the bending
            // forces of a nearly degenerate edge lose their accuracy).
            let h = if closed {
                r * std::f64::consts::TAU / n as f64
            } else {
                r / (n - 1) as f64
            };
            let positions = base
                .iter()
                .zip(&jit)
                .map(|(p, (a, b))| p + Vec2::new(a * h, b * h))
                .collect();
            let velocities = vel.iter().map(|(a, b)| Vec2::new(*a, *b)).collect();
            Sample {
                polyline,
                positions,
                velocities,
            }
        })
    })
}

/// A random periodic filament: a wave `y = 0.3 P sin(2π x/P + φ)` over one period `P`
/// sampled at `N` vertices, jittered as in [`sample`], followed by the period vector
/// `(P, 0)`; random velocities, the period's along x.
pub fn periodic_sample() -> impl Strategy<Value = Sample> {
    (5usize..12).prop_flat_map(|n| {
        let jitter = proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3), n);
        let vel = proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), n + 1);
        (Just(n), jitter, vel, 0.5f64..3.0, -3.0f64..3.0).prop_map(|(n, jit, vel, p, phase)| {
            let h = p / n as f64;
            let mut positions: Vec<Vec2> = jit
                .iter()
                .enumerate()
                .map(|(i, (a, b))| {
                    let x = i as f64 * h;
                    let y = 0.3 * p * (std::f64::consts::TAU * x / p + phase).sin();
                    Vec2::new(x + a * h, y + b * h)
                })
                .collect();
            positions.push(Vec2::new(p, 0.0));
            let mut velocities: Vec<Vec2> = vel.iter().map(|(a, b)| Vec2::new(*a, *b)).collect();
            velocities[n].y = 0.0;
            Sample {
                polyline: Polyline::periodic(n),
                positions,
                velocities,
            }
        })
    })
}

/// Force of `force` at `(x, v)` with geometry recomputed, Voronoi lengths from `rest`.
pub fn force_at(force: &dyn Force, rest: &RestShape, x: &[Vec2], v: &[Vec2]) -> Vec<Vec2> {
    let mut g = rest.geometry();
    g.update(x, &rest.voronoi);
    let state = RodState {
        rest,
        positions: x,
        velocities: v,
        geometry: &g,
        time: 0.0,
    };
    let mut out = vec![Vec2::zeros(); x.len()];
    force.add_force(&state, &mut out);
    out
}

/// The dense `2N × 2N` matrix `scale.position ∂F/∂x + scale.velocity ∂F/∂v` from blocks.
pub fn dense_jacobian(
    force: &dyn Force,
    rest: &RestShape,
    x: &[Vec2],
    v: &[Vec2],
    scale: JacobianScale,
) -> Vec<Vec<f64>> {
    let mut g = rest.geometry();
    g.update(x, &rest.voronoi);
    let state = RodState {
        rest,
        positions: x,
        velocities: v,
        geometry: &g,
        time: 0.0,
    };
    let mut blocks = JacobianBlocks::new(rest.polyline);
    force.add_jacobian(&state, scale, &mut blocks);
    let n = 2 * x.len();
    let mut m = vec![vec![0.0; n]; n];
    for (i, j, b) in blocks.iter() {
        for r in 0..2 {
            for c in 0..2 {
                m[2 * i + r][2 * j + c] += b[(r, c)];
            }
        }
    }
    m
}

/// Central finite-difference Jacobian of `f` (a map from 2N DOFs to 2N values).
pub fn fd_jacobian(x: &[Vec2], eps: f64, f: impl Fn(&[Vec2]) -> Vec<Vec2>) -> Vec<Vec<f64>> {
    let n = 2 * x.len();
    let mut m = vec![vec![0.0; n]; n];
    for col in 0..n {
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[col / 2][col % 2] += eps;
        xm[col / 2][col % 2] -= eps;
        let (fp, fm) = (f(&xp), f(&xm));
        for row in 0..n {
            m[row][col] = (fp[row / 2][row % 2] - fm[row / 2][row % 2]) / (2.0 * eps);
        }
    }
    m
}

/// Largest entry-wise difference between two matrices, relative to the largest entry.
pub fn relative_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = a
        .iter()
        .flatten()
        .chain(b.iter().flatten())
        .fold(0.0f64, |s, x| s.max(x.abs()));
    let diff = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    if scale == 0.0 { 0.0 } else { diff / scale }
}

/// A model built from scenario text (the `[time]` table is only used for validation).
pub fn model_from(text: &str) -> oddrod::model::Model {
    let scenario = oddrod::scenario::Scenario::parse(text, &[]).expect("valid scenario");
    oddrod::scenario::build(&scenario).expect("buildable scenario")
}

/// An integrator with default parameters.
pub fn integrator_for(model: &oddrod::model::Model) -> oddrod::integrator::Integrator {
    oddrod::integrator::Integrator::new(model, Default::default()).expect("integrator")
}

/// A `run_until` control that stops after step `stop`.
pub fn stop_after(stop: u64) -> impl FnMut(u64) -> std::ops::ControlFlow<()> {
    move |step| {
        if step == stop {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    }
}

/// Asserts that two run directories hold the same `series.csv` and `frames.npz`, bit for
/// bit.
pub fn assert_same_outputs(a: &std::path::Path, b: &std::path::Path) {
    for name in ["series.csv", "frames.npz"] {
        let (x, y) = (std::fs::read(a.join(name)), std::fs::read(b.join(name)));
        assert!(
            x.unwrap() == y.unwrap(),
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Each case's scenario text is refused, with an error that mentions its text: by
/// parsing, or by building the model of a scenario that parses.
pub fn assert_refused(cases: &[(String, &str)]) {
    for (text, mentions) in cases {
        let error = match oddrod::scenario::Scenario::parse(text, &[]) {
            Err(e) => e.0,
            Ok(s) => match oddrod::scenario::Simulation::new(s) {
                Ok(_) => panic!("accepted: {mentions}"),
                Err(e) => e.0,
            },
        };
        assert!(
            error.contains(mentions),
            "expected {mentions:?}, got {error:?}"
        );
    }
}

/// The gap `r h` (as a fraction `r` of the thickness `h`) at which the log barrier of
/// stiffness `k` carries a normal load `f` per unit length: `−b′(r) = f h / k` with
/// `b(r) = −(r − 1)² ln r`, by bisection (`−b′` falls from ∞ at 0 to 0 at 1).
pub fn barrier_rest_fraction(load: f64, h: f64, k: f64) -> f64 {
    let target = load * h / k;
    let (mut lo, mut hi) = (1e-9, 1.0 - 1e-12);
    for _ in 0..200 {
        let r: f64 = 0.5 * (lo + hi);
        let slope = -(-2.0 * (r - 1.0) * r.ln() - (r - 1.0).powi(2) / r);
        if slope > target { lo = r } else { hi = r }
    }
    0.5 * (lo + hi)
}

/// What a coarse filament falling onto an obstacle at a point did: the smallest gap its
/// segments left, and, at the first step that brought a segment within the thickness,
/// the step, that gap, and how far its nearest vertex was.
pub struct Landing {
    pub steps: usize,
    pub closest: f64,
    pub touch: Option<(usize, f64, f64)>,
}

/// Steps `model` (dt = 0.01, up to 300 steps) as it falls onto obstacle 0: `gap` is its
/// segments' smallest distance to the obstacle, `vertex_gap` its vertices', measured by the
/// test itself at each step's end. A step may fail, naming the obstacle, but never cross.
pub fn land(
    model: &mut oddrod::model::Model,
    thickness: f64,
    gap: impl Fn(&[Vec2]) -> f64,
    vertex_gap: impl Fn(&[Vec2]) -> f64,
) -> Landing {
    let mut integrator = integrator_for(model);
    let mut landing = Landing {
        steps: 0,
        closest: f64::INFINITY,
        touch: None,
    };
    for _ in 0..300 {
        match integrator.step(model, 0.01) {
            Ok(_) => landing.steps += 1,
            Err(e) => {
                println!("step {} failed: {e}", landing.steps);
                assert!(e.to_string().contains("obstacle 0"), "{e}");
                break;
            }
        }
        let x = &model.rod.positions;
        let g = gap(x);
        landing.closest = landing.closest.min(g);
        if g < thickness && landing.touch.is_none() {
            landing.touch = Some((landing.steps, g, vertex_gap(x)));
        }
    }
    landing
}

/// Distance from `c` to the segment `[a, b]`, computed here independently of the crate
/// (to check what the crate's contact does).
pub fn segment_distance(c: Vec2, a: Vec2, b: Vec2) -> f64 {
    let e = b - a;
    let t = ((c - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
    (a + e * t - c).norm()
}
