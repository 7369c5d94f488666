//! LU factorisation of a band matrix, the shape of a rod's Newton matrix once its
//! unknowns are ordered along the rod: `A` (n × n) with `kl` sub- and `ku`
//! super-diagonals.
//!
//! Banded Gaussian elimination with threshold partial pivoting, the LAPACK `gbtf2`
//! scheme except that a row exchange is made only when the diagonal entry is below
//! [`PIVOT_THRESHOLD`] times the largest in its column. Each exchange widens `U` (by up
//! to `kl` super-diagonals, over the next few rows); with a threshold they are few in a
//! rod's Newton matrix, whose natural diagonal is mostly sound, so factorising costs about
//! `n kl ku` and solving `n (kl + ku)` multiply-adds — linear in the rod's length. All
//! storage is allocated with the pattern, so refactorising allocates nothing.
//!
//! Before the elimination every row is scaled by the power of two that brings its
//! largest entry into [1, 2) (row equilibration, LAPACK's `gbequb` scaling), so that the
//! threshold compares entries in the same units whatever units a row was written in —
//! a constraint row is a rate of change of length, a momentum row a force. The factors
//! are stored in the matrix's own units (exactly: the scales are powers of two), so the
//! solves are unchanged. On a ring released from rest with a large wave the Newton
//! matrix in its raw units exchanged rows in 42% of the columns at 1024 vertices and
//! 70% at 16384, widening `U`'s stored rows from 19 to 29 and 31 entries; equilibrated
//! (and with each edge's multiplier right after the first of its vertices, see
//! `integrator::step`), 31% and 50%, and 21 and 22 entries.
//!
//! Unlike LAPACK's column-major band storage, the band is stored by rows and the
//! multipliers of `L` apart: every inner loop — the row exchange, the elimination of a
//! row, the forward and the backward substitution — then runs over contiguous memory,
//! which is what lets it vectorise (a rod's band is only ~20 wide, so loop overhead
//! and strided access, not arithmetic, set the cost). Each finished row of `U` and
//! each column of multipliers is also copied into an array of its own, packed up to its
//! last nonzero entry, with 32-bit offsets and the row exchanges as 8-bit offsets: the
//! solves, which on long rods stream the factors from memory once per Newton iteration,
//! then read only what they use. On a ring in a large transient that is 17 of `L`'s 19
//! multipliers and 16 of `U`'s 22 entries per row (of the 58 each row stores), and the
//! solves read 281 bytes per row instead of the 423 of 19 multipliers, 31 entries of
//! `U` and three 64-bit values before the rows were equilibrated and packed.
//!
//! Factors larger than a core's L2 cache are prefetched ahead of their use in the
//! solves (see [`PREFETCHED_FACTOR_BYTES`]): on long rods the solves are the step's one
//! large stream from memory, once per Newton iteration.
//!
//! On x86-64 processors with AVX2 the factorisation and the solve run in a build of the
//! same code for AVX2, chosen at run time: four lanes instead of SSE2's two, and the
//! same operations in the same order (Rust never fuses a multiply and an add), so the
//! results are bit-identical.

/// A row exchange is made only if the diagonal entry is smaller than this fraction of
/// the largest entry below it, which bounds every multiplier of `L` by its inverse — the
/// usual compromise between stability and fill in sparse LU (MUMPS's default threshold).
/// At partial pivoting's 1 a ring's matrix exchanged rows in 94% of its columns, mostly
/// for entries of similar size, filling `U` to 32 of its 38 possible super-diagonals;
/// at 0.01 the reference problem exchanges rows in 1–10% (none near equilibrium), with
/// unchanged Newton iteration counts. (A large transient at dt = 0.01 exchanges in up
/// to half of them: there a vertex's tangential velocity, whose diagonal — mass and the
/// weak tangential part of bending — is small beside its row's stiff normal couplings,
/// takes the row of its edge's constraint, two places down.)
pub(crate) const PIVOT_THRESHOLD: f64 = 0.01;

