//! The Riccati residual, evaluated in the factored form (module documentation, step 1).

use super::*;

/// B̃ = B L⁻ᵀ for R = LLᵀ (so B R⁻¹ Bᵀ = B̃ B̃ᵀ).
pub(super) fn weighted_input(b: &DMatrix<f64>, chol: &Cholesky<f64, Dyn>) -> DMatrix<f64> {
    chol.l().solve_lower_triangular(&b.transpose()).map_or_else(
        || DMatrix::from_element(b.nrows(), b.ncols(), f64::NAN),
        |x| x.transpose(),
    )
}

/// Symmetrised residual AᵀP + PA − K̃ᵀK̃ + Q with K̃ = B̃ᵀP.
pub(super) fn riccati_residual(
    a: &DMatrix<f64>,
    kt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> DMatrix<f64> {
    let atp = a.tr_mul(p);
    let pgp = kt.tr_mul(kt);
    symmetrised(&(&atp + atp.transpose() - pgp + q))
}

/// Relative residual with the quadratic term evaluated as (B̃ᵀP)ᵀ(B̃ᵀP).
pub(super) fn residual_factored(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let atp = a.tr_mul(p);
    let pa = p * a;
    let kt = bt.tr_mul(p);
    let pgp = kt.tr_mul(&kt);
    let num = (&atp + &pa - &pgp + q).norm();
    if num == 0.0 {
        return 0.0;
    }
    num / (atp.norm() + pa.norm() + pgp.norm() + q.norm())
}
