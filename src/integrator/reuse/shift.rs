//! Reusing a ring's or a periodic filament's factorisation under the cyclic shift by which
//! a travelling wave has moved since.

use num_complex::Complex64;

use crate::constraints::Support;
use crate::integrator::kkt::KktSolver;
use crate::integrator::predictor::travelling::shifted_mismatch;
use crate::model::Model;
use crate::{Mat2, Vec2};

/// How far (in vertices) a ring's curvature pattern has travelled along it since the
/// matrix was factorised.
///
/// On a uniform ring every force is equivariant under a cyclic shift of the vertices as
/// well as under rotations, so a travelling wave's Newton matrix, in the vertex frames, is
/// nearly the factorised one shifted by the distance the wave has travelled: a lagged
/// factorisation is applied to the residual shifted back by that many vertices (and the
/// correction shifted forward). Without it a saturated wave needs a fresh factorisation
/// every step; with it the factorisation is as good a few hundred steps later, up to
/// the fraction of a vertex an integer shift leaves.
///
/// The shift is the one that best matches the current turning angles to those at the
/// factorisation (least squares), searched near the current shift, near where last
/// step's drift predicts it, and near where the phase of the pattern's dominant Fourier
/// mode puts it (which finds fast waves on fine rings, that move tens of vertices a
/// step).
///
/// A periodic filament is equivariant under the shift too, with vertex `i − k` seen
/// across the seam where `i < k`: the current vertex `i` is then the factorised vertex
/// `i − k + N` one period back, `x_i = x_{i−k+N} − W`, and its velocity
/// `v_i = v_{i−k+N} − Ẇ`. With that map `T` (a permutation, and `−Ẇ` on the `k` vertices
/// it wraps) the current matrix is `T⁻ᵀ K T⁻¹` and the correction `T K⁻¹ Tᵀ r`: `Tᵀ`
/// shifts the residual back and subtracts the wrapped vertices' residuals, taken out of
/// their frames, from the period's; `T` shifts the solution forward and subtracts the
/// period's velocity from the wrapped vertices'. (The map leaves the energies and the
/// curvature rates alone but not the kinetic energy `½ Σ m v_i²` nor a substrate's drag
/// `β v_i`, which see the velocities themselves: their share of the matrix is only
/// nearly shifted.) A held period does not move: the map is then the permutation alone.
#[derive(Clone, Debug)]
pub(in crate::integrator) struct CyclicShift {
    /// Turning angles of the factorised configuration.
    turning: Vec<f64>,
    /// The current shift `k`: vertex `i` now looks like vertex `i − k` did.
    pub offset: usize,
    /// How far the shift moved in the last step (a travelling wave moves steadily).
    drift: usize,
    /// `e^{−2πi i/N}`.
    unit: Vec<Complex64>,
    /// The factorised pattern's dominant Fourier mode and its coefficient.
    mode: usize,
    coefficient: Complex64,
    /// `Σ_i (φ_i − φ̄)²` of the factorised pattern.
    spread: f64,
    /// A periodic filament's period vector, the entry after the vertices.
    period: PeriodEntry,
}

/// What follows the vertices in the velocity entries, and how a shift treats it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::integrator) enum PeriodEntry {
    /// Nothing: a ring.
    None,
    /// A held period (strain control): two entries that the shift leaves alone.
    Held,
    /// A free period, which the wrapped vertices' velocities carry (`v_i = v_{i−k+N} − Ẇ`).
    Free,
}

/// Shifts tried on either side of each candidate.
const SHIFT_SEARCH: usize = 4;

/// Fourier modes considered for the dominant one.
const SHIFT_MODES: usize = 8;

impl CyclicShift {
    /// Whether `model` is a ring or a periodic filament that shifts leave unchanged: every
    /// vertex free, all rest edge lengths equal, no gauge rows.
    pub fn applies(model: &Model, gauge: usize) -> bool {
        let rod = &model.rod;
        let polyline = rod.polyline();
        let lengths = &rod.rest.edge_lengths;
        let Some(&first) = lengths.first() else {
            return false;
        };
        gauge == 0
            && polyline.is_cyclic()
            && polyline.filaments() == 1
            && polyline
                .vertices_of(&model.supports)
                .iter()
                .all(|s| *s == Support::Free)
            && lengths.iter().all(|l| (l - first).abs() <= 1e-9 * first)
    }