/// A band matrix and, after [`factorize`](Self::factorize), its LU factors.
#[derive(Clone, Debug, Default)]
pub(crate) struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// Stored entries per row, `2 kl + ku + 1`.
    width: usize,
    /// The matrix by rows: row `r` holds columns `r − kl ..= r + kl + ku`, entry
    /// `(r, c)` at `r·width + c + kl − r` (the last `kl` places per row take the fill of
    /// row exchanges). After factorising, rows hold `U` from their diagonal on.
    rows: Vec<f64>,
    /// Multipliers of `L`, packed: those of elimination step `j` (rows `j + 1 ..`, up to
    /// the last nonzero one) at `lower_start[j]..lower_start[j + 1]`.
    lower: Vec<f64>,
    lower_start: Vec<u32>,
    /// Step `j` exchanged row `j` with row `j + pivot_offsets[j]` (0: none).
    pivot_offsets: Vec<u8>,
    /// The power of two each row was multiplied by before elimination (row
    /// equilibration), exchanged along with the rows during it.
    row_scale: Vec<f64>,
    /// `1 / U[j, j]` (a multiplication is several times faster than a division, and
    /// the backward substitution is a chain of them).
    inverse_diagonal: Vec<f64>,
    /// The rows of `U` right of their diagonal, packed: row `j` (up to its last nonzero
    /// entry, at most `kl + ku` entries as row exchanges filled it) at
    /// `upper_start[j]..upper_start[j + 1]`.
    upper: Vec<f64>,
    upper_start: Vec<u32>,
}

