//! The sparse Newton (KKT) matrix of a step: assembly from triplets into a fixed
//! sparsity pattern, and LU factorisation and solves.
//!
//! Two factorisations, chosen from the pattern:
//! - **band LU** ([`BandLu`]): with the unknowns ordered along the rod (a
//!   [`BandLayout`]) a rod's matrix is banded. Linear in N, allocation-free, and the
//!   faster of the two;
//! - **general sparse LU** (faer, supernodal): whenever the pattern is not banded
//!   (self-contact couples distant vertices) or no layout is given (gauge rows).
//!
//! The pattern is analysed once and reused for as long as the triplets arrive with the
//! same indices in the same order; refilling values and refactorising then costs no
//! symbolic work.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::lu::{
    LuRef, LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par};

use super::StepError;
use super::banded::BandLu;

/// Widest band (sub- or super-diagonals) factorised by the band LU: a ring's matrix
/// has about `6 (JACOBIAN_BAND + 1)` (see `forces::JACOBIAN_BAND` and the ring's
/// zig-zag ordering in `integrator::step`).
const MAX_BANDWIDTH: usize = 32;

/// An ordering of the unknowns under which the matrix is banded: `order[i]` is the
/// position of unknown `i`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct BandLayout {
    pub order: Vec<usize>,
}

/// A square sparse matrix assembled from triplets, with its LU factorisation.
#[derive(Debug, Default)]
pub(crate) struct KktSolver {
    size: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    layout: Option<BandLayout>,
    backend: Option<Backend>,
    /// The size and triplet positions `backend` was built for.
    built_for: (usize, Vec<usize>, Vec<usize>),
    factorized: bool,
    /// Right-hand side in the banded ordering.
    permuted: Vec<f64>,
}

/// The factorisation of the current pattern.
#[derive(Debug)]
enum Backend {
    Band {
        /// Storage index of each triplet.
        slots: Vec<usize>,
        lu: BandLu,
    },
    Sparse {
        pattern: Pattern,
        numeric: Box<NumericLu<usize, f64>>,
    },
}

struct Pattern {
    matrix: SparseColMat<usize, f64>,
    /// Position of each triplet in the matrix's value array.
    slots: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    scratch: MemBuffer,
}

impl Pattern {
    /// The position in the value array of each entry `(rows[k], cols[k])`, if every one
    /// is in the pattern.
    fn slots_of(&self, rows: &[usize], cols: &[usize]) -> Option<Vec<usize>> {
        let col_ptr = self.matrix.symbolic().col_ptr();
        let row_idx = self.matrix.symbolic().row_idx();
        rows.iter()
            .zip(cols)
            .map(|(&row, &col)| {
                let start = col_ptr[col];
                row_idx[start..col_ptr[col + 1]]
                    .binary_search(&row)
                    .ok()
                    .map(|k| start + k)
            })
            .collect()
    }

    /// Its entries `(row, col)`.
    fn entries(&self) -> Vec<(usize, usize)> {
        let col_ptr = self.matrix.symbolic().col_ptr();
        let row_idx = self.matrix.symbolic().row_idx();
        (0..col_ptr.len() - 1)
            .flat_map(|col| {
                row_idx[col_ptr[col]..col_ptr[col + 1]]
                    .iter()
                    .map(move |&r| (r, col))
            })
            .collect()
    }
}

impl std::fmt::Debug for Pattern {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pattern")
            .field("nnz", &self.slots.len())
            .finish()
    }
}

impl KktSolver {
    /// A solver that factorises with the banded solver under `layout` when the pattern
    /// allows it (and with faer otherwise).
    pub fn with_layout(layout: BandLayout) -> Self {
        Self {
            layout: Some(layout),
            ..Self::default()
        }
    }

    /// Starts a new assembly of a `size × size` matrix.
    pub fn begin(&mut self, size: usize) {
        self.size = size;
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
        self.factorized = false;
    }

