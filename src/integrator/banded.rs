//! LU factorisation of a band matrix, the shape of a rod's Newton matrix once its
//! unknowns are ordered along the rod: `A` (n × n) with `kl` sub- and `ku`
//! super-diagonals.
//!
//! Banded Gaussian elimination with partial pivoting, the LAPACK `gbtf2` scheme (row
//! exchanges give `U` up to `kl` extra super-diagonals): backward stable in practice,
//! `O(n kl (kl + ku))` to factorise and `O(n (2 kl + ku))` to solve — linear in the
//! rod's length. All storage is allocated with the pattern, so refactorising allocates
//! nothing.

/// A band matrix and, after [`factorize`](Self::factorize), its LU factors.
#[derive(Clone, Debug, Default)]
pub(crate) struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// Leading dimension of the band storage, `2 kl + ku + 1`.
    ldab: usize,
    /// The matrix in LAPACK band storage (`ab[kl + ku + i − j + j·ldab] = A[i, j]`),
    /// then its LU factors.
    ab: Vec<f64>,
    pivots: Vec<usize>,
    /// Super-diagonals of `U` that row exchanges actually filled (`ku ..= kl + ku`).
    upper: usize,
}

impl BandLu {
    /// A zero `n × n` matrix with `kl` sub- and `ku` super-diagonals.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        let ldab = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            ldab,
            ab: vec![0.0; ldab * n],
            pivots: vec![0; n],
            upper: ku,
        }
    }

    /// The storage index of entry `(row, col)`, or `None` if it lies outside the band.
    pub fn slot(&self, row: usize, col: usize) -> Option<usize> {
        (row < self.n && col < self.n && row + self.ku >= col && row <= col + self.kl)
            .then(|| self.band_index(row, col))
    }

    /// Sets every entry to zero (before refilling).
    pub fn clear(&mut self) {
        self.ab.fill(0.0);
    }

    /// Adds `value` to the entry stored at `slot`.
    #[inline]
    pub fn add(&mut self, slot: usize, value: f64) {
        self.ab[slot] += value;
    }

    #[inline]
    fn band_index(&self, row: usize, col: usize) -> usize {
        self.kl + self.ku + row + col * (self.ldab - 1)
    }

    /// Factorises the matrix in place by banded Gaussian elimination with partial
    /// pivoting (LAPACK `gbtf2`). Fails with the index of a zero pivot.
    pub fn factorize(&mut self) -> Result<(), usize> {
        let (n, kl, ku, ldab) = (self.n, self.kl, self.ku, self.ldab);
        let kv = kl + ku;
        // Column c of the storage holds rows c − kv ..= c + kl at offsets 0 ..= kv + kl.
        let mut last_column = 0;
        self.upper = ku;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let diagonal = j * ldab + kv;
            let column = &self.ab[diagonal..diagonal + km + 1];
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
            self.upper = self.upper.max(last_column - j);
            if p != 0 {
                for c in j..last_column + 1 {
                    let (a, b) = (self.band_index(j, c), self.band_index(j + p, c));
                    self.ab.swap(a, b);
                }
            }
            let inverse = 1.0 / self.ab[diagonal];
            for v in &mut self.ab[diagonal + 1..diagonal + 1 + km] {
                *v *= inverse;
            }
            if km == 0 {
                continue;
            }
            let (head, tail) = self.ab.split_at_mut((j + 1) * ldab);
            let multipliers = &head[diagonal + 1..diagonal + 1 + km];
            for c in j + 1..last_column + 1 {
                let offset = (c - j - 1) * ldab;
                let u_index = offset + kv + j - c;
                let u = tail[u_index];
                if u != 0.0 {
                    let target = &mut tail[u_index + 1..u_index + 1 + km];
                    for (t, m) in target.iter_mut().zip(multipliers) {
                        *t -= m * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place with the LU factors.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n, kl, ldab) = (self.n, self.kl, self.ldab);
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
                let multipliers = &self.ab[diagonal + 1..diagonal + 1 + km];
                for (t, m) in b[j + 1..j + 1 + km].iter_mut().zip(multipliers) {
                    *t -= m * bj;
                }
            }
        }
        for j in (0..n).rev() {
            let diagonal = j * ldab + kv;
            b[j] /= self.ab[diagonal];
            let bj = b[j];
            let top = j.saturating_sub(self.upper);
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A random band matrix (as dense rows) with some zero diagonal entries (like the
    /// multiplier rows of a KKT matrix), and its band form.
    fn random_matrix(n: usize, kl: usize, ku: usize, values: &[f64]) -> (Vec<Vec<f64>>, BandLu) {
        let mut dense = vec![vec![0.0; n]; n];
        let mut lu = BandLu::new(n, kl, ku);
        let mut next = values.iter().cycle();
        for (r, row) in dense.iter_mut().enumerate() {
            for (c, entry) in row.iter_mut().enumerate() {
                let Some(slot) = lu.slot(r, c) else { continue };
                let mut v = *next.next().expect("cycle");
                if r == c && r % 3 == 2 {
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
            n in 1usize..40,
            kl in 0usize..6,
            ku in 0usize..6,
            values in prop::collection::vec(-1.0f64..1.0, 50..80),
            rhs in prop::collection::vec(-1.0f64..1.0, 40),
        ) {
            let (dense, mut lu) = random_matrix(n, kl, ku, &values);
            // Skip draws that are nearly singular.
            let smallest = nalgebra::DMatrix::from_fn(n, n, |r, c| dense[r][c])
                .svd(false, false)
                .singular_values
                .min();
            prop_assume!(smallest > 1e-3);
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
        let mut lu = BandLu::new(4, 1, 1);
        for i in [0, 1, 3] {
            lu.add(lu.slot(i, i).expect("diagonal"), 1.0);
        }
        assert_eq!(lu.factorize(), Err(2));
        assert_eq!(lu.slot(0, 3), None);
    }
}
