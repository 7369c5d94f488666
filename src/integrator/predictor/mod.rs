//! Polynomial extrapolation of the Newton unknowns from the last steps (the predictor of
//! step 1, see [`super::Integrator`]), and the choice of its order; the frame of a
//! travelling wave, in which it also extrapolates, in [`travelling`].

use crate::Vec2;

pub(super) mod travelling;

/// Number of past midpoint velocities kept for the predictor.
pub(in crate::integrator) const HISTORY: usize = 6;

/// Weights of the polynomial extrapolation through the last k values (most recent first),
/// for k = 0 … 5.
pub(in crate::integrator) const EXTRAPOLATION: [&[f64]; HISTORY] = [
    &[],
    &[1.0],
    &[2.0, -1.0],
    &[3.0, -3.0, 1.0],
    &[4.0, -6.0, 4.0, -1.0],
    &[5.0, -10.0, 10.0, -5.0, 1.0],
];

/// The extrapolation order for the next step and the error it would have made: the
/// order (1 … 5) that would best have predicted the latest value (`columns[0]`, most
/// recent first) from those before it, or all the history there is while it is too short
/// to compare (error ∞). High orders win on smooth motion; low ones where stiff modes
/// ring, which the large weights of high orders amplify.
pub(in crate::integrator) fn best_order(columns: &[&[Vec2]]) -> (usize, f64) {
    let error = match columns.len() {
        len @ 0..=2 => return (len, f64::INFINITY),
        3 => backward_differences::<3>(columns),
        4 => backward_differences::<4>(columns),
        5 => backward_differences::<5>(columns),
        _ => backward_differences::<HISTORY>(columns),
    };
    (1..columns.len())
        .map(|k| (k, error[k]))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("at least one order")
}

/// The largest k-th backward difference at the latest value (k = 1 … L − 1) over the
/// vertices. (Order k predicts the latest value from the k before it with binomial
/// weights, so its error is that difference.) The history's length is a constant here,
/// so that the difference table unrolls; the largest magnitudes are kept per component
/// and compared only at the end.
fn backward_differences<const L: usize>(columns: &[&[Vec2]]) -> [f64; HISTORY] {
    let n = columns[0].len();
    // Cut to one length, so that indexing needs no bounds checks.
    let columns: [&[Vec2]; L] = std::array::from_fn(|j| &columns[j][..n]);
    let mut largest = [Vec2::zeros(); HISTORY];
    #[expect(clippy::needless_range_loop, reason = "vertex i of every column")]
    for i in 0..n {
        let mut d: [Vec2; L] = std::array::from_fn(|j| columns[j][i]);
        for (k, largest) in largest.iter_mut().enumerate().take(L).skip(1) {
            for j in 0..L - k {
                d[j] -= d[j + 1];
            }
            *largest = largest.sup(&d[0].abs());
        }
    }
    largest.map(|v| v.max())
}

/// `out = Σ_j weights_j columns_j` (the extrapolation with `EXTRAPOLATION[k]`).
pub(in crate::integrator) fn extrapolate<T>(columns: &[&[T]], weights: &[f64], out: &mut [T])
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::AddAssign,
{
    let Some((latest, earlier)) = columns.split_first() else {
        return;
    };
    for (o, &past) in out.iter_mut().zip(latest.iter()) {
        *o = past * weights[0];
    }
    for (column, &w) in earlier.iter().zip(&weights[1..]) {
        for (o, &past) in out.iter_mut().zip(column.iter()) {
            *o += past * w;
        }
    }
}
