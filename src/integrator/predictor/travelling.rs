//! The frame in which a travelling wave on a uniform ring is steady, for the predictor.
//!
//! A saturated wave on a ring travels along it and turns it: from one step to the next
//! the velocity of vertex `i` is, to a good approximation, that of vertex `i − σ` a step
//! earlier rotated by an angle `θ`, `V_{n+1}(i) ≈ R(θ) V_n(i − σ)` (`σ` a fraction of
//! vertices, read between them by periodic Lagrange interpolation). Seen from a vertex the
//! wave and its harmonics oscillate — at `ωh ≈ 0.15` for the reference problem's m = 2 wave
//! and several times that for its harmonics — which polynomial extrapolation along the
//! vertex follows poorly (4·10⁻³ of `|V|` at fifth order); seen in the moving frame the
//! velocities hardly change, and the same extrapolation of the aligned history
//! `B_j = (R(θ) S_σ)^j V_{n−j}` predicts them to round-off.

use super::{EXTRAPOLATION, HISTORY, best_order, extrapolate};
use crate::Vec2;
use crate::ddg::{cross, turning_angle};

/// Points of the Lagrange interpolation between vertices. Measured on the reference
/// problem's saturated wave: with 12 points steps start at round-off (first corrections
/// ~2·10⁻¹⁴ edge lengths, 1.0 Newton iterations per step); with 8, at 8·10⁻⁸ (4.8
/// iterations per step); 6 and 4 points reach only 1.5·10⁻⁶ and 5·10⁻⁵ of `|V|`.
const POINTS: usize = 12;

/// Whole vertices searched on either side of the last fitted shift.
const SEARCH: i64 = 4;

/// The shift and turn of a travelling wave per step, fitted to the last two steps.
#[derive(Clone, Debug, Default)]
struct TravellingFrame {
    /// `σ`: vertices the pattern moved along the ring in a step.
    shift: f64,
    /// `θ`: angle it turned by (radians).
    angle: f64,
    /// A shifted field and shifted turning angles, for the fit.
    scratch: Vec<Vec2>,
    turning: Vec<f64>,
}

impl TravellingFrame {
    /// Starts over from no motion.
    fn forget(&mut self) {
        self.shift = 0.0;
        self.angle = 0.0;
    }

    /// Fits `σ` to the ring's shape, `φ_now(i) ≈ φ_before(i − σ)` for the turning angles
    /// at the start of this step and of the last (least squares: whole shifts within
    /// [`SEARCH`] of the last fit's and on downhill beyond, a parabola through the best and
    /// its neighbours, and once more through interpolated shifts), then `θ` to the velocities,
    /// `latest ≈ R(θ) S_σ previous`. (The velocities alone would not do: their dominant
    /// part, the sliding along a near-circle, is turned by a shift as by a rotation.)
    fn fit(
        &mut self,
        (now, before): (&[f64], &[f64]),
        (latest, previous): (&[Vec2], &[Vec2]),
        (padded_vectors, padded_scalars): (&mut Vec<Vec2>, &mut Vec<f64>),
    ) {
        let n = now.len() as i64;
        let centre = self.shift.round() as i64;
        let whole = |k: i64| shifted_mismatch(now, before, k.rem_euclid(n) as usize);
        let (mut best, mut best_value) = (centre, f64::INFINITY);
        let (mut low, mut high) = (centre - SEARCH, centre + SEARCH);
        for k in low..=high {
            let value = whole(k);
            if value < best_value {
                (best, best_value) = (k, value);
            }
        }
        // Downhill past the window's edge: a fast wave, or a fit starting from rest.
        while (best == low || best == high) && high - low < n {
            let next = if best == low { low - 1 } else { high + 1 };
            (low, high) = (low.min(next), high.max(next));
            let value = whole(next);
            if value >= best_value {
                break;
            }
            (best, best_value) = (next, value);
        }
        let sigma = best as f64 + vertex_of_parabola(whole(best - 1), best_value, whole(best + 1));
        let step = 0.25;
        self.turning.resize(before.len(), 0.0);
        let values = [sigma - step, sigma, sigma + step].map(|s| {
            shift_periodic(before, s, &mut self.turning, padded_scalars);
            squared_distance(now, &self.turning)
        });
        let sigma = sigma + step * vertex_of_parabola(values[0], values[1], values[2]);
        self.shift = sigma;
        self.angle = self.rotation(latest, previous, sigma, padded_vectors);
    }

    /// The `θ` that minimises `|latest − R(θ) S_s previous|`.
    fn rotation(
        &mut self,
        latest: &[Vec2],
        previous: &[Vec2],
        s: f64,
        padded: &mut Vec<Vec2>,
    ) -> f64 {
        self.scratch.resize(previous.len(), Vec2::zeros());
        shift_periodic(previous, s, &mut self.scratch, padded);
        let (mut dot, mut turn) = (0.0, 0.0);
        for (a, b) in latest.iter().zip(&self.scratch) {
            dot += a.dot(b);
            turn += cross(*b, *a);
        }
        turn.atan2(dot)
    }

