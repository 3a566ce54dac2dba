//! Lyapunov equations (Newton–Kleinman refinement, step 4) and the stability checks of
//! the certification (step 5).

use super::*;

/// Index of the unknown X_ij (= X_ji) in the packed upper triangle.
pub(super) fn packed_index(i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    j * (j + 1) / 2 + i
}

/// Symmetric solution X of Fᵀ X + X F = C (C symmetric), by vectorisation over the
/// n(n+1)/2 unknowns of X and LU. `None` if the operator is (numerically) singular.
pub(super) fn solve_lyapunov_sym(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    let nn = n * (n + 1) / 2;
    let mut op = DMatrix::<f64>::zeros(nn, nn);
    let mut rhs = DVector::<f64>::zeros(nn);
    for j in 0..n {
        for i in 0..=j {
            let row = packed_index(i, j);
            rhs[row] = 0.5 * (c[(i, j)] + c[(j, i)]);
            for k in 0..n {
                // (FᵀX)_ij = Σ_k F_ki X_kj ; (XF)_ij = Σ_k X_ik F_kj
                op[(row, packed_index(k, j))] += f[(k, i)];
                op[(row, packed_index(i, k))] += f[(k, j)];
            }
        }
    }
    let x = op.lu().solve(&rhs)?;
    if x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some(DMatrix::from_fn(n, n, |i, j| x[packed_index(i, j)]))
}

pub(super) fn complex_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = m.nrows();
    if n == 0 {
        return Some(Vec::new());
    }
    let schur = Schur::try_new(m.clone(), f64::EPSILON, 200 * n.max(10))?;
    let eig: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    eig.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(eig)
}

/// Largest real part of the eigenvalues, or `None` if the Schur iteration fails.
pub(super) fn spectral_abscissa(m: &DMatrix<f64>) -> Option<f64> {
    complex_eigenvalues(m).map(|eig| eig.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max))
}

/// `Ok(spectral abscissa)` if `m` is Hurwitz (`Ok(None)` if it was certified by the
/// Lyapunov test because the eigenvalue iteration failed), else `ClosedLoopNotHurwitz`.
pub(super) fn check_hurwitz(m: &DMatrix<f64>) -> Result<Option<f64>, CareError> {
    match spectral_abscissa(m) {
        Some(alpha) if alpha < 0.0 => Ok(Some(alpha)),
        Some(alpha) => Err(CareError::ClosedLoopNotHurwitz {
            max_real_part: Some(alpha),
        }),
        None if lyapunov_stable(m) => Ok(None),
        None => Err(CareError::ClosedLoopNotHurwitz {
            max_real_part: None,
        }),
    }
}

/// Lyapunov stability certificate: Fᵀ X + X F = −I has a positive definite solution.
pub(super) fn lyapunov_stable(f: &DMatrix<f64>) -> bool {
    let n = f.nrows();
    solve_lyapunov_sym(f, &(-DMatrix::<f64>::identity(n, n)))
        .and_then(Cholesky::new)
        .is_some()
}
