//! Symplectic balancing, the Hamiltonian matrix and its matrix sign function (module
//! documentation, steps 2–3).

use super::*;

/// Exponents e_i of the diagonal scaling D = diag(2^e_i) balancing the Hamiltonian matrix
/// symplectically: column i of A and Q grow by d_i, row i of A and G shrink by d_i.
pub(super) fn balancing_exponents(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Vec<i32> {
    const MAX_EXP: i32 = 200;
    let n = a.nrows();
    let (mut a, mut g, mut q) = (a.clone(), g.clone(), q.clone());
    let mut exps = vec![0i32; n];
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for k in 0..n {
                if k != i {
                    c += a[(k, i)].abs();
                    r += a[(i, k)].abs();
                }
                c += q[(k, i)].abs();
                r += g[(i, k)].abs();
            }
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let e = ((0.5 * (r / c).log2()).round() as i32)
                .clamp(-MAX_EXP - exps[i], MAX_EXP - exps[i]);
            if e == 0 {
                continue;
            }
            let f = 2f64.powi(e);
            if c * f + r / f >= 0.95 * (c + r) {
                continue;
            }
            a.column_mut(i).scale_mut(f);
            a.row_mut(i).scale_mut(1.0 / f);
            g.column_mut(i).scale_mut(1.0 / f);
            g.row_mut(i).scale_mut(1.0 / f);
            q.column_mut(i).scale_mut(f);
            q.row_mut(i).scale_mut(f);
            exps[i] += e;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    exps
}

pub(super) fn hamiltonian(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    h
}

/// Re-imposes the Hamiltonian structure Z = [[E, F], [G, −Eᵀ]] with F, G symmetric.
pub(super) fn make_hamiltonian(z: &mut DMatrix<f64>) {
    let n = z.nrows() / 2;
    let e = (z.view((0, 0), (n, n)) - z.view((n, n), (n, n)).transpose()) * 0.5;
    let f = symmetrised(&z.view((0, n), (n, n)).into_owned());
    let g = symmetrised(&z.view((n, 0), (n, n)).into_owned());
    z.view_mut((n, n), (n, n)).copy_from(&(-e.transpose()));
    z.view_mut((0, 0), (n, n)).copy_from(&e);
    z.view_mut((0, n), (n, n)).copy_from(&f);
    z.view_mut((n, 0), (n, n)).copy_from(&g);
}

pub(super) fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

pub(super) enum SignFailure {
    Singular,
    NotConverged(usize),
}

/// Matrix sign function of a Hamiltonian matrix by the determinant-scaled Newton iteration.
pub(super) fn matrix_sign(
    h: &DMatrix<f64>,
    max_iter: usize,
) -> Result<(DMatrix<f64>, usize), SignFailure> {
    let dim = h.nrows() as f64;
    let mut z = h.clone();
    let mut scaling = true;
    let mut prev_change = f64::INFINITY;
    let mut finishing = false;
    for it in 1..=max_iter {
        let lu = z.clone().lu();
        let u = lu.u();
        let mut log_det = 0.0;
        for i in 0..u.nrows() {
            let piv = u[(i, i)].abs();
            if piv == 0.0 || !piv.is_finite() {
                return Err(SignFailure::Singular);
            }
            log_det += piv.ln();
        }
        let Some(z_inv) = lu.try_inverse() else {
            return Err(SignFailure::Singular);
        };
        let c = if scaling { (-log_det / dim).exp() } else { 1.0 };
        let mut z_new = (&z * c + z_inv * (1.0 / c)) * 0.5;
        make_hamiltonian(&mut z_new);
        let change = norm1(&(&z_new - &z)) / norm1(&z_new);
        z = z_new;
        if !change.is_finite() || z.iter().any(|x| !x.is_finite()) {
            return Err(SignFailure::Singular);
        }
        if finishing {
            return Ok((z, it));
        }
        if change < 1e-2 {
            // Close to convergence: unscaled steps converge quadratically.
            scaling = false;
        }
        if change <= 1e-10 {
            // One more step takes the error from ~change to ~change².
            finishing = true;
        } else if !scaling && change < 1e-6 && change >= prev_change {
            // Stagnation at the rounding level.
            return Ok((z, it));
        }
        prev_change = change;
    }
    Err(SignFailure::NotConverged(max_iter))
}

/// P from W = sign(H): least-squares solution of [W12; W22 + I] P = −[W11 + I; W21].
pub(super) fn graph_solution(w: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let n = w.nrows() / 2;
    let mut lhs = DMatrix::zeros(2 * n, n);
    let mut rhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&w.view((n, n), (n, n)));
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, 0), (n, n)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&w.view((n, 0), (n, n)));
    for i in 0..n {
        lhs[(n + i, i)] += 1.0;
        rhs[(i, i)] += 1.0;
    }
    let svd = SVD::new(lhs, true, true);
    let s = &svd.singular_values;
    let (smax, smin) = (s.max(), s.min());
    if smin.is_nan() || smin <= 16.0 * (2 * n) as f64 * f64::EPSILON * smax {
        return Err(format!(
            "the stable invariant subspace of the Hamiltonian matrix is not the graph of a \
             matrix (relative smallest singular value {:.1e}): (A, B) is not stabilisable, or the \
             problem is too badly scaled to be solved in double precision",
            smin / smax
        ));
    }
    let p = svd
        .solve(&(-rhs), 0.0)
        .map_err(|e| format!("internal error in the least-squares solve: {e}"))?;
    Ok(symmetrised(&p))
}