    /// `out = (R(θ) S_σ)^steps z`: velocities `steps` steps on in the moving frame.
    fn advance_vectors(&self, z: &[Vec2], steps: f64, out: &mut [Vec2], padded: &mut Vec<Vec2>) {
        shift_periodic(z, steps * self.shift, out, padded);
        let (sin, cos) = (steps * self.angle).sin_cos();
        for v in out.iter_mut() {
            *v = Vec2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y);
        }
    }

    /// `out = S_σ^steps z`: values per edge (multipliers) `steps` steps on.
    fn advance_scalars(&self, z: &[f64], steps: f64, out: &mut [f64], padded: &mut Vec<f64>) {
        shift_periodic(z, steps * self.shift, out, padded);
    }
}

/// Steps between two fits of the travelling frame: the wave's speed and rotation change
/// slowly, and the small errors of a frame fitted a few steps before make the aligned
/// history drift smoothly, which the extrapolation follows (the reference problem takes
/// the same Newton iterations with a fit every step, at 128 vertices and at 1024).
const FIT_INTERVAL: usize = 8;

/// The predictor in the moving frame: the aligned history `B_j = (R(θ) S_σ)^j V_{n−j}`
/// (and `S_σ^j λ_{n−j}` for the multipliers) extrapolated to the next step in the frame of
/// the latest, then moved on by one step.
#[derive(Clone, Debug)]
pub(in crate::integrator) struct MovingPredictor {
    frame: TravellingFrame,
    /// Predictions since the frame was last fitted (`None`: not fitted).
    since_fit: Option<usize>,
    /// `B_j` for j = 1 … (the latest step, j = 0, is its own frame: slot 0 is unused).
    aligned: Vec<Vec<Vec2>>,
    aligned_multipliers: Vec<Vec<f64>>,
    ahead: Vec<Vec2>,
    ahead_multipliers: Vec<f64>,
    padded: (Vec<Vec2>, Vec<f64>),
    /// Positions at the start of the last step, and the turning angles then and now.
    before: Vec<Vec2>,
    turning: (Vec<f64>, Vec<f64>),
}

impl MovingPredictor {
    /// A predictor for a ring of `vertices` vertices and `edges` multipliers.
    pub fn new(vertices: usize, edges: usize) -> Self {
        Self {
            frame: TravellingFrame::default(),
            since_fit: None,
            aligned: vec![vec![Vec2::zeros(); vertices]; HISTORY],
            aligned_multipliers: vec![vec![0.0; edges]; HISTORY],
            ahead: vec![Vec2::zeros(); vertices],
            ahead_multipliers: vec![0.0; edges],
            padded: (Vec::new(), Vec::new()),
            before: vec![Vec2::zeros(); vertices],
            turning: (vec![0.0; vertices], vec![0.0; vertices]),
        }
    }

    /// Forgets the fitted motion.
    pub fn forget(&mut self) {
        self.frame.forget();
        self.since_fit = None;
    }

    /// Predicts `V` and `λ` from the last steps' (most recent first, at time step `h`) if,
    /// in the moving frame, the latest step would have been predicted better than
    /// `lab_error` (the error of extrapolating along each vertex); returns whether it did.
    /// The frame is fitted to the last two steps every [`FIT_INTERVAL`] predictions, from
    /// the `positions` now and a step before, `positions − h V_{n−1}`.
    #[expect(
        clippy::too_many_arguments,
        reason = "the history, the state and the outputs"
    )]
    pub fn predict(
        &mut self,
        positions: &[Vec2],
        h: f64,
        velocities: &[&[Vec2]],
        multipliers: &[&[f64]],
        lab_error: f64,
        v: &mut [Vec2],
        lambda: &mut [f64],
    ) -> bool {
        let len = velocities.len();
        if len < 3 {
            return false;
        }
        let Self {
            frame,
            since_fit,
            aligned,
            aligned_multipliers,
            ahead,
            ahead_multipliers,
            padded: (padded_vectors, padded_scalars),
            before,
            turning,
        } = self;
        match since_fit {
            Some(count) if *count + 1 < FIT_INTERVAL => *count += 1,
            _ => {
                for ((b, x), v) in before.iter_mut().zip(positions).zip(velocities[0]) {
                    *b = x - v * h;
                }
                turning_angles(positions, &mut turning.0);
                turning_angles(before, &mut turning.1);
                frame.fit(
                    (&turning.0, &turning.1),
                    (velocities[0], velocities[1]),
                    (padded_vectors, padded_scalars),
                );
                *since_fit = Some(0);
            }
        }
        for j in 1..len {
            frame.advance_vectors(velocities[j], j as f64, &mut aligned[j], padded_vectors);
        }
        let columns: [&[Vec2]; HISTORY] = std::array::from_fn(|j| match j {
            0 => velocities[0],
            j if j < len => aligned[j].as_slice(),
            _ => &[],
        });
        let (order, error) = best_order(&columns[..len]);
        let better = error < lab_error;
        if !better {
            return false;
        }
        let weights = EXTRAPOLATION[order];
        extrapolate(&columns[..order], weights, ahead);
        frame.advance_vectors(ahead, 1.0, v, padded_vectors);
        for j in 1..order {
            let aligned = &mut aligned_multipliers[j];
            frame.advance_scalars(multipliers[j], j as f64, aligned, padded_scalars);
        }
        let columns: [&[f64]; HISTORY] = std::array::from_fn(|j| match j {
            0 => multipliers[0],
            j if j < order => aligned_multipliers[j].as_slice(),
            _ => &[],
        });
        extrapolate(&columns[..order], weights, ahead_multipliers);
        frame.advance_scalars(ahead_multipliers, 1.0, lambda, padded_scalars);
        true
    }
}