impl BandLu {
    /// A zero `n × n` matrix with `kl` sub- and `ku` super-diagonals.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        assert!(
            Self::fits(n, kl, ku),
            "band too large for the band LU's indices"
        );
        let width = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            width,
            rows: vec![0.0; width * n],
            lower: vec![0.0; kl * n],
            lower_start: vec![0; n + 1],
            pivot_offsets: vec![0; n],
            row_scale: vec![1.0; n],
            inverse_diagonal: vec![0.0; n],
            upper: vec![0.0; (kl + ku) * n],
            upper_start: vec![0; n + 1],
        }
    }

    /// Whether an `n × n` band with `kl` sub- and `ku` super-diagonals fits the packed
    /// factors' indices (32-bit offsets and 8-bit row exchanges: over 100 million rows
    /// with a ring's band).
    pub fn fits(n: usize, kl: usize, ku: usize) -> bool {
        kl <= u8::MAX as usize && (kl + ku).saturating_mul(n) <= u32::MAX as usize
    }

    /// The storage index of entry `(row, col)`, or `None` if it lies outside the band.
    pub fn slot(&self, row: usize, col: usize) -> Option<usize> {
        (row < self.n && col < self.n && row + self.ku >= col && row <= col + self.kl)
            .then(|| row * self.width + col + self.kl - row)
    }

    /// Sets every entry to zero (before refilling).
    pub fn clear(&mut self) {
        self.rows.fill(0.0);
    }

    /// Adds `value` to the entry stored at `slot`.
    #[inline]
    pub fn add(&mut self, slot: usize, value: f64) {
        self.rows[slot] += value;
    }

    /// Factorises the matrix in place by banded Gaussian elimination with threshold
    /// partial pivoting, after scaling each row by a power of two (row equilibration:
    /// the threshold then compares entries in the same units, whatever units the rows
    /// were written in). Fails with the index of a zero row or a zero pivot.
    pub fn factorize(&mut self) -> Result<(), usize> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.factorize_avx2() };
        }
        self.factorize_portable()
    }

    /// [`factorize`](Self::factorize) compiled for AVX2 (the same operations, four
    /// lanes wide).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn factorize_avx2(&mut self) -> Result<(), usize> {
        self.factorize_portable()
    }

    #[inline(always)]
    fn factorize_portable(&mut self) -> Result<(), usize> {
        let (n, kl, ku, width) = (self.n, self.kl, self.ku, self.width);
        // Entry (j + i, j) of column j, below the diagonal by i.
        let below = |j: usize, i: usize| (j + i) * width + kl - i;
        self.equilibrate_rows()?;
        let mut last_column = 0;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let (mut p, mut best) = (0, self.rows[below(j, 0)].abs());
            for i in 1..=km {
                let v = self.rows[below(j, i)].abs();
                if v > best {
                    (p, best) = (i, v);
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(j);
            }
            if self.rows[below(j, 0)].abs() >= PIVOT_THRESHOLD * best {
                p = 0;
            }
            self.pivot_offsets[j] = p as u8;
            last_column = last_column.max((j + ku + p).min(n - 1));
            // Columns j ..= last_column of the pivot row and of the rows below it.
            let len = last_column - j + 1;
            let (head, tail) = self.rows.split_at_mut((j + 1) * width);
            let pivot_row = &mut head[below(j, 0)..below(j, 0) + len];
            if p != 0 {
                let start = below(j, p) - (j + 1) * width;
                pivot_row.swap_with_slice(&mut tail[start..start + len]);
                self.row_scale.swap(j, j + p);
            }
            // The elimination runs on the equilibrated rows; the factors are stored in
            // the matrix's own units (exactly: the scales are powers of two), so that
            // the solves need no scaling.
            let scale = self.row_scale[j];
            let inverse = 1.0 / pivot_row[0];
            self.inverse_diagonal[j] = inverse * scale;
            let pivot_row = &pivot_row[1..];
            // Zeros after the row's last nonzero entry are not stored: an exchange widens
            // the band of every row after it up to its reach, most of which stay short.
            let used = nonzero_len(pivot_row);
            let start = self.upper_start[j] as usize;
            self.upper_start[j + 1] = (start + used) as u32;
            let unscale = 1.0 / scale;
            for (u, v) in self.upper[start..start + used].iter_mut().zip(pivot_row) {
                *u = v * unscale;
            }
            let start = self.lower_start[j] as usize;
            let multipliers = &mut self.lower[start..start + km];
            let scales_below = &self.row_scale[j + 1..=j + km];
            // Row j + i holds column j at kl − i.
            let rows_below = tail.chunks_exact_mut(width).zip(scales_below);
            for (((row, s), l), at) in rows_below.zip(&mut *multipliers).zip((0..kl).rev()) {
                let multiplier = row[at] * inverse;
                if multiplier != 0.0 {
                    subtract_multiple(&mut row[at + 1..at + len], multiplier, pivot_row);
                }
                *l = multiplier * (scale / s);
            }
            self.lower_start[j + 1] = (start + nonzero_len(multipliers)) as u32;
        }
        Ok(())
    }

    /// Scales every row by the power of two that brings its largest entry into [1, 2),
    /// found from the entries' binary exponents (which order them as their magnitudes
    /// do, and whose maximum vectorises), and records the scale. Fails with the index of
    /// a zero or non-finite row.
    #[inline(always)]
    fn equilibrate_rows(&mut self) -> Result<(), usize> {
        // The last kl places of each row are for fill, still zero.
        let band = self.kl + self.ku + 1;
        let rows = self.rows.chunks_exact_mut(self.width);
        for (r, (row, scale)) in rows.zip(&mut self.row_scale).enumerate() {
            let row = &mut row[..band];
            let top = largest_exponent(row);
            if top == NON_FINITE_EXPONENT || (top == 0 && row.iter().all(|&v| v == 0.0)) {
                return Err(r);
            }
            *scale = inverse_power_of_two(top);
            for v in row.iter_mut() {
                *v *= *scale;
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place with the LU factors.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        if self.factor_bytes() > PREFETCHED_FACTOR_BYTES {
            self.solve::<true>(b)
        } else {
            self.solve::<false>(b)
        }
    }

    /// Bytes the solves read: the packed factors, their offsets, row exchanges and
    /// inverse diagonal.
    fn factor_bytes(&self) -> usize {
        let entries = self.lower_start[self.n] as usize + self.upper_start[self.n] as usize;
        8 * entries + self.n * (8 + 4 + 4 + 1)
    }

    /// [`solve_in_place`](Self::solve_in_place), with the factors prefetched ahead of
    /// their use if `PREFETCH` (which changes no result, only where the entries are
    /// read from).
    fn solve<const PREFETCH: bool>(&self, b: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.solve_avx2::<PREFETCH>(b) };
        }
        self.solve_portable::<PREFETCH>(b)
    }

    /// [`solve`](Self::solve) compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn solve_avx2<const PREFETCH: bool>(&self, b: &mut [f64]) {
        self.solve_portable::<PREFETCH>(b)
    }

    #[inline(always)]
    fn solve_portable<const PREFETCH: bool>(&self, b: &mut [f64]) {
        let (n, kl) = (self.n, self.kl);
        assert_eq!(b.len(), n, "right-hand side of the wrong length");
        // With kl = 0 there are no multipliers and no row exchanges: nothing to do.
        if kl > 0 {
            let steps = self.pivot_offsets.iter().zip(self.lower_start.windows(2));
            for (j, (&offset, range)) in steps.enumerate() {
                if offset != 0 {
                    b.swap(j, j + offset as usize);
                }
                if PREFETCH {
                    prefetch_lines(&self.lower, range[1] as usize + PREFETCH_AHEAD);
                }
                let bj = b[j];
                if bj != 0.0 {
                    let multipliers = &self.lower[range[0] as usize..range[1] as usize];
                    subtract_multiple(&mut b[j + 1..j + 1 + multipliers.len()], bj, multipliers);
                }
            }
        }
        for (j, range) in self.upper_start.windows(2).enumerate().rev() {
            if PREFETCH {
                let ahead = PREFETCH_AHEAD + PREFETCHED_LINES * 8;
                prefetch_lines(&self.upper, (range[0] as usize).wrapping_sub(ahead));
            }
            let upper = &self.upper[range[0] as usize..range[1] as usize];
            let after = &b[j + 1..j + 1 + upper.len()];
            // The term in x_{j+1}, solved for just before, is subtracted last: the rest
            // of the sum does not wait for it (the substitution is a chain of rows).
            let rest = match upper.split_first() {
                Some((&u1, upper)) => b[j] - dot(upper, &after[1..]) - u1 * after[0],
                None => b[j],
            };
            b[j] = rest * self.inverse_diagonal[j];
        }
    }
}