    /// A shift for `n` vertices, of a ring or a periodic filament with its `period`.
    pub fn new(n: usize, period: PeriodEntry) -> Self {
        let unit = (0..n)
            .map(|i| Complex64::from_polar(1.0, -std::f64::consts::TAU * i as f64 / n as f64))
            .collect();
        Self {
            turning: vec![0.0; n],
            offset: 0,
            drift: 0,
            unit,
            mode: 1,
            coefficient: Complex64::ZERO,
            spread: 0.0,
            period,
        }
    }

    /// The Fourier coefficient `Σ_i φ_i e^{−2πi m i/N}` of `turning`.
    fn fourier(&self, turning: &[f64], mode: usize) -> Complex64 {
        let n = turning.len();
        turning
            .iter()
            .enumerate()
            .map(|(i, phi)| self.unit[i * mode % n] * phi)
            .sum()
    }

    /// Forgets the shift and its drift (with the factorisation).
    pub fn forget(&mut self) {
        self.offset = 0;
        self.drift = 0;
    }

    /// A factorisation at the configuration with turning angles `turning`.
    pub fn factorized(&mut self, turning: &[f64]) {
        self.turning.copy_from_slice(turning);
        self.offset = 0;
        let n = turning.len();
        let mean = turning.iter().sum::<f64>() / n as f64;
        self.spread = turning.iter().map(|phi| (phi - mean) * (phi - mean)).sum();
        (self.mode, self.coefficient) = (1..=SHIFT_MODES.min(n / 4))
            .map(|m| (m, self.fourier(turning, m)))
            .max_by(|a, b| a.1.norm_sqr().total_cmp(&b.1.norm_sqr()))
            .unwrap_or((1, Complex64::ZERO));
    }

    /// Least-squares mismatch of `turning` against the factorised pattern shifted by `k`.
    fn mismatch(&self, turning: &[f64], k: usize) -> f64 {
        shifted_mismatch(turning, &self.turning, k)
    }

    /// Updates `best` (shift, mismatch) with the shifts within [`SHIFT_SEARCH`] of `centre`.
    fn search(&self, turning: &[f64], centre: usize, best: &mut (usize, f64)) {
        let n = turning.len();
        for k in (0..=2 * SHIFT_SEARCH).map(|d| (centre + n + d - SHIFT_SEARCH) % n) {
            let m = self.mismatch(turning, k);
            if m < best.1 {
                *best = (k, m);
            }
        }
    }

    /// Moves the shift to the best match of `turning` near the current shift and the one
    /// the last step's drift predicts or, failing those, near the dominant mode's phase —
    /// if it matches clearly better than the current one.
    pub fn follow(&mut self, turning: &[f64]) {
        let n = turning.len();
        let current = self.mismatch(turning, self.offset);
        let mut best = (self.offset, current);
        let predicted = (self.offset + self.drift) % n;
        self.search(turning, self.offset, &mut best);
        if predicted != self.offset {
            self.search(turning, predicted, &mut best);
        }
        let distance = |a: usize, b: usize| ((a + n - b) % n).min((b + n - a) % n);
        let at_edge =
            distance(best.0, self.offset).min(distance(best.0, predicted)) == SHIFT_SEARCH;
        let lost = best.1 >= 0.5 * current && current > 0.25 * self.spread;
        if at_edge || lost {
            // Further than the windows reach (a fast wave on a fine ring), or lost: the
            // phase of the dominant mode. φ(i) = φ_f(i − k) multiplies its coefficient by
            // e^{−2πi m k/N}, which fixes k up to multiples of N/m.
            let theta = (self.coefficient * self.fourier(turning, self.mode).conj()).arg();
            let m = self.mode as f64;
            for j in 0..self.mode {
                let k = (theta / std::f64::consts::TAU + j as f64) * n as f64 / m;
                let centre = (k.round() as isize).rem_euclid(n as isize) as usize;
                self.search(turning, centre, &mut best);
            }
        }
        if best.1 < 0.5 * current {
            self.drift = (best.0 + n - self.offset) % n;
            self.offset = best.0;
        } else {
            self.drift = 0;
        }
    }

