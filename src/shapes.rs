//! Initial shapes: perturbed rings and lines, and any polyline, with exactly equal edges.
//!
//! A perturbed curve is sampled at points with equal chords between them, so every
//! edge has the same length and the unperturbed regular polygon (or straight line) is
//! the exact relaxed state of the discrete rod. A line is walked chord by chord; a ring's
//! points and common chord are solved for at once (the chords must close the curve). A
//! given polyline ([`resample`]) is walked chord by chord with the chord shot to land on
//! its end.

use crate::Vec2;

/// One Fourier component of an initial perturbation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Mode number `m` (ring: `cos(mθ + phase)`; line: `sin(mπx/L + phase)`; periodic
    /// filament: `sin(2πmx/P + phase)`).
    pub mode: u32,
    /// Amplitude: relative radial displacement for a ring (dimensionless), transverse
    /// displacement for a line or a periodic filament (length).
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
/// equal: [`equal_chords`] from points equally spaced in arclength.
fn equal_chords_closed(curve: &impl Fn(f64) -> (Vec2, Vec2), n: usize) -> Vec<Vec2> {
    let full = std::f64::consts::TAU;
    let mut t = arclength_parameters(curve, full, n);
    t.push(full);
    let start = curve(0.0).0;
    let mut points = equal_chords(curve, t, start);
    points.truncate(n);
    points
}

/// The points `x(t_0), …, x(t_n)` of the curve `x(t)` (`curve` returns `x` and `dx/dt`)
/// with `t_0` and `t_n` as given (and `x(t_n)` taken to be `last`), whose `n` chords are
/// all equal, from the parameters `t` as a start.
///
/// The parameters `t_1 < … < t_{n−1}` and the common chord `c` solve the `n` equations
/// `F_i = |x(t_{i+1}) − x(t_i)| − c = 0` at once, by Newton's method. The Jacobian is
/// bidiagonal in the `t` with a column for `c`: the correction `δt_{i+1}` is affine in
/// `δc` by forward substitution and the last equation fixes `δc`, so each iteration costs
/// O(n) and one curve evaluation per vertex. Every chord is equal to round-off (the
/// common chord of a walk along the curve, shot to land on its end, leaves the walk's
/// accumulated error in the last chord).
fn equal_chords(curve: &impl Fn(f64) -> (Vec2, Vec2), mut t: Vec<f64>, last: Vec2) -> Vec<Vec2> {
    let n = t.len() - 1;
    let span = (t[n] - t[0]).abs();
    let mut chord = 0.0;
    let mut points = vec![Vec2::zeros(); n + 1];
    let mut tangents = vec![Vec2::zeros(); n + 1];
    let evaluate = |t: &[f64], points: &mut [Vec2], tangents: &mut [Vec2]| {
        for ((&ti, p), d) in t.iter().zip(points.iter_mut()).zip(tangents.iter_mut()) {
            (*p, *d) = curve(ti);
        }
        points[n] = last;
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
        if correction <= 4.0 * f64::EPSILON * span || correction >= 0.5 * last_correction {
            break;
        }
        last_correction = correction;
    }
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

/// A periodic filament of `vertices` equal edges of total length `length` per period:
/// its vertices along `y(x) = Σ a sin(2π k x / P + phase)` from `x = 0`, followed by the
/// period vector `(P, 0)` (see [`crate::ddg::Closure::Periodic`]). The period `P ≤ L` is
/// the one at which the walk of `vertices` chords of `L / vertices` along the curve lands
/// on `x = P` (by bisection, to a few ulps), so that the last edge, to the first
/// vertex's image, has the same length as the others; `P = L` with no perturbation.
/// `None` if the waves are so large that the period would be below `L/2`.
pub fn periodic(length: f64, vertices: usize, perturbations: &[Perturbation]) -> Option<Vec<Vec2>> {
    let walk_at = |period: f64| periodic_walk(length, vertices, perturbations, period, 1.0);
    // How far beyond one period the walk ends: ≤ 0 at P = L (the curve is at least as
    // long as its period), and growing as the period shrinks under the same waves.
    let overshoot = |period: f64| walk_at(period)[vertices].x - period;
    let (mut short, mut long) = (0.5 * length, length);
    if overshoot(short) < 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (short + long);
        if mid <= short || mid >= long {
            break;
        }
        if overshoot(mid) < 0.0 {
            long = mid;
        } else {
            short = mid;
        }
    }
    let period = if perturbations.iter().all(|p| p.amplitude == 0.0) {
        length
    } else {
        long
    };
    let mut points = walk_at(period);
    points[vertices] = Vec2::new(period, 0.0);
    Some(points)
}

