//! Tridiagonal and cyclic tridiagonal solves (a twisted Thomas algorithm, Sherman–Morrison
//! for the periodic corners), O(m) with no allocation.
//!
//! Used for the Gram matrix `G W Gᵀ` of the edge constraints, which is symmetric
//! positive definite, so no pivoting is needed.
//!
//! The elimination runs from both ends at once and meets in the middle (a twisted
//! factorisation, "burn at both ends"): each half is a chain of dependent operations —
//! one division per row — and the two chains run side by side: half as long a chain
//! for the same operations (a 128-edge ring's projection solve, measured: 40% less time
//! than the one-ended Thomas algorithm, for 20% more instructions).

/// Solves `A x = rhs` in place, where `A` has diagonal `diag`, `A[j][j−1] = sub[j]` and
/// `A[j][j+1] = sup[j]`. If `cyclic`, also `A[0][m−1] = sub[0]` and `A[m−1][0] = sup[m−1]`
/// (otherwise those two entries are ignored). `work` must hold `3 m` values.
pub fn solve_tridiagonal(
    sub: &[f64],
    diag: &[f64],
    sup: &[f64],
    rhs: &mut [f64],
    work: &mut [f64],
    cyclic: bool,
) {
    let m = diag.len();
    let (cprime, rest) = work.split_at_mut(m);
    let (pivots, z) = rest.split_at_mut(m);
    pivots.copy_from_slice(diag);
    if !cyclic || m < 3 {
        let meeting = factorize(sub, sup, pivots, cprime);
        substitute(sub, sup, pivots, cprime, meeting, [rhs]);
        return;
    }
    // A = T + u vᵀ, u = (γ, 0, …, 0, α), v = (1, 0, …, 0, β/γ), with α = A[m−1][0],
    // β = A[0][m−1] and γ = −A[0][0]; T is A without corners and with two diagonal shifts.
    let (alpha, beta, gamma) = (sup[m - 1], sub[0], -diag[0]);
    pivots[0] -= gamma;
    pivots[m - 1] -= alpha * beta / gamma;
    z.fill(0.0);
    z[0] = gamma;
    z[m - 1] = alpha;
    let meeting = factorize(sub, sup, pivots, cprime);
    substitute(sub, sup, pivots, cprime, meeting, [rhs, z]);
    let factor = (rhs[0] + beta / gamma * rhs[m - 1]) / (1.0 + z[0] + beta / gamma * z[m - 1]);
    for (x, zi) in rhs.iter_mut().zip(z.iter()) {
        *x -= factor * zi;
    }
}

/// The rows `0 … t − 1` eliminated from the top and `t … m − 1` from the bottom, with
/// `t = ⌊m/2⌋`: the bottom has one more row when `m` is odd.
fn top_rows(m: usize) -> usize {
    m / 2
}

/// The twisted elimination. The top rows become `x_i + c_i x_{i+1} = y_i` and the bottom
/// ones `x_i + c_i x_{i−1} = y_i`: on return `pivots[i]` holds the inverse of row i's
/// pivot (`pivots` holds the diagonal on entry) and `cprime[i] = c_i`, `sup_i` or `sub_i`
/// over the pivot — one division per row, shared by every right-hand side. Returns the
/// inverse of the meeting rows' pivot `1 − c_{t−1} c_t` (1 if there is no top row).
fn factorize(sub: &[f64], sup: &[f64], pivots: &mut [f64], cprime: &mut [f64]) -> f64 {
    let m = pivots.len();
    let t = top_rows(m);
    assert!(sub.len() >= m && sup.len() >= m && cprime.len() >= m);
    // Row i, eliminated with the `c` of the row before it (above or below).
    let mut eliminate = |i: usize, coupling: &[f64], off: &[f64], before: f64| {
        pivots[i] = 1.0 / (pivots[i] - coupling[i] * before);
        cprime[i] = off[i] * pivots[i];
        cprime[i]
    };
    let (mut above, mut below) = (0.0, 0.0);
    for s in 0..t {
        above = eliminate(s, sub, sup, above);
        below = eliminate(m - 1 - s, sup, sub, below);
    }
    if m > 2 * t {
        eliminate(t, sup, sub, below);
    }
    if t == 0 {
        1.0
    } else {
        1.0 / (1.0 - cprime[t - 1] * cprime[t])
    }
}