    /// Adds `value` at `(row, col)`; repeated positions add up.
    #[inline]
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.vals.push(value);
    }

    /// Whether a factorisation is available for solves.
    pub fn is_factorized(&self) -> bool {
        self.factorized
    }

    /// Whether the current pattern is factorised by the banded solver.
    #[cfg(test)]
    pub fn is_banded(&self) -> bool {
        matches!(self.backend, Some(Backend::Band { .. }))
    }

    /// The assembled matrix as a dense one (repeated positions summed).
    #[cfg(test)]
    pub fn dense(&self) -> nalgebra::DMatrix<f64> {
        let mut m = nalgebra::DMatrix::zeros(self.size, self.size);
        for ((&r, &c), &v) in self.rows.iter().zip(&self.cols).zip(&self.vals) {
            m[(r, c)] += v;
        }
        m
    }

    /// Discards the factorisation (the next solve needs a new assembly), and a general
    /// pattern grown over earlier ones, so that what follows depends only on the
    /// matrices from here (a run resumed from a checkpoint starts without either).
    pub fn invalidate(&mut self) {
        self.factorized = false;
        if matches!(self.backend, Some(Backend::Sparse { .. })) {
            self.backend = None;
        }
    }

    /// Factorises the assembled matrix.
    pub fn factorize(&mut self) -> Result<(), StepError> {
        if !self.vals.iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFinite {
                quantity: "Newton matrix",
            });
        }
        let (size, rows, cols) = &self.built_for;
        let fits = self.backend.is_some()
            && *size == self.size
            && *rows == self.rows
            && *cols == self.cols;
        if !fits {
            // A general pattern that holds the new one is kept (contacts come and go
            // between filaments at every step, and its analysis costs several
            // factorisations); one that does not is analysed again with the entries of
            // both, so that it settles on their union.
            let kept = match &mut self.backend {
                Some(Backend::Sparse { pattern, .. }) if *size == self.size => pattern
                    .slots_of(&self.rows, &self.cols)
                    .map(|slots| pattern.slots = slots),
                _ => None,
            };
            if kept.is_none() {
                let previous = match self.backend.take() {
                    Some(Backend::Sparse { pattern, .. }) if *size == self.size => {
                        pattern.entries()
                    }
                    _ => Vec::new(),
                };
                self.backend = Some(match self.band_backend() {
                    Some(band) => band,
                    None => self.sparse_backend(&previous)?,
                });
            }
            self.built_for = (self.size, self.rows.clone(), self.cols.clone());
        }
        match self.backend.as_mut().expect("backend was just built") {
            Backend::Band { slots, lu, .. } => {
                lu.clear();
                for (&slot, &v) in slots.iter().zip(&self.vals) {
                    lu.add(slot, v);
                }
                // Threshold partial pivoting meets an exactly zero pivot only if the matrix is
                // singular.
                lu.factorize().map_err(|k| StepError::SingularMatrix {
                    detail: format!("zero row or pivot at {k} of the band LU"),
                })?;
            }
            Backend::Sparse { pattern, numeric } => factorize_sparse(pattern, numeric, &self.vals)?,
        }
        self.factorized = true;
        Ok(())
    }

    /// Solves `A x = rhs` in place with the current factorisation.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        debug_assert!(self.factorized);
        match self.backend.as_mut().expect("factorize before solving") {
            Backend::Band { lu, .. } => {
                let order = &self
                    .layout
                    .as_ref()
                    .expect("banded backend has a layout")
                    .order;
                self.permuted.resize(rhs.len(), 0.0);
                for (&position, &r) in order.iter().zip(rhs.iter()) {
                    self.permuted[position] = r;
                }
                lu.solve_in_place(&mut self.permuted);
                for (&position, r) in order.iter().zip(rhs.iter_mut()) {
                    *r = self.permuted[position];
                }
            }
            Backend::Sparse { pattern, numeric } => {
                let lu = LuRef::new_unchecked(&pattern.symbolic, numeric);
                let n = rhs.len();
                lu.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(rhs, n, 1),
                    Par::Seq,
                    MemStack::new(&mut pattern.scratch),
                );
            }
        }
    }

    /// The banded backend for the current pattern, if there is a layout and the pattern
    /// is banded under it.
    fn band_backend(&self) -> Option<Backend> {
        let layout = self.layout.as_ref()?;
        if layout.order.len() != self.size {
            return None;
        }
        let (mut kl, mut ku) = (0, 0);
        for (&row, &col) in self.rows.iter().zip(&self.cols) {
            let (r, c) = (layout.order[row], layout.order[col]);
            kl = kl.max(r.saturating_sub(c));
            ku = ku.max(c.saturating_sub(r));
        }
        if kl > MAX_BANDWIDTH || ku > MAX_BANDWIDTH || !BandLu::fits(self.size, kl, ku) {
            return None;
        }
        let lu = BandLu::new(self.size, kl, ku);
        let slots = self
            .rows
            .iter()
            .zip(&self.cols)
            .map(|(&row, &col)| lu.slot(layout.order[row], layout.order[col]))
            .collect::<Option<Vec<_>>>()
            .expect("every entry lies within the measured band");
        Some(Backend::Band { slots, lu })
    }

    /// The general backend for the current pattern and the `also` entries.
    fn sparse_backend(&self, also: &[(usize, usize)]) -> Result<Backend, StepError> {
        Ok(Backend::Sparse {
            pattern: self.build_pattern(also)?,
            numeric: Box::default(),
        })
    }

    fn build_pattern(&self, also: &[(usize, usize)]) -> Result<Pattern, StepError> {
        let triplets: Vec<Triplet<usize, usize, f64>> = self
            .rows
            .iter()
            .zip(&self.cols)
            .map(|(&row, &col)| (row, col))
            .chain(also.iter().copied())
            .map(|(row, col)| Triplet::new(row, col, 0.0))
            .collect();
        let matrix =
            SparseColMat::try_new_from_triplets(self.size, self.size, &triplets).map_err(|e| {
                StepError::SingularMatrix {
                    detail: format!("{e:?}"),
                }
            })?;
        let col_ptr = matrix.symbolic().col_ptr();
        let row_idx = matrix.symbolic().row_idx();
        let slots = self
            .rows
            .iter()
            .zip(&self.cols)
            .map(|(&row, &col)| {
                let start = col_ptr[col];
                start
                    + row_idx[start..col_ptr[col + 1]]
                        .binary_search(&row)
                        .expect("entry in pattern")
            })
            .collect();
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(matrix.symbolic(), params).map_err(|e| {
            StepError::SingularMatrix {
                detail: format!("{e:?}"),
            }
        })?;
        let scratch = MemBuffer::new(StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]));
        Ok(Pattern {
            matrix,
            slots,
            symbolic,
            scratch,
        })
    }
}