/// A periodic filament as in [`periodic`], but of the given `period ≤ L`: the
/// perturbations' amplitudes are scaled by the factor (found by bisection, to a few ulps)
/// at which the walk of `vertices` chords of `L / vertices` lands on `x = period`; flat
/// if they are all zero. `None` if no factor up to 2⁴⁰ shortens the walk to the period,
/// or there are no waves and the period is not `L`.
pub fn periodic_with_period(
    length: f64,
    vertices: usize,
    perturbations: &[Perturbation],
    period: f64,
) -> Option<Vec<Vec2>> {
    let walk_at = |scale: f64| periodic_walk(length, vertices, perturbations, period, scale);
    // How far beyond the period the walk ends: L − P ≥ 0 unscaled, falling as the waves
    // grow and the same chords cover less of x.
    let overshoot = |scale: f64| walk_at(scale)[vertices].x - period;
    let mut points = if perturbations.iter().all(|p| p.amplitude == 0.0) {
        if period != length {
            return None;
        }
        walk_at(0.0)
    } else {
        let (mut small, mut large) = (0.0, 1.0);
        while overshoot(large) > 0.0 {
            (small, large) = (large, 2.0 * large);
            if large > 2f64.powi(40) {
                return None;
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (small + large);
            if mid <= small || mid >= large {
                break;
            }
            if overshoot(mid) > 0.0 {
                small = mid;
            } else {
                large = mid;
            }
        }
        walk_at(large)
    };
    points[vertices] = Vec2::new(period, 0.0);
    Some(points)
}

/// The walk of `vertices` chords of `length / vertices` from `x = 0` along
/// `y(x) = scale · Σ a sin(2π k x / period + phase)`: the vertices and the point after.
fn periodic_walk(
    length: f64,
    vertices: usize,
    perturbations: &[Perturbation],
    period: f64,
    scale: f64,
) -> Vec<Vec2> {
    let curve = |x: f64| {
        let (mut y, mut dy) = (0.0, 0.0);
        for p in perturbations {
            let k = std::f64::consts::TAU * f64::from(p.mode) / period;
            let a = scale * p.amplitude;
            y += a * (k * x + p.phase).sin();
            dy += a * k * (k * x + p.phase).cos();
        }
        (Vec2::new(x, y), Vec2::new(1.0, dy))
    };
    walk(&curve, 0.0, length / vertices as f64, vertices)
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

/// Why a polyline cannot be resampled.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ResampleError {
    /// Fewer distinct points than the shape needs.
    #[error("{found} distinct points; a {kind} polyline needs at least {needed}")]
    TooFewPoints {
        /// Distinct points given.
        found: usize,
        /// Points needed (2 open, 3 closed).
        needed: usize,
        /// `"closed"` or `"open"`.
        kind: &'static str,
    },
    /// A coordinate is not finite.
    #[error("point {index} is not finite")]
    NotFinite {
        /// Its index in the input.
        index: usize,
    },
    /// The closed polygon encloses no area (its points are collinear).
    #[error("the closed polygon encloses no area")]
    Degenerate,
    /// Two non-adjacent segments of the input cross or touch.
    #[error("the polyline crosses itself")]
    SelfIntersecting,
    /// No walk of equal chords lands on the end: the chords are too long for the
    /// polyline's turns (the first point at a chord's distance jumps ahead).
    #[error("{vertices} vertices are too few to follow the polyline with equal edges")]
    TooCoarse {
        /// Vertices asked for.
        vertices: usize,
    },
}

/// `vertices` points along the polyline through `points` (closed back to the first
/// point if `closed`), starting at the first point, with equal chords between them —
/// the last one landing on the polyline's end (open) or closing on the start (closed) —
/// so that every edge of the rod built on them has the same length. A closed polygon is
/// taken counter-clockwise (reversed if it is given clockwise, keeping its first point).
///
/// Consecutive repeated points (and a closed polygon's repeated first point at its end)
/// are dropped. The common chord `c` is found by bisection on where a walk of chords of
/// length `c` ends, each chord ending at the first point of the polyline at distance `c`
/// from the previous one (a circle–segment intersection). The walk's round-off, which
/// it accumulates into its last chord (6·10⁻¹⁰ of a chord at 10³ vertices), is then
/// polished away by the ring set-up's Newton iteration on the chords' ends; a walk that
/// cannot land (its end jumps as `c` grows, when the chords are too long for the
/// polyline's corners) is refused. Costs O((N + M) log(1/ε)) for `M` input points.
pub fn resample(
    points: &[Vec2],
    closed: bool,
    vertices: usize,
) -> Result<Vec<Vec2>, ResampleError> {
    if let Some(index) = points
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(ResampleError::NotFinite { index });
    }
    let mut path: Vec<Vec2> = Vec::with_capacity(points.len() + 1);
    for p in points {
        if path.last() != Some(p) {
            path.push(*p);
        }
    }
    if closed && path.len() > 1 && path.first() == path.last() {
        path.pop();
    }
    let (needed, kind) = if closed { (3, "closed") } else { (2, "open") };
    if path.len() < needed {
        return Err(ResampleError::TooFewPoints {
            found: path.len(),
            needed,
            kind,
        });
    }
    let topology = if closed {
        crate::ddg::Polyline::ring(path.len())
    } else {
        crate::ddg::Polyline::open(path.len())
    };
    if crate::ddg::self_intersects(topology, &path) {
        return Err(ResampleError::SelfIntersecting);
    }
    if closed {
        let area = crate::ddg::area(&path);
        let scale = path
            .iter()
            .fold(0.0f64, |m, p| m.max(p.norm()))
            .max(f64::MIN_POSITIVE);
        if area.abs() <= 1e-12 * scale * scale {
            return Err(ResampleError::Degenerate);
        }
        if area < 0.0 {
            path[1..].reverse();
        }
        path.push(path[0]);
    }
    let path = Path::new(path);
    let chords = if closed { vertices } else { vertices - 1 };
    // Chords are shorter than the arcs they span, so c = T/chords walks past the end.
    let (mut lo, mut hi) = (0.0, path.length / chords as f64);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        match path.walk(mid, chords) {
            Some(ends) if ends[chords] < path.length => lo = mid,
            _ => hi = mid,
        }
    }
    // Polish the walk's chords with Newton on their ends' arclengths (one or two
    // corrections: the walk is off by its accumulated round-off only).
    // The last chord's end is the path's end, exactly.
    let mut arclengths = path
        .walk(lo, chords)
        .expect("the lower bracket's walk fits");
    arclengths[chords] = path.length;
    let end = *path.vertices.last().expect("two or more points");
    let walked: Vec<Vec2> = arclengths[..chords]
        .iter()
        .map(|&s| path.point_and_direction(s).0)
        .chain(std::iter::once(end))
        .collect();
    let polished = equal_chords(&|s| path.point_and_direction(s), arclengths, end);
    // Newton needs the path's direction, which jumps at its corners: keep the walk if a
    // point sat on one badly enough for it not to help.
    let spread = |p: &[Vec2]| {
        let lengths: Vec<f64> = p.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        if lengths.iter().any(|l| !l.is_finite()) {
            return f64::INFINITY;
        }
        let (lo, hi) = lengths
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
                (lo.min(l), hi.max(l))
            });
        hi - lo
    };
    let (polished_spread, walked_spread) = (spread(&polished), spread(&walked));
    let (mut out, spread) = if polished_spread <= walked_spread {
        (polished, polished_spread)
    } else {
        (walked, walked_spread)
    };
    if spread > CHORD_SPREAD * lo {
        return Err(ResampleError::TooCoarse { vertices });
    }
    // A closed walk ends on its start, which is not repeated.
    out.truncate(vertices);
    Ok(out)
}