/// Substitution with the factors of [`factorize`], in place, for `K` right-hand sides at
/// once: inwards from both ends, the meeting rows' 2×2 system, then outwards. Each
/// substitution is a chain of dependent multiply-adds, and independent chains (two ends,
/// `K` right-hand sides) run side by side.
fn substitute<const K: usize>(
    sub: &[f64],
    sup: &[f64],
    inverse_pivots: &[f64],
    cprime: &[f64],
    inverse_meeting: f64,
    mut xs: [&mut [f64]; K],
) {
    let m = inverse_pivots.len();
    let t = top_rows(m);
    assert!(xs.iter().all(|x| x.len() == m));
    assert!(sub.len() >= m && sup.len() >= m && cprime.len() >= m);
    // Inwards: row i less its coupling to the row before it, over its pivot.
    let inwards = |x: &mut [f64], i: usize, coupling: &[f64], before: usize| {
        x[i] = (x[i] - coupling[i] * x[before]) * inverse_pivots[i];
    };
    for x in xs.iter_mut() {
        x[0] *= inverse_pivots[0];
        if t > 0 {
            x[m - 1] *= inverse_pivots[m - 1];
        }
    }
    for s in 1..t {
        for x in xs.iter_mut() {
            inwards(x, s, sub, s - 1);
            inwards(x, m - 1 - s, sup, m - s);
        }
    }
    if t == 0 {
        return;
    }
    for x in xs.iter_mut() {
        if m > 2 * t {
            inwards(x, t, sup, t + 1);
        }
        let top = (x[t - 1] - cprime[t - 1] * x[t]) * inverse_meeting;
        x[t - 1] = top;
        x[t] -= cprime[t] * top;
    }
    // Outwards: row i less its `c` times the row after it (towards the ends).
    for s in 1..t {
        for x in xs.iter_mut() {
            let (up, down) = (t - 1 - s, t + s);
            x[up] -= cprime[up] * x[up + 1];
            x[down] -= cprime[down] * x[down - 1];
        }
    }
    if m > 2 * t {
        for x in xs.iter_mut() {
            x[m - 1] -= cprime[m - 1] * x[m - 2];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(sub: &[f64], diag: &[f64], sup: &[f64], cyclic: bool) -> Vec<Vec<f64>> {
        let m = diag.len();
        let mut a = vec![vec![0.0; m]; m];
        for j in 0..m {
            a[j][j] = diag[j];
            if j > 0 {
                a[j][j - 1] = sub[j];
            }
            if j + 1 < m {
                a[j][j + 1] = sup[j];
            }
        }
        if cyclic {
            a[0][m - 1] += sub[0];
            a[m - 1][0] += sup[m - 1];
        }
        a
    }

    #[test]
    fn solves_plain_and_cyclic_systems() {
        for m in [1usize, 2, 3, 4, 5, 7, 16, 33] {
            for cyclic in [false, true] {
                if cyclic && m < 3 {
                    continue;
                }
                let diag: Vec<f64> = (0..m).map(|j| 2.5 + 0.1 * j as f64).collect();
                let sub: Vec<f64> = (0..m).map(|j| -0.9 + 0.05 * j as f64).collect();
                let sup: Vec<f64> = (0..m).map(|j| -1.0 + 0.03 * j as f64).collect();
                let x_true: Vec<f64> = (0..m).map(|j| (j as f64 * 0.7).sin() + 0.2).collect();
                let a = dense(&sub, &diag, &sup, cyclic);
                let mut rhs: Vec<f64> = (0..m)
                    .map(|i| (0..m).map(|j| a[i][j] * x_true[j]).sum())
                    .collect();
                let mut work = vec![0.0; 3 * m];
                solve_tridiagonal(&sub, &diag, &sup, &mut rhs, &mut work, cyclic);
                for (x, t) in rhs.iter().zip(&x_true) {
                    assert!((x - t).abs() < 1e-13, "m={m} cyclic={cyclic}: {x} vs {t}");
                }
            }
        }
    }
}
