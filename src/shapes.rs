//! Initial shapes: perturbed rings and lines with exactly equal edges.
//!
//! A perturbed curve is sampled by walking equal chords along it, so every edge has
//! the same length and the unperturbed regular polygon (or straight line) is the exact
//! relaxed state of the discrete rod. For a ring the common chord is found by shooting:
//! it is the chord for which `N` steps close the curve.

use crate::Vec2;

/// One Fourier component of an initial perturbation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Mode number `m` (ring: `cos(mθ + phase)`; line: `sin(mπx/L + phase)`).
    pub mode: u32,
    /// Amplitude: relative radial displacement for a ring (dimensionless), transverse
    /// displacement for a line (length).
    pub amplitude: f64,
    /// Phase (radians).
    pub phase: f64,
}

/// Points of a ring `x(θ) = r (1 + u(θ)) (cos θ, sin θ)`, `u = Σ a cos(mθ + phase)`,
/// counter-clockwise, vertex 0 at `θ = 0`, all edges equal.
pub fn ring(radius: f64, vertices: usize, perturbations: &[Perturbation]) -> Vec<Vec2> {
    let curve = |theta: f64| {
        let (mut u, mut du) = (0.0, 0.0);
        for p in perturbations {
            let m = f64::from(p.mode);
            u += p.amplitude * (m * theta + p.phase).cos();
            du -= p.amplitude * m * (m * theta + p.phase).sin();
        }
        let (s, c) = theta.sin_cos();
        let rho = radius * (1.0 + u);
        let point = Vec2::new(rho * c, rho * s);
        let tangent = Vec2::new(radius * du * c - rho * s, radius * du * s + rho * c);
        (point, tangent)
    };
    let full = std::f64::consts::TAU;
    // How far `vertices` equal chords of length `chord` overshoot the full turn: smooth
    // and increasing in the chord, −2π at zero, and +∞ for a chord longer than the curve
    // ever gets from some vertex (on a triangle, the mean arc L/3 is longer than the
    // circle's diameter).
    let overshoot = |chord: f64| {
        walk(&curve, 0.0, chord, vertices, full).map_or(f64::INFINITY, |(_, t)| t - full)
    };
    let mut hi = polygon_length(&curve, full, 16 * vertices) / vertices as f64;
    let mut g_hi = overshoot(hi);
    while g_hi < 0.0 {
        hi *= 1.01;
        g_hi = overshoot(hi);
    }
    let chord = closing_chord((0.0, -full), (hi, g_hi), overshoot);
    walk(&curve, 0.0, chord, vertices - 1, full)
        .expect("the closing chord is reachable")
        .0
}

/// The root of an increasing function `g` bracketed by `(lo, g(lo) < 0)` and
/// `(hi, g(hi) ≥ 0)`, to the last ulp, by the Illinois
/// variant of false position (superlinear; each walk of the ring costs O(N), so this
/// takes a handful of walks where bisection took about sixty).
fn closing_chord(
    (mut lo, mut g_lo): (f64, f64),
    (mut hi, mut g_hi): (f64, f64),
    g: impl Fn(f64) -> f64,
) -> f64 {
    let mut best = if g_hi < -g_lo { hi } else { lo };
    let mut best_gap = g_hi.min(-g_lo);
    let mut last_side = 0;
    for _ in 0..200 {
        let secant = hi - g_hi * (hi - lo) / (g_hi - g_lo);
        let c = if secant > lo && secant < hi {
            secant
        } else {
            0.5 * (lo + hi)
        };
        if c <= lo || c >= hi {
            break;
        }
        let gc = g(c);
        if gc.abs() < best_gap {
            (best, best_gap) = (c, gc.abs());
        }
        if gc == 0.0 {
            break;
        }
        if gc < 0.0 {
            (lo, g_lo) = (c, gc);
            if last_side < 0 {
                g_hi *= 0.5;
            }
            last_side = -1;
        } else {
            (hi, g_hi) = (c, gc);
            if last_side > 0 {
                g_lo *= 0.5;
            }
            last_side = 1;
        }
    }
    best
}

/// Points of a line along +x from the origin, `y(x) = Σ a sin(mπx/L + phase)`, with
/// `vertices − 1` equal edges of total length `length`.
pub fn line(length: f64, vertices: usize, perturbations: &[Perturbation]) -> Vec<Vec2> {
    let curve = |x: f64| {
        let (mut y, mut dy) = (0.0, 0.0);
        for p in perturbations {
            let k = f64::from(p.mode) * std::f64::consts::PI / length;
            y += p.amplitude * (k * x + p.phase).sin();
            dy += p.amplitude * k * (k * x + p.phase).cos();
        }
        (Vec2::new(x, y), Vec2::new(1.0, dy))
    };
    let steps = vertices - 1;
    walk(&curve, 0.0, length / steps as f64, steps, f64::INFINITY)
        .expect("a graph over x reaches every chord")
        .0
}