/// Bisections of the common chord in [`resample`]: from `T/N` to round-off takes about 55.
const BISECTIONS: usize = 100;

/// The largest spread of a resampled polyline's chords, relative to the chord, that
/// [`resample`] accepts: far above round-off (10⁻¹³ at 10³ vertices), far below the jump
/// of a walk that cannot land.
const CHORD_SPREAD: f64 = 1e-9;

/// A polyline parametrised by arclength.
struct Path {
    vertices: Vec<Vec2>,
    /// Arclength at each vertex.
    arclength: Vec<f64>,
    /// Total length `T`.
    length: f64,
}

impl Path {
    fn new(vertices: Vec<Vec2>) -> Self {
        let mut arclength = Vec::with_capacity(vertices.len());
        arclength.push(0.0);
        for w in vertices.windows(2) {
            arclength.push(arclength.last().unwrap() + (w[1] - w[0]).norm());
        }
        let length = *arclength.last().unwrap();
        Self {
            vertices,
            arclength,
            length,
        }
    }

    /// From the point at arclength `s` on segment `k`, the first point farther along at
    /// distance `chord`: its segment and arclength, or `None` past the end.
    fn next(&self, k: usize, s: f64, chord: f64) -> Option<(usize, f64)> {
        let start = self.at(k, s);
        let mut k = k;
        // Skip the segments whose end is still within the circle.
        while (self.vertices[k + 1] - start).norm() < chord {
            k += 1;
            if k + 1 >= self.vertices.len() {
                return None;
            }
        }
        // |a + u e − start| = chord, the larger root (leaving the circle).
        let (a, e) = (self.vertices[k], self.vertices[k + 1] - self.vertices[k]);
        let d = a - start;
        let (ee, de, dd) = (e.dot(&e), d.dot(&e), d.dot(&d) - chord * chord);
        let u = ((-de + (de * de - ee * dd).max(0.0).sqrt()) / ee).clamp(0.0, 1.0);
        let segment = self.arclength[k + 1] - self.arclength[k];
        Some((k, (self.arclength[k] + u * segment).max(s)))
    }

