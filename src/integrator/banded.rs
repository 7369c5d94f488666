//! LU factorisation of a *bordered band* matrix, the shape of a rod's Newton matrix
//! once its unknowns are ordered vertex by vertex:
//!
//! ```text
//!     A = [ A₁₁  A₁₂ ]    A₁₁ (n₁ × n₁) banded, kl sub- and ku super-diagonals;
//!         [ A₂₁  A₂₂ ]    the border (n_b rows and columns) dense.
//! ```
//!
//! A ring's periodic coupling and the overdamped gauge rows live in the border. Block
//! elimination: `A₁₁ = P L U` by banded Gaussian elimination with partial pivoting (the
//! LAPACK `gbtf2` scheme: U gains kl extra super-diagonals), `W = A₁₁⁻¹ A₁₂`, and the
//! Schur complement `S = A₂₂ − A₂₁ W` factorised densely. Factorising costs
//! `O(n₁ kl (kl + ku) + n₁ n_b (kl + ku + n_b))` and a solve `O(n₁ (kl + ku + n_b))`:
//! linear in the rod's length. All storage is allocated when the pattern is set, so
//! refactorising allocates nothing.

/// Where an entry `(row, col)` of the bordered matrix is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Slot {
    /// In the band of `A₁₁`.
    Band(usize),
    /// In `A₁₂` (then `W`), column-major `n₁ × n_b`.
    Right(usize),
    /// In `A₂₁`, row-major `n_b × n₁`.
    Below(usize),
    /// In `A₂₂` (then `S`), row-major `n_b × n_b`.
    Corner(usize),
}

/// A bordered band matrix and, after [`factorize`](Self::factorize), its LU factors.
#[derive(Clone, Debug, Default)]
pub(crate) struct BorderedBandLu {
    /// Size of the banded block.
    n1: usize,
    /// Size of the border.
    nb: usize,
    kl: usize,
    ku: usize,
    /// Leading dimension of the band storage, `2 kl + ku + 1`.
    ldab: usize,
    /// `A₁₁` in LAPACK band storage (`ab[kl + ku + i − j + j·ldab] = A[i, j]`), then its
    /// LU factors.
    ab: Vec<f64>,
    pivots: Vec<usize>,
    /// `A₁₂`, then `W = A₁₁⁻¹ A₁₂`.
    right: Vec<f64>,
    below: Vec<f64>,
    /// `A₂₂`, then the LU factors of `S`.
    corner: Vec<f64>,
    corner_pivots: Vec<usize>,
}

impl BorderedBandLu {
    /// A zero matrix with a banded block of size `n1` (`kl` sub- and `ku`
    /// super-diagonals) and a border of size `nb`.
    pub fn new(n1: usize, nb: usize, kl: usize, ku: usize) -> Self {
        let ldab = 2 * kl + ku + 1;
        Self {
            n1,
            nb,
            kl,
            ku,
            ldab,
            ab: vec![0.0; ldab * n1],
            pivots: vec![0; n1],
            right: vec![0.0; n1 * nb],
            below: vec![0.0; nb * n1],
            corner: vec![0.0; nb * nb],
            corner_pivots: vec![0; nb],
        }
    }

    /// Size of the whole matrix.
    pub fn size(&self) -> usize {
        self.n1 + self.nb
    }

    /// The storage of entry `(row, col)`, or `None` if it lies outside the band.
    pub fn slot(&self, row: usize, col: usize) -> Option<Slot> {
        let (n1, nb) = (self.n1, self.nb);
        match (row < n1, col < n1) {
            (true, true) => (row + self.ku >= col && row <= col + self.kl)
                .then(|| Slot::Band(self.band_index(row, col))),
            (true, false) => Some(Slot::Right(row + (col - n1) * n1)),
            (false, true) => Some(Slot::Below((row - n1) * n1 + col)),
            (false, false) => Some(Slot::Corner((row - n1) * nb + col - n1)),
        }
    }

    /// Sets every entry to zero (before refilling).
    pub fn clear(&mut self) {
        self.ab.fill(0.0);
        self.right.fill(0.0);
        self.below.fill(0.0);
        self.corner.fill(0.0);
    }

    /// Adds `value` to the entry stored at `slot`.
    #[inline]
    pub fn add(&mut self, slot: Slot, value: f64) {
        match slot {
            Slot::Band(k) => self.ab[k] += value,
            Slot::Right(k) => self.right[k] += value,
            Slot::Below(k) => self.below[k] += value,
            Slot::Corner(k) => self.corner[k] += value,
        }
    }