/// `Σ_i (now_i − before_{i−k})²` on periodic sequences: how far `now` is from `before`
/// moved on by `k` places.
pub(in crate::integrator) fn shifted_mismatch(now: &[f64], before: &[f64], k: usize) -> f64 {
    // now[i] against before[i − k]: the first k against the last k.
    let (first, rest) = now.split_at(k);
    let (head, tail) = before.split_at(before.len() - k);
    squared_distance(first, tail) + squared_distance(rest, head)
}

/// `Σ_i (a_i − b_i)²`.
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| (a - b) * (a - b)).sum()
}

/// The turning angle at each vertex of a closed polygon.
fn turning_angles(x: &[Vec2], out: &mut [f64]) {
    let n = x.len();
    for (i, phi) in out.iter_mut().enumerate() {
        let (before, after) = (x[(i + n - 1) % n], x[(i + 1) % n]);
        *phi = turning_angle(x[i] - before, after - x[i]);
    }
}

/// The offset in `[−1/2, 1/2]` of the vertex of the parabola through `(−1, a)`, `(0, b)`,
/// `(1, c)` (0 if it has none there).
fn vertex_of_parabola(a: f64, b: f64, c: f64) -> f64 {
    let curvature = a - 2.0 * b + c;
    if curvature > 0.0 {
        (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// The barycentric weights of the Lagrange nodes `m_a = a − POINTS/2`,
/// `c_a = 1 / Π_{b≠a} (m_a − m_b)`.
const BARYCENTRIC: [f64; POINTS] = {
    let mut c = [0.0; POINTS];
    let mut a = 0;
    while a < POINTS {
        let mut product = 1.0;
        let mut b = 0;
        while b < POINTS {
            if b != a {
                product *= a as f64 - b as f64;
            }
            b += 1;
        }
        c[a] = 1.0 / product;
        a += 1;
    }
    c
};

/// `out_i = z(i − s)` on a periodic sequence, by Lagrange interpolation through the
/// [`POINTS`] nearest values (`padded` is scratch: `z` with its first values repeated
/// after its end, so that every stencil is contiguous).
fn shift_periodic<T>(z: &[T], s: f64, out: &mut [T], padded: &mut Vec<T>)
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let n = z.len();
    let whole = s.floor();
    let x = whole - s; // in [−1, 0]: the point between nodes −1 and 0 of i − ⌊s⌋
    // Nodes m = −POINTS/2 … POINTS/2 − 1 relative to i − ⌊s⌋.
    let first = -(POINTS as i64 / 2);
    let node = |a: usize| (first + a as i64) as f64;
    // (x is −1 when s is a whole number less a rounding error.)
    let weights: [f64; POINTS] = if let Some(at) = (0..POINTS).find(|&a| x == node(a)) {
        std::array::from_fn(|a| if a == at { 1.0 } else { 0.0 })
    } else {
        // Barycentric form: w_a = c_a ℓ(x) / (x − m_a), ℓ(x) = Π_b (x − m_b).
        let l: f64 = (0..POINTS).map(|b| x - node(b)).product();
        std::array::from_fn(|a| BARYCENTRIC[a] * l / (x - node(a)))
    };
    padded.clear();
    padded.extend_from_slice(z);
    padded.extend((0..POINTS).map(|a| z[a % n]));
    let start = (first - whole as i64).rem_euclid(n as i64) as usize;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { add_taps_avx2(&weights, start, padded, out) };
    }
    add_taps(&weights, start, padded, out);
}

/// [`add_taps`] compiled for AVX2 (the same operations, four lanes wide).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn add_taps_avx2<T>(weights: &[f64; POINTS], start: usize, padded: &[T], out: &mut [T])
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    add_taps(weights, start, padded, out);
}

