//! Initial shapes: perturbed rings and lines with exactly equal edges.
//!
//! A perturbed curve is sampled at points with equal chords between them, so every
//! edge has the same length and the unperturbed regular polygon (or straight line) is
//! the exact relaxed state of the discrete rod. A line is walked chord by chord; a ring's
//! points and common chord are solved for at once (the chords must close the curve).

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
            let (s, c) = (m * theta + p.phase).sin_cos();
            u += p.amplitude * c;
            du -= p.amplitude * m * s;
        }
        let (s, c) = theta.sin_cos();
        let rho = radius * (1.0 + u);
        let point = Vec2::new(rho * c, rho * s);
        let tangent = Vec2::new(radius * du * c - rho * s, radius * du * s + rho * c);
        (point, tangent)
    };
    equal_chords_closed(&curve, vertices)
}

/// Samples of the closed curve per vertex for the arclength start of
/// [`equal_chords_closed`] (its parameters start within about `(N/K)²` of an edge).
const ARCLENGTH_SAMPLES_PER_VERTEX: usize = 4;

/// Newton corrections allowed in [`equal_chords_closed`] (from the arclength start it
/// takes three to five).
const EQUAL_CHORD_ITERATIONS: usize = 50;

/// `n` points on the closed curve `x(t)`, `t ∈ [0, 2π)` (`curve` returns `x` and
/// `dx/dt`), starting at `t = 0`, whose `n` chords (the last back to the start) are all
/// equal.
///
/// The parameters `t_1 < … < t_{n−1}` and the common chord `c` solve the `n` equations
/// `F_i = |x(t_{i+1}) − x(t_i)| − c = 0` (`t_0 = 0`, `t_n = 2π`) at once, by Newton's
/// method from points equally spaced in arclength. The Jacobian is bidiagonal in the `t`
/// with a column for `c`: the correction `δt_{i+1}` is affine in `δc` by forward
/// substitution and the last equation fixes `δc`, so each iteration costs O(n) and one
/// curve evaluation per vertex. Every chord is equal to round-off (the common chord of a
/// walk along the curve, shot to close it, left the walk's accumulated error in the
/// closing edge).
fn equal_chords_closed(curve: &impl Fn(f64) -> (Vec2, Vec2), n: usize) -> Vec<Vec2> {
    let full = std::f64::consts::TAU;
    let mut t = arclength_parameters(curve, full, n);
    let mut chord = 0.0;
    let mut points = vec![Vec2::zeros(); n + 1];
    let mut tangents = vec![Vec2::zeros(); n + 1];
    let evaluate = |t: &[f64], points: &mut [Vec2], tangents: &mut [Vec2]| {
        for ((&ti, p), d) in t.iter().zip(points.iter_mut()).zip(tangents.iter_mut()) {
            (*p, *d) = curve(ti);
        }
        // The closing point is the start, exactly.
        (points[n], tangents[n]) = (points[0], tangents[0]);
    };
    evaluate(&t, &mut points, &mut tangents);
    for i in 0..n {
        chord += (points[i + 1] - points[i]).norm() / n as f64;
    }
    // δt_i = alpha[i] + beta[i] δc.
    let (mut alpha, mut beta) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let mut last_correction = f64::INFINITY;
    for _ in 0..EQUAL_CHORD_ITERATIONS {
        for i in 0..n - 1 {
            let e = points[i + 1] - points[i];
            let length = e.norm();
            let u = e / length;
            // F_i + (u·x'_{i+1}) δt_{i+1} − (u·x'_i) δt_i − δc = 0.
            let ahead = u.dot(&tangents[i + 1]);
            let behind = u.dot(&tangents[i]);
            let residual = length - chord;
            alpha[i + 1] = (behind * alpha[i] - residual) / ahead;
            beta[i + 1] = (behind * beta[i] + 1.0) / ahead;
        }
        let e = points[n] - points[n - 1];
        let length = e.norm();
        let behind = (e / length).dot(&tangents[n - 1]);
        // F_{n−1} − (u·x'_{n−1}) δt_{n−1} − δc = 0.
        let dc = ((length - chord) - behind * alpha[n - 1]) / (1.0 + behind * beta[n - 1]);
        let mut correction = 0.0f64;
        for i in 1..n {
            let dt = alpha[i] + beta[i] * dc;
            t[i] += dt;
            correction = correction.max(dt.abs());
        }
        chord += dc;
        evaluate(&t, &mut points, &mut tangents);
        // Converged at round-off of the parameter, or once corrections stop shrinking.
        if correction <= 4.0 * f64::EPSILON * full || correction >= 0.5 * last_correction {
            break;
        }
        last_correction = correction;
    }
    points.truncate(n);
    points
}

