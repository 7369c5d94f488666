//! The sparse Newton (KKT) matrix of a step: assembly from triplets into a fixed
//! sparsity pattern, and LU factorisation and solves with faer.
//!
//! The pattern (and its symbolic factorisation and fill-reducing ordering) is built once
//! and reused for as long as the triplets arrive with the same indices in the same
//! order; refilling values and refactorising then allocates nothing.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::lu::{
    LuRef, LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par};

use super::StepError;

/// A square sparse matrix assembled from triplets, with its LU factorisation.
#[derive(Debug, Default)]
pub(crate) struct KktSolver {
    size: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    pattern: Option<Pattern>,
    numeric: NumericLu<usize, f64>,
    factorized: bool,
}

struct Pattern {
    size: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    matrix: SparseColMat<usize, f64>,
    /// Position of each triplet in the matrix's value array.
    slots: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    scratch: MemBuffer,
}

impl std::fmt::Debug for Pattern {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pattern")
            .field("size", &self.size)
            .field("nnz", &self.slots.len())
            .finish()
    }
}

impl KktSolver {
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

    /// Discards the factorisation (the next solve needs a new assembly).
    pub fn invalidate(&mut self) {
        self.factorized = false;
    }

    /// Factorises the assembled matrix.
    pub fn factorize(&mut self) -> Result<(), StepError> {
        let reusable = self
            .pattern
            .as_ref()
            .is_some_and(|p| p.size == self.size && p.rows == self.rows && p.cols == self.cols);
        if !reusable {
            self.pattern = Some(self.build_pattern()?);
        }
        let pattern = self.pattern.as_mut().expect("pattern was just built");
        let values = pattern.matrix.val_mut();
        values.fill(0.0);
        for (&slot, &v) in pattern.slots.iter().zip(&self.vals) {
            values[slot] += v;
        }
        if !values.iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFinite {
                quantity: "Newton matrix",
            });
        }
        pattern
            .symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                pattern.matrix.as_ref(),
                Par::Seq,
                MemStack::new(&mut pattern.scratch),
                Default::default(),
            )
            .map_err(|e| StepError::SingularMatrix {
                detail: format!("{e:?}"),
            })?;
        self.factorized = true;
        Ok(())
    }

    /// Solves `A x = rhs` in place with the current factorisation.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let pattern = self.pattern.as_mut().expect("factorize before solving");
        debug_assert!(self.factorized);
        let lu = LuRef::new_unchecked(&pattern.symbolic, &self.numeric);
        let n = rhs.len();
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut pattern.scratch),
        );
    }

    fn build_pattern(&self) -> Result<Pattern, StepError> {
        let triplets: Vec<Triplet<usize, usize, f64>> = self
            .rows
            .iter()
            .zip(&self.cols)
            .map(|(&row, &col)| Triplet::new(row, col, 0.0))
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
            size: self.size,
            rows: self.rows.clone(),
            cols: self.cols.clone(),
            matrix,
            slots,
            symbolic,
            scratch,
        })
    }
}
