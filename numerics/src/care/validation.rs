//! Validation of the inputs: shapes, finiteness, symmetry and definiteness of Q and R.

use super::*;

/// Checks the shapes and returns n.
pub(super) fn check_shapes(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<usize, CareError> {
    let mismatch = |matrix, m: &DMatrix<f64>, expected: String| CareError::DimensionMismatch {
        matrix,
        rows: m.nrows(),
        cols: m.ncols(),
        expected,
    };
    let n = a.nrows();
    if n == 0 || a.ncols() != n {
        return Err(mismatch(
            "A",
            a,
            "it must be square and non-empty (n × n, n ≥ 1)".to_owned(),
        ));
    }
    let m = b.ncols();
    if b.nrows() != n || m == 0 {
        return Err(mismatch(
            "B",
            b,
            format!("it must be {n}×m with m ≥ 1 (A is {n}×{n})"),
        ));
    }
    if q.shape() != (n, n) {
        return Err(mismatch("Q", q, format!("it must be {n}×{n} like A")));
    }
    if r.shape() != (m, m) {
        return Err(mismatch(
            "R",
            r,
            format!("it must be {m}×{m} (B has {m} columns)"),
        ));
    }
    Ok(n)
}

pub(super) fn check_finite(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), CareError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(CareError::NonFinite {
                    matrix,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

pub(super) fn symmetrised(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

pub(super) fn relative_asymmetry(m: &DMatrix<f64>) -> f64 {
    let norm = m.norm();
    if norm == 0.0 {
        0.0
    } else {
        (m - m.transpose()).norm() / norm
    }
}

pub(super) fn symmetric_eigenvalues(m: &DMatrix<f64>) -> Option<DVector<f64>> {
    let iters = 1000 * m.nrows().max(1);
    SymmetricEigen::try_new(m.clone(), f64::EPSILON, iters).map(|e| e.eigenvalues)
}

/// Returns the symmetrised Q.
pub(super) fn checked_q(q: &DMatrix<f64>, tol: f64) -> Result<DMatrix<f64>, CareError> {
    let relative_asymmetry = relative_asymmetry(q);
    if relative_asymmetry > tol {
        return Err(CareError::QNotSymmetric { relative_asymmetry });
    }
    let q = symmetrised(q);
    let eig = symmetric_eigenvalues(&q).ok_or(CareError::NotConverged {
        method: "the symmetric eigenvalue iteration on Q",
        iterations: 1000 * q.nrows(),
    })?;
    let min = eig.min();
    let max_abs = eig.amax();
    if min < -tol * max_abs {
        return Err(CareError::QNotPositiveSemidefinite {
            min_eigenvalue: min,
            max_abs_eigenvalue: max_abs,
        });
    }
    Ok(q)
}

/// Returns the Cholesky factorisation of the symmetrised R.
pub(super) fn checked_r(r: &DMatrix<f64>, tol: f64) -> Result<Cholesky<f64, Dyn>, CareError> {
    let relative_asymmetry = relative_asymmetry(r);
    if relative_asymmetry > tol {
        return Err(CareError::RNotSymmetric { relative_asymmetry });
    }
    let r = symmetrised(r);
    let eig = symmetric_eigenvalues(&r).ok_or(CareError::NotConverged {
        method: "the symmetric eigenvalue iteration on R",
        iterations: 1000 * r.nrows(),
    })?;
    let (min, max) = (eig.min(), eig.max());
    let not_pd = CareError::RNotPositiveDefinite {
        min_eigenvalue: min,
        max_eigenvalue: max,
    };
    // Condition numbers beyond ~1e14 make R⁻¹ meaningless in double precision.
    if min.is_nan() || min <= 1e-14 * max {
        return Err(not_pd);
    }
    Cholesky::new(r).ok_or(not_pd)
}