/// Refills the sparse matrix's values from the triplets and factorises it.
fn factorize_sparse(
    pattern: &mut Pattern,
    numeric: &mut NumericLu<usize, f64>,
    vals: &[f64],
) -> Result<(), StepError> {
    let values = pattern.matrix.val_mut();
    values.fill(0.0);
    for (&slot, &v) in pattern.slots.iter().zip(vals) {
        values[slot] += v;
    }
    pattern
        .symbolic
        .factorize_numeric_lu(
            numeric,
            pattern.matrix.as_ref(),
            Par::Seq,
            MemStack::new(&mut pattern.scratch),
            Default::default(),
        )
        .map_err(|e| StepError::SingularMatrix {
            detail: format!("{e:?}"),
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pentadiagonal test matrix on `n` unknowns, stored in a shuffled numbering:
    /// unknown `shuffle(k)` sits at position `k` of the banded ordering. Its zero first
    /// diagonal entry needs a row exchange.
    fn pentadiagonal(n: usize) -> (Vec<(usize, usize, f64)>, Vec<usize>) {
        let shuffle = |k: usize| (k * 7 + 3) % n;
        let mut triplets = Vec::new();
        for k in 0..n {
            let diagonal = if k == 0 { 0.0 } else { 4.0 + k as f64 * 0.01 };
            triplets.push((shuffle(k), shuffle(k), diagonal));
            for (offset, value) in [(1, -1.0), (2, 0.5)] {
                if k + offset < n {
                    triplets.push((shuffle(k), shuffle(k + offset), value));
                    triplets.push((shuffle(k + offset), shuffle(k), value * 0.9));
                }
            }
        }
        let mut order = vec![0; n];
        for k in 0..n {
            order[shuffle(k)] = k;
        }
        (triplets, order)
    }

    fn solve(kkt: &mut KktSolver, n: usize, triplets: &[(usize, usize, f64)]) -> Vec<f64> {
        kkt.begin(n);
        for &(r, c, v) in triplets {
            kkt.push(r, c, v);
        }
        kkt.factorize().expect("nonsingular");
        let mut x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        kkt.solve_in_place(&mut x);
        x
    }

    fn agree(a: &[f64], b: &[f64]) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }

    #[test]
    fn the_banded_path_solves_what_the_general_one_does() {
        let n = 40;
        let (triplets, order) = pentadiagonal(n);
        let mut general = KktSolver::default();
        let reference = solve(&mut general, n, &triplets);
        assert!(!general.is_banded());
        let mut banded = KktSolver::with_layout(BandLayout { order });
        let x = solve(&mut banded, n, &triplets);
        assert!(banded.is_banded());
        agree(&x, &reference);
    }

    /// One solver, reassembled with the same pattern (new values), then a pattern that
    /// departs from it midway, then one that stops short of it: each solve matches a
    /// solver built afresh for its matrix.
    #[test]
    fn reassembly_follows_or_leaves_the_analysed_pattern() {
        let n = 40;
        let (triplets, order) = pentadiagonal(n);
        let rescaled: Vec<_> = triplets.iter().map(|&(r, c, v)| (r, c, 1.5 * v)).collect();
        let mut departing = triplets.clone();
        departing.insert(triplets.len() / 2, (order[3], order[5], 0.25));
        let mut short = triplets.clone();
        short.truncate(triplets.len() - 2);
        let mut kkt = KktSolver::with_layout(BandLayout {
            order: order.clone(),
        });
        for case in [&triplets, &rescaled, &departing, &short, &triplets] {
            let mut fresh = KktSolver::with_layout(BandLayout {
                order: order.clone(),
            });
            agree(&solve(&mut kkt, n, case), &solve(&mut fresh, n, case));
            assert!(kkt.is_banded());
        }
    }

    #[test]
    fn a_pattern_outside_the_band_falls_back_to_the_general_solver() {
        let n = 100;
        let (mut triplets, order) = pentadiagonal(n);
        let unknown_at = |k: usize| order.iter().position(|&p| p == k).expect("a position");
        triplets.push((unknown_at(0), unknown_at(n / 2), 0.1));
        let reference = solve(&mut KktSolver::default(), n, &triplets);
        let mut kkt = KktSolver::with_layout(BandLayout { order });
        let x = solve(&mut kkt, n, &triplets);
        assert!(!kkt.is_banded());
        agree(&x, &reference);
    }
}