/// Length of the inscribed polygon with `samples` equal parameter steps on `[0, span]`.
fn polygon_length(curve: &impl Fn(f64) -> (Vec2, Vec2), span: f64, samples: usize) -> f64 {
    (0..samples)
        .map(|k| {
            let a = curve(span * k as f64 / samples as f64).0;
            let b = curve(span * (k + 1) as f64 / samples as f64).0;
            (b - a).norm()
        })
        .sum()
}

/// Walks `steps` chords of length `chord` along `curve` from parameter `t0`; returns the
/// visited points (the start and every chord's end) and the final parameter, or `None`
/// if a chord is not reached within `span` of parameter from where it starts.
fn walk(
    curve: &impl Fn(f64) -> (Vec2, Vec2),
    t0: f64,
    chord: f64,
    steps: usize,
    span: f64,
) -> Option<(Vec<Vec2>, f64)> {
    let mut points = Vec::with_capacity(steps + 1);
    let mut t = t0;
    let (mut here, _) = curve(t);
    points.push(here);
    for _ in 0..steps {
        t = next_chord_parameter(curve, t, here, chord, span)?;
        here = curve(t).0;
        points.push(here);
    }
    Some((points, t))
}

/// The parameter `t > t0` at which `|x(t) − x(t0)| = chord` (first crossing), by
/// bracketing and then bisection refined with Newton steps; `None` if it is not reached
/// by `t0 + span`.
fn next_chord_parameter(
    curve: &impl Fn(f64) -> (Vec2, Vec2),
    t0: f64,
    start: Vec2,
    chord: f64,
    span: f64,
) -> Option<f64> {
    let gap = |t: f64| (curve(t).0 - start).norm() - chord;
    let speed = curve(t0).1.norm();
    let guess = chord / speed;
    let (mut lo, mut hi) = (t0, t0 + guess);
    while gap(hi) < 0.0 {
        if hi > t0 + span {
            return None;
        }
        lo = hi;
        hi += guess;
    }
    let mut t = hi;
    for _ in 0..200 {
        let (point, tangent) = curve(t);
        let d = point - start;
        let g = d.norm() - chord;
        if g.abs() <= 2.0 * f64::EPSILON * chord {
            return Some(t);
        }
        if g < 0.0 {
            lo = t
        } else {
            hi = t
        }
        let slope = d.dot(&tangent) / d.norm();
        let newton = t - g / slope;
        let next = if slope > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= f64::EPSILON * t.abs().max(1.0) {
            return Some(next);
        }
        t = next;
    }
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every edge of a ring, the closing one included.
    fn edges(points: &[Vec2]) -> Vec<f64> {
        (0..points.len())
            .map(|i| (points[(i + 1) % points.len()] - points[i]).norm())
            .collect()
    }

    #[test]
    fn rings_close_with_equal_edges() {
        let wavy = [
            Perturbation {
                mode: 2,
                amplitude: 0.3,
                phase: 0.0,
            },
            Perturbation {
                mode: 5,
                amplitude: 0.02,
                phase: 1.0,
            },
        ];
        for (vertices, perturbations) in [
            (3, &wavy[..0]),
            (4, &wavy[..1]),
            (16, &wavy[..0]),
            (128, &wavy[..]),
            (4096, &wavy[..1]),
        ] {
            let lengths = edges(&ring(1.0, vertices, perturbations));
            let mean = lengths.iter().sum::<f64>() / vertices as f64;
            let spread = lengths
                .iter()
                .fold(0.0f64, |m, l| m.max((l / mean - 1.0).abs()));
            // Round-off accumulates along the walk: well below an ulp per vertex.
            println!("{vertices} vertices: edges spread {spread:.1e}");
            assert!(
                spread < vertices as f64 * 1e-14,
                "{vertices} vertices: edges spread {spread:e}"
            );
        }
    }

    #[test]
    fn the_unperturbed_ring_is_the_regular_polygon() {
        let points = ring(2.0, 64, &[]);
        for (i, p) in points.iter().enumerate() {
            let angle = std::f64::consts::TAU * i as f64 / 64.0;
            assert!((p - 2.0 * Vec2::new(angle.cos(), angle.sin())).norm() < 1e-13);
        }
    }
}