/// `n` parameters `0 = t_0 < … < t_{n−1}` of points equally spaced in arclength along
/// the closed curve `x(t)`, `t ∈ [0, span)`, from its inscribed polygon of
/// [`ARCLENGTH_SAMPLES_PER_VERTEX`]`· n` equal parameter steps.
fn arclength_parameters(curve: &impl Fn(f64) -> (Vec2, Vec2), span: f64, n: usize) -> Vec<f64> {
    let samples = ARCLENGTH_SAMPLES_PER_VERTEX * n;
    let step = span / samples as f64;
    let mut arclength = Vec::with_capacity(samples + 1);
    arclength.push(0.0);
    let mut previous = curve(0.0).0;
    for k in 1..=samples {
        let here = curve(k as f64 * step).0;
        arclength.push(arclength[k - 1] + (here - previous).norm());
        previous = here;
    }
    let total = arclength[samples];
    let mut k = 0;
    (0..n)
        .map(|i| {
            let s = total * i as f64 / n as f64;
            while arclength[k + 1] < s {
                k += 1;
            }
            let within = (s - arclength[k]) / (arclength[k + 1] - arclength[k]);
            (k as f64 + within) * step
        })
        .collect()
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
    walk(&curve, 0.0, length / steps as f64, steps)
}

/// Walks `steps` chords of length `chord` along `curve` from parameter `t0`; returns the
/// visited points (the start and every chord's end).
fn walk(curve: &impl Fn(f64) -> (Vec2, Vec2), t0: f64, chord: f64, steps: usize) -> Vec<Vec2> {
    let mut points = Vec::with_capacity(steps + 1);
    let mut t = t0;
    let (mut here, _) = curve(t);
    points.push(here);
    for _ in 0..steps {
        t = next_chord_parameter(curve, t, here, chord);
        here = curve(t).0;
        points.push(here);
    }
    points
}

/// The parameter `t > t0` at which `|x(t) − x(t0)| = chord` (first crossing), by
/// bracketing and then bisection refined with Newton steps.
fn next_chord_parameter(
    curve: &impl Fn(f64) -> (Vec2, Vec2),
    t0: f64,
    start: Vec2,
    chord: f64,
) -> f64 {
    let gap = |t: f64| (curve(t).0 - start).norm() - chord;
    let speed = curve(t0).1.norm();
    let guess = chord / speed;
    let (mut lo, mut hi) = (t0, t0 + guess);
    while gap(hi) < 0.0 {
        lo = hi;
        hi += guess;
    }
    let mut t = hi;
    for _ in 0..200 {
        let (point, tangent) = curve(t);
        let d = point - start;
        let g = d.norm() - chord;
        if g.abs() <= 2.0 * f64::EPSILON * chord {
            return t;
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
            return next;
        }
        t = next;
    }
    t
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
            (5, &wavy[..]),
            (16, &wavy[..0]),
            (128, &wavy[..]),
            (4096, &wavy[..1]),
            (100_000, &wavy[..]),
        ] {
            let points = ring(1.0, vertices, perturbations);
            let lengths = edges(&points);
            let mean = lengths.iter().sum::<f64>() / vertices as f64;
            let spread = lengths
                .iter()
                .fold(0.0f64, |m, l| m.max((l / mean - 1.0).abs()));
            // An ulp of the coordinates, in units of the edge: edge lengths computed from
            // coordinates in floating point are not equal to better than a few of these.
            let extent = points.iter().fold(0.0f64, |m, p| m.max(p.amax()));
            let ulp = f64::EPSILON * extent / mean;
            println!(
                "{vertices} vertices: edges spread {spread:.1e} ({:.1} ulps)",
                spread / ulp
            );
            assert!(
                spread < 8.0 * ulp,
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