    /// Solves with the factorised matrix shifted by the current offset: `r` (vertex-major
    /// velocities in the vertex `frames`, a periodic filament's period after them, then
    /// one multiplier per edge) is shifted back (`r_i` to `i − k`), solved, and shifted
    /// forward; with a free period through the map `T` of [`CyclicShift`].
    pub fn solve(&self, kkt: &mut KktSolver, r: &mut [f64], frames: &[Mat2]) {
        let (k, n) = (self.offset, self.turning.len());
        let period = 2 * n;
        let entries = period
            + if self.period == PeriodEntry::None {
                0
            } else {
                2
            };
        let free = self.period == PeriodEntry::Free;
        if free {
            // The period's x (its frame is the lab's; its y is held).
            r[period] -= (0..k).map(|i| (frames[i] * local(r, i)).x).sum::<f64>();
        }
        {
            let (velocities, multipliers) = r.split_at_mut(entries);
            velocities[..period].rotate_left(2 * k);
            multipliers.rotate_left(k);
        }
        kkt.solve_in_place(r);
        let (velocities, multipliers) = r.split_at_mut(entries);
        velocities[..period].rotate_right(2 * k);
        multipliers.rotate_right(k);
        if free {
            let rate = Vec2::new(velocities[period], 0.0);
            for (i, frame) in frames[..k].iter().enumerate() {
                let v = local(velocities, i) - frame.transpose() * rate;
                (velocities[2 * i], velocities[2 * i + 1]) = (v.x, v.y);
            }
        }
    }
}