/// `out_i = Σ_a w_a padded[(i + start) mod n + a]`, tap by tap: every pass a contiguous
/// multiply-add over the values, which vectorises.
#[inline(always)]
fn add_taps<T>(weights: &[f64; POINTS], start: usize, padded: &[T], out: &mut [T])
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let n = out.len();
    let (before_wrap, after_wrap) = out.split_at_mut(n - start);
    for (a, &w) in weights.iter().enumerate() {
        let (first, second) = (&padded[start + a..n + a], &padded[a..start + a]);
        if a == 0 {
            for (o, &v) in before_wrap.iter_mut().zip(first) {
                *o = v * w;
            }
            for (o, &v) in after_wrap.iter_mut().zip(second) {
                *o = v * w;
            }
        } else {
            for (o, &v) in before_wrap.iter_mut().zip(first) {
                *o = *o + v * w;
            }
            for (o, &v) in after_wrap.iter_mut().zip(second) {
                *o = *o + v * w;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth periodic pattern of vectors with a few harmonics.
    fn pattern(n: usize, at: f64) -> Vec2 {
        let t = std::f64::consts::TAU * at / n as f64;
        Vec2::new(
            t.cos() + 0.3 * (3.0 * t).sin(),
            (2.0 * t).sin() - 0.2 * (5.0 * t).cos(),
        )
    }

    #[test]
    fn shifting_interpolates_a_smooth_periodic_pattern() {
        let n = 128;
        let z: Vec<Vec2> = (0..n).map(|i| pattern(n, i as f64)).collect();
        let mut out = vec![Vec2::zeros(); n];
        for s in [0.0, 0.3, 1.0, -2.7, 40.5, 130.25, -3.2e-17, 5.0 - 1e-16] {
            shift_periodic(&z, s, &mut out, &mut Vec::new());
            assert!(
                out.iter().all(|v| v.iter().all(|c| c.is_finite())),
                "shift {s}"
            );
            let error = (0..n)
                .map(|i| (out[i] - pattern(n, i as f64 - s)).amax())
                .fold(0.0, f64::max);
            assert!(error < 1e-9, "shift {s}: error {error:e}");
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_taps_compute_exactly_the_portable_result() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let n = 77;
        let padded: Vec<Vec2> = (0..n + POINTS)
            .map(|i| pattern(n, 1.3 * i as f64))
            .collect();
        let weights: [f64; POINTS] = std::array::from_fn(|a| 0.1 * a as f64 - 0.37);
        for start in [0, 5, n - 1] {
            let (mut portable, mut avx2) = (vec![Vec2::zeros(); n], vec![Vec2::zeros(); n]);
            add_taps(&weights, start, &padded, &mut portable);
            // SAFETY: the CPU has AVX2, checked above.
            unsafe { add_taps_avx2(&weights, start, &padded, &mut avx2) };
            assert_eq!(portable, avx2, "start {start}");
        }
    }

    #[test]
    fn the_fit_finds_the_shift_and_turn_of_a_moving_pattern() {
        let n = 128;
        let previous: Vec<Vec2> = (0..n).map(|i| pattern(n, i as f64)).collect();
        for (sigma, theta) in [(1.62, 0.047), (-3.3, -0.2), (0.0, 0.0)] {
            let (sin, cos) = f64::sin_cos(theta);
            let latest: Vec<Vec2> = (0..n)
                .map(|i| {
                    let v = pattern(n, i as f64 - sigma);
                    Vec2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y)
                })
                .collect();
            // A shape pattern moving with the velocities.
            let shape = |at: f64| pattern(n, at).dot(&Vec2::new(0.05, 0.02));
            let before: Vec<f64> = (0..n).map(|i| shape(i as f64)).collect();
            let now: Vec<f64> = (0..n).map(|i| shape(i as f64 - sigma)).collect();
            let mut frame = TravellingFrame::default();
            frame.fit(
                (&now, &before),
                (&latest, &previous),
                (&mut Vec::new(), &mut Vec::new()),
            );
            assert!(
                (frame.shift - sigma).abs() < 1e-3,
                "{} vs {sigma}",
                frame.shift
            );
            assert!(
                (frame.angle - theta).abs() < 1e-6,
                "{} vs {theta}",
                frame.angle
            );
            let mut predicted = vec![Vec2::zeros(); n];
            frame.advance_vectors(&previous, 1.0, &mut predicted, &mut Vec::new());
            let error = (0..n)
                .map(|i| (predicted[i] - latest[i]).amax())
                .fold(0.0, f64::max);
            assert!(error < 1e-6, "{error:e}");
        }
    }
}