    #[inline]
    fn band_index(&self, row: usize, col: usize) -> usize {
        self.kl + self.ku + row + col * (self.ldab - 1)
    }

    /// Factorises the matrix in place. Fails with the index of a zero pivot.
    pub fn factorize(&mut self) -> Result<(), usize> {
        self.factorize_band()?;
        // W = A₁₁⁻¹ A₁₂, column by column.
        let mut right = std::mem::take(&mut self.right);
        for column in right.chunks_exact_mut(self.n1.max(1)).take(self.nb) {
            self.solve_band(column);
        }
        self.right = right;
        // S = A₂₂ − A₂₁ W.
        let (n1, nb) = (self.n1, self.nb);
        for i in 0..nb {
            let below = &self.below[i * n1..(i + 1) * n1];
            for j in 0..nb {
                let w = &self.right[j * n1..(j + 1) * n1];
                let dot: f64 = below.iter().zip(w).map(|(a, b)| a * b).sum();
                self.corner[i * nb + j] -= dot;
            }
        }
        dense_lu(&mut self.corner, nb, &mut self.corner_pivots).map_err(|k| n1 + k)
    }

    /// Solves `A x = b` in place with the factors.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n1, nb) = (self.n1, self.nb);
        let (top, border) = b.split_at_mut(n1);
        self.solve_band(top);
        if nb == 0 {
            return;
        }
        for (i, t) in border.iter_mut().enumerate() {
            let below = &self.below[i * n1..(i + 1) * n1];
            *t -= below
                .iter()
                .zip(top.iter())
                .map(|(a, y)| a * y)
                .sum::<f64>();
        }
        dense_solve(&self.corner, nb, &self.corner_pivots, border);
        for (j, &xj) in border.iter().enumerate() {
            let w = &self.right[j * n1..(j + 1) * n1];
            for (y, wk) in top.iter_mut().zip(w) {
                *y -= wk * xj;
            }
        }
    }

    /// Banded Gaussian elimination with partial pivoting of `A₁₁` (LAPACK `gbtf2`).
    fn factorize_band(&mut self) -> Result<(), usize> {
        let (n, kl, ku, ldab) = (self.n1, self.kl, self.ku, self.ldab);
        let kv = kl + ku;
        // Column c of the storage holds rows c − kv ..= c + kl at offsets 0 ..= kv + kl.
        let mut last_column = 0;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let diagonal = j * ldab + kv;
            let column = &self.ab[diagonal..=diagonal + km];
            let (mut p, mut best) = (0, column[0].abs());
            for (i, v) in column.iter().enumerate().skip(1) {
                if v.abs() > best {
                    (p, best) = (i, v.abs());
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(j);
            }
            self.pivots[j] = j + p;
            last_column = last_column.max((j + ku + p).min(n - 1));
            if p != 0 {
                for c in j..=last_column {
                    let (a, b) = (self.band_index(j, c), self.band_index(j + p, c));
                    self.ab.swap(a, b);
                }
            }
            let inverse = 1.0 / self.ab[diagonal];
            for v in &mut self.ab[diagonal + 1..=diagonal + km] {
                *v *= inverse;
            }
            if km == 0 {
                continue;
            }
            let (head, tail) = self.ab.split_at_mut((j + 1) * ldab);
            let multipliers = &head[diagonal + 1..=diagonal + km];
            for c in j + 1..=last_column {
                let offset = (c - j - 1) * ldab;
                let u_index = offset + kv + j - c;
                let u = tail[u_index];
                if u != 0.0 {
                    let target = &mut tail[u_index + 1..=u_index + km];
                    for (t, m) in target.iter_mut().zip(multipliers) {
                        *t -= m * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A₁₁ x = b` in place with its band LU factors.
    fn solve_band(&self, b: &mut [f64]) {
        let (n, kl, ldab) = (self.n1, self.kl, self.ldab);
        let kv = self.kl + self.ku;
        for j in 0..n {
            let p = self.pivots[j];
            if p != j {
                b.swap(j, p);
            }
            let bj = b[j];
            let km = kl.min(n - 1 - j);
            if bj != 0.0 && km > 0 {
                let diagonal = j * ldab + kv;
                let multipliers = &self.ab[diagonal + 1..=diagonal + km];
                for (t, m) in b[j + 1..=j + km].iter_mut().zip(multipliers) {
                    *t -= m * bj;
                }
            }
        }
        for j in (0..n).rev() {
            let diagonal = j * ldab + kv;
            b[j] /= self.ab[diagonal];
            let bj = b[j];
            let top = j.saturating_sub(kv);
            if bj != 0.0 && top < j {
                // Rows top..j of column j sit just above the diagonal.
                let column = &self.ab[diagonal - (j - top)..diagonal];
                for (t, u) in b[top..j].iter_mut().zip(column) {
                    *t -= u * bj;
                }
            }
        }
    }
}

/// LU factorisation with partial pivoting of a dense row-major `n × n` matrix, in place.
fn dense_lu(a: &mut [f64], n: usize, pivots: &mut [usize]) -> Result<(), usize> {
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .expect("non-empty range");
        let best = a[p * n + k].abs();
        if best == 0.0 || !best.is_finite() {
            return Err(k);
        }
        pivots[k] = p;
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
        }
        let inverse = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let m = a[i * n + k] * inverse;
            a[i * n + k] = m;
            for c in k + 1..n {
                a[i * n + c] -= m * a[k * n + c];
            }
        }
    }
    Ok(())
}

/// Solves with the factors of [`dense_lu`], in place. (Its row exchanges were applied
/// to whole rows, multipliers included, so they all precede the forward substitution.)
fn dense_solve(lu: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    for (k, &p) in pivots.iter().enumerate() {
        b.swap(k, p);
    }
    for k in 0..n {
        for i in k + 1..n {
            b[i] -= lu[i * n + k] * b[k];
        }
    }
    for k in (0..n).rev() {
        for c in k + 1..n {
            b[k] -= lu[k * n + c] * b[c];
        }
        b[k] /= lu[k * n + k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A random bordered band matrix (as dense rows) with some zero diagonal entries
    /// (like the multiplier rows of a KKT matrix), and its bordered-band form.
    fn random_matrix(
        n1: usize,
        nb: usize,
        kl: usize,
        ku: usize,
        values: &[f64],
    ) -> (Vec<Vec<f64>>, BorderedBandLu) {
        let n = n1 + nb;
        let mut dense = vec![vec![0.0; n]; n];
        let mut lu = BorderedBandLu::new(n1, nb, kl, ku);
        let mut next = values.iter().cycle();
        for (r, row) in dense.iter_mut().enumerate() {
            for (c, entry) in row.iter_mut().enumerate() {
                let Some(slot) = lu.slot(r, c) else { continue };
                let mut v = *next.next().expect("cycle");
                if r == c && r % 3 == 2 && r < n1 {
                    v = 0.0;
                }
                *entry = v;
                lu.add(slot, v);
            }
        }
        (dense, lu)
    }

    proptest! {
        #[test]
        fn solves_match_the_matrix(
            n1 in 1usize..40,
            nb in 0usize..5,
            kl in 0usize..6,
            ku in 0usize..6,
            values in prop::collection::vec(-1.0f64..1.0, 50..80),
            rhs in prop::collection::vec(-1.0f64..1.0, 45),
        ) {
            let (dense, mut lu) = random_matrix(n1, nb, kl, ku, &values);
            let n = n1 + nb;
            // Block elimination needs A and A₁₁ nonsingular (the caller falls back to a
            // general sparse LU otherwise): skip draws where either nearly is not.
            let smallest = |m: usize| {
                nalgebra::DMatrix::from_fn(m, m, |r, c| dense[r][c])
                    .svd(false, false)
                    .singular_values
                    .min()
            };
            prop_assume!(smallest(n) > 1e-3 && smallest(n1) > 1e-3);
            lu.factorize().expect("nonsingular");
            let b: Vec<f64> = rhs[..n].to_vec();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            for (r, row) in dense.iter().enumerate() {
                let ax: f64 = row.iter().zip(&x).map(|(a, x)| a * x).sum();
                prop_assert!((ax - b[r]).abs() < 1e-8, "row {}: {} vs {}", r, ax, b[r]);
            }
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut lu = BorderedBandLu::new(4, 1, 1, 1);
        for i in 0..4 {
            lu.add(lu.slot(i, i).expect("diagonal"), 1.0);
        }
        // The border row and column are zero: S = 0.
        assert_eq!(lu.factorize(), Err(4));
        assert_eq!(lu.slot(0, 3), None);
    }
}