/// Vertex `i`'s two entries of `r`.
fn local(r: &[f64], i: usize) -> Vec2 {
    Vec2::new(r[2 * i], r[2 * i + 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The matrix of `size` with the given entries, factorised, and as a dense matrix.
    fn factorized(
        size: usize,
        entry: impl Fn(usize, usize) -> f64,
    ) -> (KktSolver, nalgebra::DMatrix<f64>) {
        let mut kkt = KktSolver::default();
        kkt.begin(size);
        let dense = nalgebra::DMatrix::from_fn(size, size, entry);
        for r in 0..size {
            for c in 0..size {
                if dense[(r, c)] != 0.0 {
                    kkt.push(r, c, dense[(r, c)]);
                }
            }
        }
        kkt.factorize().expect("nonsingular");
        (kkt, dense)
    }

    /// A ring's turning-angle pattern (modes 2 and 3) moved by `k` vertices.
    fn pattern(n: usize, k: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let theta = std::f64::consts::TAU * ((i + n - k) % n) as f64 / n as f64;
                std::f64::consts::TAU / n as f64
                    + 0.05 * (2.0 * theta).cos()
                    + 0.02 * (3.0 * theta).sin()
            })
            .collect()
    }

    /// The shift follows a pattern moving a few vertices per step (found near the current
    /// shift, then where its drift predicts it) and finds it after a jump of hundreds of
    /// vertices (from the dominant mode's phase); a pattern that has not moved keeps it.
    #[test]
    fn the_shift_follows_a_travelling_pattern_near_and_far() {
        let n = 1024;
        let mut shift = CyclicShift::new(n, PeriodEntry::None);
        shift.factorized(&pattern(n, 0));
        assert_eq!(shift.mode, 2);
        for k in [3, 9, 15, 15, 221, 227] {
            shift.follow(&pattern(n, k));
            assert_eq!(shift.offset, k);
        }
        shift.forget();
        assert_eq!((shift.offset, shift.drift), (0, 0));
    }

    /// Solving under a shift `k` solves the factorised system for the residual shifted
    /// back by `k` vertices (velocities and edge multipliers alike) and shifts the
    /// solution forward.
    #[test]
    fn the_shifted_solve_is_the_factorised_solve_of_the_shifted_system() {
        let (n, k) = (8, 3);
        let size = 3 * n;
        let entry = |r: usize, c: usize| match r.abs_diff(c) {
            0 => 4.0 + r as f64,
            1 => 0.5 + 0.1 * c as f64,
            5 => -0.3,
            _ => 0.0,
        };
        let (mut kkt, dense) = factorized(size, entry);
        let r: Vec<f64> = (0..size).map(|i| (i as f64 * 0.37).sin()).collect();
        // y_{i − k} = r_i, vertex by vertex (two velocity entries, one multiplier).
        let back = |i: usize| (i + n - k) % n;
        let mut y = nalgebra::DVector::zeros(size);
        for i in 0..n {
            y[2 * back(i)] = r[2 * i];
            y[2 * back(i) + 1] = r[2 * i + 1];
            y[2 * n + back(i)] = r[2 * n + i];
        }
        let x = dense.lu().solve(&y).expect("nonsingular");
        let mut shift = CyclicShift::new(n, PeriodEntry::None);
        shift.offset = k;
        let mut solved = r.clone();
        shift.solve(&mut kkt, &mut solved, &vec![Mat2::identity(); n]);
        for i in 0..n {
            let expected = [x[2 * back(i)], x[2 * back(i) + 1], x[2 * n + back(i)]];
            let got = [solved[2 * i], solved[2 * i + 1], solved[2 * n + i]];
            for (e, g) in expected.iter().zip(got) {
                assert!((e - g).abs() < 1e-12, "vertex {i}: {e} vs {g}");
            }
        }
    }

    /// On a periodic filament the shifted solve is `T K⁻¹ Tᵀ r`, `T` mapping the
    /// factorised velocities (in their frames), period and multipliers to the current
    /// ones: vertex `i` is the factorised `i − k`, the `k` it wraps one period back —
    /// moving with a free period, and not with a held one.
    #[test]
    fn the_periodic_shifted_solve_maps_the_wrapped_vertices_through_the_period() {
        for period in [PeriodEntry::Free, PeriodEntry::Held] {
            periodic_shifted_solve(period);
        }
    }

    fn periodic_shifted_solve(entry_kind: PeriodEntry) {
        let (n, k) = (6, 2);
        let (period, size) = (2 * n, 3 * n + 2);
        let entry = |r: usize, c: usize| match r.abs_diff(c) {
            0 => 5.0 + 0.3 * r as f64,
            1 => 0.4 + 0.1 * c as f64,
            7 => -0.2 + 0.05 * r as f64,
            _ => 0.0,
        };
        let (mut kkt, dense) = factorized(size, entry);
        let frames: Vec<Mat2> = (0..=n)
            .map(|i| {
                let a = if i == n { 0.0 } else { 0.7 * i as f64 - 1.0 };
                Mat2::new(a.cos(), -a.sin(), a.sin(), a.cos())
            })
            .collect();
        let mut t = nalgebra::DMatrix::zeros(size, size);
        for i in 0..n {
            let j = (i + n - k) % n;
            for a in 0..2 {
                t[(2 * i + a, 2 * j + a)] = 1.0;
            }
            if i < k && entry_kind == PeriodEntry::Free {
                let wrapped = frames[i].transpose() * Vec2::x();
                t[(2 * i, period)] = -wrapped.x;
                t[(2 * i + 1, period)] = -wrapped.y;
            }
            t[(period + 2 + i, period + 2 + j)] = 1.0;
        }
        t[(period, period)] = 1.0;
        t[(period + 1, period + 1)] = 1.0;
        let r = nalgebra::DVector::from_fn(size, |i, _| (i as f64 * 0.61).cos());
        let expected = &t
            * dense
                .lu()
                .solve(&(t.transpose() * &r))
                .expect("nonsingular");
        let mut shift = CyclicShift::new(n, entry_kind);
        shift.offset = k;
        let mut solved: Vec<f64> = r.iter().copied().collect();
        shift.solve(&mut kkt, &mut solved, &frames);
        for (i, (e, g)) in expected.iter().zip(&solved).enumerate() {
            assert!(
                (e - g).abs() < 1e-12,
                "{entry_kind:?}: entry {i}: {e} vs {g}"
            );
        }
    }
}