    /// The point at arclength `s` on segment `k`.
    fn at(&self, k: usize, s: f64) -> Vec2 {
        let segment = self.arclength[k + 1] - self.arclength[k];
        let u = if segment > 0.0 {
            (s - self.arclength[k]) / segment
        } else {
            0.0
        };
        self.vertices[k] + (self.vertices[k + 1] - self.vertices[k]) * u.clamp(0.0, 1.0)
    }

    /// The arclengths of the start and of the ends of `chords` chords of length `chord`
    /// walked from it, or `None` if they run past the end.
    fn walk(&self, chord: f64, chords: usize) -> Option<Vec<f64>> {
        let mut out = Vec::with_capacity(chords + 1);
        out.push(0.0);
        let (mut k, mut s) = (0, 0.0);
        for _ in 0..chords {
            (k, s) = self.next(k, s, chord)?;
            out.push(s);
        }
        Some(out)
    }

    /// The point at arclength `s` and the unit direction of its segment (the arclength
    /// derivative; at a vertex, the segment before it, along which a chord from behind
    /// arrives).
    fn point_and_direction(&self, s: f64) -> (Vec2, Vec2) {
        let segments = self.vertices.len() - 1;
        let k = self.arclength[1..]
            .partition_point(|&a| a < s)
            .min(segments - 1);
        let e = self.vertices[k + 1] - self.vertices[k];
        (self.at(k, s), e / e.norm())
    }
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