/// The biased binary exponent of `x` (IEEE 754 bits 52–62): `⌊log₂|x|⌋ + 1023` for
/// normal numbers, 0 for zero and subnormals, [`NON_FINITE_EXPONENT`] for infinities
/// and NaN. It orders finite numbers as their magnitudes do.
#[inline(always)]
fn biased_exponent(x: f64) -> u32 {
    ((x.to_bits() >> 52) & 0x7ff) as u32
}

/// The largest [`biased_exponent`] of `v`'s entries (0 for an empty `v`), from the
/// magnitudes' bit patterns, which order as the magnitudes do: in four lanes, which
/// the compiler keeps in a vector register.
#[inline(always)]
fn largest_exponent(v: &[f64]) -> u32 {
    let magnitude = |x: &f64| x.to_bits() & !(1 << 63);
    let mut lanes = [0u64; 4];
    let chunks = v.chunks_exact(4);
    let tail = chunks.remainder().iter().map(magnitude).max().unwrap_or(0);
    for chunk in chunks {
        for (lane, x) in lanes.iter_mut().zip(chunk) {
            *lane = (*lane).max(magnitude(x));
        }
    }
    let largest = lanes.into_iter().fold(tail, u64::max);
    biased_exponent(f64::from_bits(largest))
}

/// The biased exponent of infinities and NaN.
const NON_FINITE_EXPONENT: u32 = 0x7ff;

/// `2^−e` for the binary exponent `e = biased − 1023` (clamped to normal numbers): a
/// number with that exponent, scaled by it, lies in [1, 2). Scaling by it is exact.
fn inverse_power_of_two(biased: u32) -> f64 {
    f64::from_bits(u64::from(2046 - biased.clamp(1, 2045)) << 52)
}

/// The length of `v` up to and including its last nonzero entry.
fn nonzero_len(v: &[f64]) -> usize {
    v.iter().rposition(|&x| x != 0.0).map_or(0, |k| k + 1)
}

/// Factors (as counted by `BandLu::factor_bytes`) larger than this are prefetched
/// during the solves: about a core's L2 cache, beyond which each solve streams them from
/// the shared L3 cache or memory.
///
/// The backward substitution is a chain of rows, and the forward one nearly so; a row
/// of a ring's factors is ~18 entries of `L` and ~16 of `U`, two to three cache lines
/// each, used within ~40 cycles, which the hardware prefetchers (which stop at every
/// 4 KiB page) do not keep up with. Prefetching ahead on a 2-core Xeon (2 MB L2, 35.8 MB
/// L3), step-cost workload, two runs each: 16384 vertices 34.4 → 29.1–29.6 ms per step,
/// 8192 15.9–16.2 → 14.0–14.2 ms, 4096 unchanged within noise; at 1024 vertices, whose
/// factors stay in L2, it only added instructions (3% of the near-linear workload's).
const PREFETCHED_FACTOR_BYTES: usize = 2 << 20;

/// How far ahead of the entries in use the solves prefetch, in entries: 4 KiB, about
/// 28 rows of a ring's factors (256 and 1024 entries were no better).
const PREFETCH_AHEAD: usize = 512;

