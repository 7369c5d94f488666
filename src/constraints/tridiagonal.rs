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
    let (tdiag, z) = rest.split_at_mut(m);
    tdiag.copy_from_slice(diag);
    if !cyclic || m < 3 {
        thomas(sub, tdiag, sup, rhs, cprime);
        return;
    }
    // A = T + u vᵀ, u = (γ, 0, …, 0, α), v = (1, 0, …, 0, β/γ), with α = A[m−1][0],
    // β = A[0][m−1] and γ = −A[0][0]; T is A without corners and with two diagonal shifts.
    let (alpha, beta, gamma) = (sup[m - 1], sub[0], -diag[0]);
    tdiag[0] -= gamma;
    tdiag[m - 1] -= alpha * beta / gamma;
    z.fill(0.0);
    z[0] = gamma;
    z[m - 1] = alpha;
    thomas(sub, tdiag, sup, rhs, cprime);
    thomas(sub, tdiag, sup, z, cprime);
    let factor = (rhs[0] + beta / gamma * rhs[m - 1]) / (1.0 + z[0] + beta / gamma * z[m - 1]);
    for (x, zi) in rhs.iter_mut().zip(z.iter()) {
        *x -= factor * zi;
    }
}

/// The Thomas algorithm for a plain tridiagonal system, in place.
fn thomas(sub: &[f64], diag: &[f64], sup: &[f64], x: &mut [f64], cprime: &mut [f64]) {
    let m = diag.len();
    cprime[0] = sup[0] / diag[0];
    x[0] /= diag[0];
    for i in 1..m {
        let denom = diag[i] - sub[i] * cprime[i - 1];
        cprime[i] = sup[i] / denom;
        x[i] = (x[i] - sub[i] * x[i - 1]) / denom;
    }
    for i in (0..m - 1).rev() {
        x[i] -= cprime[i] * x[i + 1];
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
