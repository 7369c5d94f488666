//! Tridiagonal and cyclic tridiagonal solves (Thomas algorithm, Sherman–Morrison for
//! the periodic corners), O(m) with no allocation.
//!
//! Used for the Gram matrix `G W Gᵀ` of the edge constraints, which is symmetric
//! positive definite, so no pivoting is needed.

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
        factorize(sub, sup, pivots, cprime);
        substitute(sub, pivots, cprime, [rhs]);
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
    factorize(sub, sup, pivots, cprime);
    substitute(sub, pivots, cprime, [rhs, z]);
    let factor = (rhs[0] + beta / gamma * rhs[m - 1]) / (1.0 + z[0] + beta / gamma * z[m - 1]);
    for (x, zi) in rhs.iter_mut().zip(z.iter()) {
        *x -= factor * zi;
    }
}

/// The Thomas algorithm's elimination: on return `pivots[i]` holds the inverse of the
/// i-th pivot `d_i − sub_i c'_{i−1}` (`pivots` holds the diagonal on entry) and
/// `cprime[i] = sup_i / pivot_i` — one division per row, shared by every right-hand side.
fn factorize(sub: &[f64], sup: &[f64], pivots: &mut [f64], cprime: &mut [f64]) {
    let mut previous = 0.0;
    for ((inverse, c), (&s, &u)) in pivots
        .iter_mut()
        .zip(cprime.iter_mut())
        .zip(sub.iter().zip(sup))
    {
        *inverse = 1.0 / (*inverse - s * previous);
        *c = u * *inverse;
        previous = *c;
    }
}

/// Forward and back substitution with the factors of [`factorize`], in place, for `K`
/// right-hand sides at once: each substitution is a chain of dependent multiply-adds,
/// and independent chains run side by side.
fn substitute<const K: usize>(
    sub: &[f64],
    inverse_pivots: &[f64],
    cprime: &[f64],
    mut xs: [&mut [f64]; K],
) {
    let m = inverse_pivots.len();
    assert!(xs.iter().all(|x| x.len() == m) && sub.len() >= m && cprime.len() >= m);
    let mut previous = [0.0; K];
    for i in 0..m {
        for (x, p) in xs.iter_mut().zip(&mut previous) {
            x[i] = (x[i] - sub[i] * *p) * inverse_pivots[i];
            *p = x[i];
        }
    }
    let mut next = [0.0; K];
    for i in (0..m).rev() {
        for (x, n) in xs.iter_mut().zip(&mut next) {
            x[i] -= cprime[i] * *n;
            *n = x[i];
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
        for m in [1usize, 2, 3, 4, 7, 16] {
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
