//! Diagnosis of a failure: PBH tests and the Hamiltonian eigenvalues near the imaginary
//! axis, and readable numbers.

use super::*;

pub(super) fn smallest_singular_value(m: DMatrix<Complex<f64>>) -> Option<f64> {
    SVD::try_new(m, false, false, f64::EPSILON, 10_000).map(|s| s.singular_values.min())
}

/// A number for messages: fixed-point in a readable range, scientific otherwise.
pub(super) fn fmt_num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_owned()
        } else {
            s.to_owned()
        }
    } else {
        format!("{x:.4e}")
    }
}

pub(super) fn fmt_complex(z: Complex<f64>) -> String {
    if z.im == 0.0 {
        fmt_num(z.re)
    } else {
        let sign = if z.im < 0.0 { '−' } else { '+' };
        format!("{} {sign} {}i", fmt_num(z.re), fmt_num(z.im.abs()))
    }
}

/// Looks for the structural reason why no stabilising solution exists; returns it as
/// `NoStabilisingSolution`, or `err` unchanged if none is found.
///
/// Works on balanced data (A, B̃ = B L⁻ᵀ, Q after a balancing diagonal state scaling, even
/// if [`CareOptions::balance`] is off), with the columns of B̃ and the matrix Q normalised
/// to the size of A, so that the rank tolerances do not depend on the units of states and
/// inputs.
pub(super) fn diagnose(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    err: CareError,
) -> CareError {
    const AXIS_TOL: f64 = 1e-7;
    const RANK_TOL: f64 = 1e-7;
    let n = a.nrows();
    let m = bt.ncols();
    let exps = balancing_exponents(a, &(bt * bt.transpose()), q);
    let d: Vec<f64> = exps.iter().map(|&e| 2f64.powi(e)).collect();
    let a = &DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
    let q = &DMatrix::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]);
    let a_norm = a.norm();
    let size = if a_norm > 0.0 { a_norm } else { 1.0 };
    let bt = DMatrix::from_fn(n, m, |i, j| bt[(i, j)] / d[i]);
    let h = hamiltonian(a, &(&bt * bt.transpose()), q);
    let mut b = bt;
    for mut col in b.column_iter_mut() {
        let norm = col.norm();
        if norm > 0.0 {
            col *= size / norm;
        }
    }
    let q_norm = q.norm();
    let q = if q_norm > 0.0 {
        q * (size / q_norm)
    } else {
        q.clone()
    };
    let to_c = |x: f64| Complex::new(x, 0.0);
    let shifted = |i: usize, j: usize, lambda: Complex<f64>| {
        to_c(a[(i, j)]) - if i == j { lambda } else { to_c(0.0) }
    };
    if let Some(eig) = complex_eigenvalues(a) {
        for &lambda in &eig {
            if lambda.re < -AXIS_TOL * size {
                continue;
            }
            // PBH test: rank [A − λI, B] < n ⇔ λ uncontrollable.
            let pbh = DMatrix::from_fn(n, n + m, |i, j| {
                if j < n {
                    shifted(i, j, lambda)
                } else {
                    to_c(b[(i, j - n)])
                }
            });
            if let Some(s) = smallest_singular_value(pbh).filter(|&s| s <= RANK_TOL * size) {
                return CareError::NoStabilisingSolution {
                    reason: format!(
                        "the mode λ = {} of A is not asymptotically stable and not \
                         controllable from B (relative PBH singular value {:.1e}), so (A, B) \
                         is not stabilisable",
                        fmt_complex(lambda),
                        s / size
                    ),
                };
            }
            if lambda.re.abs() <= AXIS_TOL * size {
                // Detectability on the imaginary axis: rank [A − λI; Q] < n.
                let pbh = DMatrix::from_fn(2 * n, n, |i, j| {
                    if i < n {
                        shifted(i, j, lambda)
                    } else {
                        to_c(q[(i - n, j)])
                    }
                });
                if let Some(s) = smallest_singular_value(pbh).filter(|&s| s <= RANK_TOL * size) {
                    return CareError::NoStabilisingSolution {
                        reason: format!(
                            "the mode λ = {} of A lies on the imaginary axis and is not \
                             observed by the weight Q (relative PBH singular value {:.1e}), \
                             so the Hamiltonian matrix has eigenvalues on the imaginary axis",
                            fmt_complex(lambda),
                            s / size
                        ),
                    };
                }
            }
        }
    }
    if let Some(eig) = complex_eigenvalues(&h) {
        let h_norm = h.norm();
        if let Some(&mu) = eig
            .iter()
            .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
            .filter(|mu| mu.re.abs() <= 1e-8 * h_norm)
        {
            return CareError::NoStabilisingSolution {
                reason: format!(
                    "the Hamiltonian matrix has the eigenvalue {} on (or numerically on) \
                     the imaginary axis",
                    fmt_complex(mu)
                ),
            };
        }
    }
    err
}