/// Cache lines prefetched per row: 3 lines (192 bytes) from [`PREFETCH_AHEAD`] entries
/// on cover each row's ~2.2 lines of `L` or ~2 of `U` with overlap (1 or 2 left gaps, and
/// were slower).
const PREFETCHED_LINES: usize = 3;

/// Asks the processor to fetch into its caches the [`PREFETCHED_LINES`] cache lines from
/// `v[at]` on: only a hint, with no effect on results, and harmless where `at` lies
/// outside `v` (a prefetch never faults).
#[inline(always)]
fn prefetch_lines(v: &[f64], at: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let first = v.as_ptr().wrapping_add(at).cast::<i8>();
        for line in 0..PREFETCHED_LINES {
            // SAFETY: a prefetch does not access memory architecturally, whatever the
            // address; the pointer is never dereferenced.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(first.wrapping_add(64 * line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (v, at);
}

/// `y ← y − a x` (over `y`'s length; the compiler vectorises it).
#[inline(always)]
fn subtract_multiple(y: &mut [f64], a: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y -= a * x;
    }
}

/// `Σ aᵢ bᵢ`, summed in four interleaved partial sums (which the compiler can keep in
/// vector registers; a single running sum is a chain of dependent additions).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut sums = [0.0; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a4.zip(b4) {
        for k in 0..4 {
            sums[k] += x[k] * y[k];
        }
    }
    (sums[0] + sums[2]) + (sums[1] + sums[3]) + tail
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
            // Packed rows of U and columns of L end at their last nonzero entry.
            for (values, starts) in [(&lu.upper, &lu.upper_start), (&lu.lower, &lu.lower_start)] {
                for range in starts.windows(2) {
                    let packed = &values[range[0] as usize..range[1] as usize];
                    prop_assert!(packed.last().is_none_or(|&v| v != 0.0));
                }
            }
            let b: Vec<f64> = rhs[..n].to_vec();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            for (r, row) in dense.iter().enumerate() {
                let ax: f64 = row.iter().zip(&x).map(|(a, x)| a * x).sum();
                prop_assert!((ax - b[r]).abs() < 1e-8, "row {}: {} vs {}", r, ax, b[r]);
            }
        }
    }

    /// The AVX2 build of the kernels makes the same floating-point operations as the
    /// portable one (wider lanes, no fused multiply-adds): bit-identical factors and
    /// solutions, on a matrix of a ring's band width with some row exchanges (and the
    /// solve with prefetching against the one without).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_kernels_compute_exactly_the_portable_result() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let values: Vec<f64> = (0..997).map(|k| (k as f64 * 0.7).sin()).collect();
        let (_, mut portable) = random_matrix(150, 22, 20, &values);
        let mut avx2 = portable.clone();
        portable.factorize_portable().expect("nonsingular");
        // SAFETY: the CPU has AVX2, checked above.
        unsafe { avx2.factorize_avx2() }.expect("nonsingular");
        assert!(portable.pivot_offsets.iter().any(|&p| p != 0));
        assert_eq!(portable.pivot_offsets, avx2.pivot_offsets);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&portable.lower), bits(&avx2.lower));
        assert_eq!(bits(&portable.upper), bits(&avx2.upper));
        assert_eq!(
            bits(&portable.inverse_diagonal),
            bits(&avx2.inverse_diagonal)
        );
        let b: Vec<f64> = (0..150).map(|i| (i as f64).cos()).collect();
        let (mut x, mut y) = (b.clone(), b);
        portable.solve_portable::<false>(&mut x);
        // SAFETY: as above.
        unsafe { avx2.solve_avx2::<true>(&mut y) };
        assert_eq!(bits(&x), bits(&y));
    }

    /// Rows are equilibrated by powers of two before elimination, so writing a row in
    /// other units (scaling it by 2^k, as a constraint row is against a momentum row)
    /// changes neither the row exchanges nor, to the bit, the solution.
    #[test]
    fn row_units_change_neither_exchanges_nor_solutions() {
        let values: Vec<f64> = (0..997).map(|k| (k as f64 * 0.7).sin()).collect();
        let (_, mut plain) = random_matrix(150, 22, 20, &values);
        let mut scaled = plain.clone();
        let b: Vec<f64> = (0..150).map(|i| (i as f64).cos()).collect();
        let mut scaled_b = b.clone();
        for r in (0..150).step_by(3) {
            let k = [-30, 12, 3, -7][r % 4];
            let factor = 2f64.powi(k);
            for v in &mut scaled.rows[r * scaled.width..(r + 1) * scaled.width] {
                *v *= factor;
            }
            scaled_b[r] *= factor;
        }
        plain.factorize().expect("nonsingular");
        scaled.factorize().expect("nonsingular");
        assert!(plain.pivot_offsets.iter().any(|&p| p != 0));
        assert_eq!(plain.pivot_offsets, scaled.pivot_offsets);
        let (mut x, mut y) = (b, scaled_b);
        plain.solve_in_place(&mut x);
        scaled.solve_in_place(&mut y);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x), bits(&y));
    }

    #[test]
    fn inverse_powers_of_two_are_exact_and_scale_inversely() {
        for x in [1.0, 1.5, 0.75, -3e-300, 7e300, 123.456] {
            let s = inverse_power_of_two(biased_exponent(x));
            assert_eq!(
                s.to_bits() & ((1 << 52) - 1),
                0,
                "{x}: {s} is a power of two"
            );
            assert!((1.0..2.0).contains(&(x.abs() * s)), "{x} · {s}");
            assert_eq!(
                inverse_power_of_two(biased_exponent(x * 8.0)),
                s / 8.0,
                "{x}"
            );
        }
        // Beyond the normal range the scale saturates but stays finite and nonzero.
        for x in [2f64.powi(-1060), f64::MAX] {
            let s = inverse_power_of_two(biased_exponent(x));
            assert!(s.is_finite() && s > 0.0, "{x}: {s}");
        }
        assert_eq!(biased_exponent(f64::NAN), NON_FINITE_EXPONENT);
        assert_eq!(biased_exponent(f64::NEG_INFINITY), NON_FINITE_EXPONENT);
    }

    /// A tridiagonal matrix stored with a wider band: the packed factors keep one entry
    /// per row of `U` and column of `L`, not the band's width.
    #[test]
    fn packed_factors_stop_at_the_last_nonzero_entry() {
        let n = 10;
        let mut lu = BandLu::new(n, 3, 4);
        for i in 0..n {
            for (j, v) in [(i.wrapping_sub(1), -1.0), (i, 4.0), (i + 1, -1.0)] {
                if let Some(slot) = lu.slot(i, j) {
                    lu.add(slot, v);
                }
            }
        }
        lu.factorize().expect("nonsingular");
        let lengths = |starts: &[u32]| starts.windows(2).map(|r| r[1] - r[0]).collect::<Vec<_>>();
        let mut expected = vec![1; n];
        expected[n - 1] = 0;
        assert_eq!(lengths(&lu.upper_start), expected);
        assert_eq!(lengths(&lu.lower_start), expected);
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

    /// A tridiagonal matrix with rows `(−a, 1, −1)`: with `a = 2` each column's
    /// sub-diagonal entry is the largest, which partial pivoting would exchange into every
    /// diagonal (filling a second super-diagonal); under the threshold the diagonal is
    /// kept, and the solve is still backward stable. With `a = 1000` the diagonal falls
    /// below the threshold and rows are exchanged.
    #[test]
    fn rows_are_exchanged_only_below_the_threshold() {
        for (a, exchanges) in [(2.0, false), (1000.0, true)] {
            let n = 12;
            let mut lu = BandLu::new(n, 1, 1);
            let mut dense = nalgebra::DMatrix::zeros(n, n);
            for i in 0..n {
                for (j, v) in [(i.wrapping_sub(1), -a), (i, 1.0), (i + 1, -1.0)] {
                    if let Some(slot) = lu.slot(i, j) {
                        lu.add(slot, v);
                        dense[(i, j)] = v;
                    }
                }
            }
            lu.factorize().expect("nonsingular");
            let exchanged = lu.pivot_offsets.iter().any(|&p| p != 0);
            assert_eq!(exchanged, exchanges, "a = {a}");
            let filled = lu.upper_start.windows(2).any(|r| r[1] - r[0] > 1);
            assert_eq!(filled, exchanges, "a = {a}");
            let b = nalgebra::DVector::from_fn(n, |i, _| (i as f64).sin());
            let mut x = b.as_slice().to_vec();
            lu.solve_in_place(&mut x);
            let x = nalgebra::DVector::from_vec(x);
            let residual = (&dense * &x - &b).amax() / (dense.amax() * x.amax());
            assert!(residual < 1e-15, "a = {a}: relative residual {residual}");
        }
    }
}
