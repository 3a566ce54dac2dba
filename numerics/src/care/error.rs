//! Why a Riccati equation could not be solved.

use super::fmt_num;

/// Reason why the Riccati equation could not be solved.
///
/// The messages are meant for end users (they are shown in FMU logs).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CareError {
    /// A matrix has the wrong shape.
    #[error(
        "LQR/Riccati equation: dimension mismatch: matrix {matrix} is {rows}×{cols} but {expected}"
    )]
    DimensionMismatch {
        /// Which matrix (`"A"`, `"B"`, `"Q"` or `"R"`).
        matrix: &'static str,
        /// Its number of rows.
        rows: usize,
        /// Its number of columns.
        cols: usize,
        /// What was expected, in words.
        expected: String,
    },
    /// A matrix contains NaN or ±∞.
    #[error(
        "LQR/Riccati equation: matrix {matrix} has a non-finite entry {value} at row {row}, \
            column {col} (0-based)"
    )]
    NonFinite {
        /// Which matrix.
        matrix: &'static str,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
        /// The entry itself.
        value: f64,
    },
    /// `Q` is not symmetric (relative to its size).
    #[error(
        "LQR/Riccati equation: the state weight Q is not symmetric (‖Q − Qᵀ‖/‖Q‖ = \
            {relative_asymmetry:.3e})"
    )]
    QNotSymmetric {
        /// ‖Q − Qᵀ‖_F / ‖Q‖_F.
        relative_asymmetry: f64,
    },
    /// `Q` has a (significantly) negative eigenvalue.
    #[error("LQR/Riccati equation: the state weight Q is not positive semidefinite (smallest \
        eigenvalue {}, largest \
        eigenvalue magnitude {})", fmt_num(*.min_eigenvalue), fmt_num(*.max_abs_eigenvalue))]
    QNotPositiveSemidefinite {
        /// Smallest eigenvalue of `(Q + Qᵀ)/2`.
        min_eigenvalue: f64,
        /// Largest eigenvalue magnitude of `(Q + Qᵀ)/2`.
        max_abs_eigenvalue: f64,
    },
    /// `R` is not symmetric (relative to its size).
    #[error(
        "LQR/Riccati equation: the input weight R is not symmetric (‖R − Rᵀ‖/‖R‖ = \
            {relative_asymmetry:.3e})"
    )]
    RNotSymmetric {
        /// ‖R − Rᵀ‖_F / ‖R‖_F.
        relative_asymmetry: f64,
    },
    /// `R` is not positive definite, or so ill-conditioned that it is numerically singular.
    #[error("LQR/Riccati equation: the input weight R is not positive definite or is numerically \
        singular (eigenvalues between {} \
        and {})", fmt_num(*.min_eigenvalue), fmt_num(*.max_eigenvalue))]
    RNotPositiveDefinite {
        /// Smallest eigenvalue of `(R + Rᵀ)/2`.
        min_eigenvalue: f64,
        /// Largest eigenvalue of `(R + Rᵀ)/2`.
        max_eigenvalue: f64,
    },
    /// The Riccati equation has no stabilising solution: `(A, B)` is not stabilisable, or
    /// `(A, Q)` has an unobservable mode on the imaginary axis; equivalently the
    /// Hamiltonian matrix has eigenvalues on (or numerically on) the imaginary axis, or its
    /// stable invariant subspace is not the graph of a matrix.
    #[error("LQR/Riccati equation: no stabilising solution exists: {reason}")]
    NoStabilisingSolution {
        /// Human-readable explanation naming the offending mode when it could be found.
        reason: String,
    },
    /// An iteration did not converge within its iteration budget.
    #[error("LQR/Riccati equation: {method} did not converge in {iterations} iterations")]
    NotConverged {
        /// Which iteration.
        method: &'static str,
        /// Iterations performed.
        iterations: usize,
    },
    /// The computed solution does not satisfy the Riccati equation accurately enough.
    #[error(
        "LQR/Riccati equation: the computed solution is not accurate enough (relative residual \
            {relative_residual:.3e} > tolerance {tolerance:.3e}); the problem is too \
            ill-conditioned, try rescaling states, inputs or weights"
    )]
    InaccurateSolution {
        /// Relative residual achieved.
        relative_residual: f64,
        /// Tolerance ([`CareOptions::max_residual`](super::CareOptions::max_residual)).
        tolerance: f64,
    },
    /// The closed loop `A − BK` of the computed solution is not Hurwitz.
    #[error(
        "LQR/Riccati equation: the closed loop A − BK is not asymptotically stable ({})",
        hurwitz_detail(.max_real_part)
    )]
    ClosedLoopNotHurwitz {
        /// Largest real part of the eigenvalues of `A − BK`, if they could be computed.
        max_real_part: Option<f64>,
    },
}

/// The detail of [`CareError::ClosedLoopNotHurwitz`].
fn hurwitz_detail(max_real_part: &Option<f64>) -> String {
    match max_real_part {
        Some(re) => format!("largest real part of its eigenvalues: {}", fmt_num(*re)),
        None => "Lyapunov test failed".into(),
    }
}