    /// A periodic filament of a given period has equal edges, the seam's to the first
    /// vertex's image included, and at the period its unscaled waves give it (free under
    /// tension) it is that filament.
    #[test]
    fn a_held_period_scales_the_waves_to_fit() {
        let waves = [
            Perturbation {
                mode: 1,
                amplitude: 0.4,
                phase: 0.3,
            },
            Perturbation {
                mode: 3,
                amplitude: 0.05,
                phase: 0.0,
            },
        ];
        let (length, n) = (std::f64::consts::TAU, 48);
        for period in [0.9 * length, 0.5 * length] {
            let x = periodic_with_period(length, n, &waves, period).expect("fits");
            assert_eq!(x[n], Vec2::new(period, 0.0));
            for i in 0..n {
                let next = if i + 1 == n { x[0] + x[n] } else { x[i + 1] };
                let edge = (next - x[i]).norm();
                assert!(
                    (edge / (length / n as f64) - 1.0).abs() < 1e-12,
                    "edge {i}: {edge}"
                );
            }
        }
        let free = periodic(length, n, &waves).expect("fits");
        let held = periodic_with_period(length, n, &waves, free[n].x).expect("fits");
        for (a, b) in free.iter().zip(&held) {
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
        let flat = periodic_with_period(length, n, &[], length).expect("flat");
        assert!(flat[..n].iter().all(|p| p.y == 0.0) && flat[n].x == length);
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

    /// Largest distance from `p` to the polyline through `path` (closed if `closed`).
    fn distance_to(path: &[Vec2], closed: bool, p: Vec2) -> f64 {
        let n = path.len();
        let segments = if closed { n } else { n - 1 };
        (0..segments)
            .map(|k| crate::ddg::point_segment_distance(p, path[k], path[(k + 1) % n]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Equal edges to round-off, every vertex on the given polyline, the ends kept; a
    /// clockwise polygon comes back counter-clockwise.
    #[test]
    fn polylines_resample_to_equal_edges_on_themselves() {
        let l_shape = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
        ];
        let zigzag: Vec<Vec2> = (0..40)
            .map(|i| Vec2::new(0.1 * i as f64, if i % 2 == 0 { 0.0 } else { 0.07 }))
            .collect();
        let clockwise = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(3.0, 1.0),
            Vec2::new(3.0, 0.0),
        ];
        let circle: Vec<Vec2> = (0..1000)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / 1000.0;
                Vec2::new(t.cos(), t.sin())
            })
            .collect();
        for (name, path, closed) in [
            ("L", &l_shape, false),
            ("zigzag", &zigzag, false),
            ("rectangle", &clockwise, true),
            ("circle", &circle, true),
        ] {
            for n in [3, 7, 64, 1000] {
                if name == "rectangle" && n == 3 {
                    // Three chords of a 3 × 1 rectangle's perimeter cannot be equal.
                    assert_eq!(
                        resample(path, closed, n),
                        Err(ResampleError::TooCoarse { vertices: 3 })
                    );
                    continue;
                }
                let out = resample(path, closed, n).unwrap();
                assert_eq!(out.len(), n);
                let edges = if closed {
                    edges(&out)
                } else {
                    out.windows(2).map(|w| (w[1] - w[0]).norm()).collect()
                };
                let mean = edges.iter().sum::<f64>() / edges.len() as f64;
                let spread = edges
                    .iter()
                    .fold(0.0f64, |m, l| m.max((l / mean - 1.0).abs()));
                let off = out
                    .iter()
                    .map(|&p| distance_to(path, closed, p))
                    .fold(0.0, f64::max);
                println!(
                    "{name}, {n} vertices: edges spread {spread:.1e}, off the polyline {off:.1e}"
                );
                assert!(spread < 1e-11, "{name}, {n}: edges spread {spread:e}");
                assert!(
                    off < 1e-12,
                    "{name}, {n}: a vertex is {off:e} off the polyline"
                );
                assert_eq!(out[0], path[0]);
                if !closed {
                    assert_eq!(out[n - 1], *path.last().unwrap());
                } else {
                    assert!(
                        crate::ddg::area(&out) > 0.0,
                        "{name}: not counter-clockwise"
                    );
                }
            }
        }
        // A fine polygon of the unit circle gives the regular polygon, to its sagitta.
        let polygon = resample(&circle, true, 64).unwrap();
        let regular = ring(1.0, 64, &[]);
        let worst = polygon
            .iter()
            .zip(&regular)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-5, "{worst:e}");
    }

    #[test]
    fn bad_polylines_are_refused() {
        let p = |x: f64, y: f64| Vec2::new(x, y);
        let figure_eight = vec![p(0.0, 0.0), p(1.0, 1.0), p(1.0, 0.0), p(0.0, 1.0)];
        let crossing = vec![p(0.0, 0.0), p(2.0, 0.0), p(2.0, 1.0), p(1.0, -1.0)];
        let collinear = vec![p(0.0, 0.0), p(1.0, 0.0), p(2.0, 0.0)];
        let cases = [
            (
                vec![p(0.0, 0.0)],
                false,
                ResampleError::TooFewPoints {
                    found: 1,
                    needed: 2,
                    kind: "open",
                },
            ),
            (
                vec![p(0.0, 0.0), p(0.0, 0.0), p(1.0, 0.0), p(0.0, 0.0)],
                true,
                ResampleError::TooFewPoints {
                    found: 2,
                    needed: 3,
                    kind: "closed",
                },
            ),
            (
                vec![p(0.0, 0.0), p(f64::NAN, 0.0)],
                false,
                ResampleError::NotFinite { index: 1 },
            ),
            (figure_eight, true, ResampleError::SelfIntersecting),
            (crossing, false, ResampleError::SelfIntersecting),
            (collinear.clone(), true, ResampleError::Degenerate),
        ];
        for (points, closed, expected) in cases {
            assert_eq!(resample(&points, closed, 16), Err(expected), "{points:?}");
        }
        // Collinear points make a fine open polyline.
        assert!(resample(&collinear, false, 16).is_ok());
    }
}
