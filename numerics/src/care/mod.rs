//! Continuous-time algebraic Riccati equation (CARE) and the LQR gain.
//!
//! Solves
//!
//! ```text
//! AᵀP + PA − P B R⁻¹ Bᵀ P + Q = 0
//! ```
//!
//! for the unique symmetric positive semidefinite **stabilising** solution `P`
//! (`A − B R⁻¹ Bᵀ P` Hurwitz) and gives the LQR gain `K = R⁻¹ Bᵀ P` of the state
//! feedback `u = −K x`, which minimises `∫ (xᵀQx + uᵀRu) dt` (used by Fu, Ai & Chen 2021,
//! Eqs. (42)–(45), for the fast and slow subsystems).
//!
//! # Method
//!
//! 1. **Validation.** Shapes, finiteness, `Q = Qᵀ ⪰ 0` and `R = Rᵀ ≻ 0` (within
//!    tolerances; `Q` and `R` are then symmetrised). With the Cholesky factor `R = LLᵀ`,
//!    `B̃ = B L⁻ᵀ` so that `G = B R⁻¹ Bᵀ = B̃B̃ᵀ`. The quadratic term of every residual is
//!    evaluated as `(B̃ᵀP)ᵀ(B̃ᵀP)`, never as `P G P`: when `P` is ill-conditioned (`G` large
//!    where `P` is small) the explicit product cancels catastrophically and the residual
//!    cannot be driven below ~1e-8 (SciPy's `solve_continuous_are` shows exactly this
//!    floor on some of the random test systems; with the factored form Newton reaches
//!    ~1e-12 on them).
//! 2. **Symplectic balancing.** A diagonal state scaling `x = D x̃` with `D` a power of two
//!    (so every scaling is exact in floating point) that balances the row and column norms
//!    of the Hamiltonian matrix `H = [[A, −G], [−Q, −Aᵀ]]` while keeping it Hamiltonian
//!    (`diag(D⁻¹, D) H diag(D, D⁻¹)`). For the flexible-robot subsystems this turns the
//!    `[[0, I], [−ω², 0]]` blocks (ω up to ~220 rad/s) and weights of 10⁴ vs 1 into
//!    entries of comparable size. Measured on the 6 × 6 test systems, it lowers the
//!    residual of the unrefined sign-function solution from ~6e-4 to ~1e-13, and on
//!    random systems with states in badly mixed units (factors 1e-3…1e3) it turns 6 of
//!    100 failures into 1 (an intrinsically ill-conditioned case with cond(P) ≈ 1e10
//!    before rescaling).
//! 3. **Matrix sign function** of the balanced `H` by the Newton iteration
//!    `Z ← (cZ + (cZ)⁻¹)/2` with determinant scaling `c = |det Z|^(−1/2n)`
//!    (Byers 1987; Gardiner & Laub 1986), re-imposing the Hamiltonian structure after
//!    every step. Its stable invariant subspace `null(sign(H) + I)` is the graph of `P`:
//!    `P` solves the full-rank least-squares problem `[W₁₂; W₂₂ + I] P = −[W₁₁ + I; W₂₁]`
//!    (solved by SVD, which also detects a stable subspace that is not a graph, i.e. a
//!    non-stabilisable pair (A, B)). The sign iteration needs no eigenvalue reordering,
//!    converges globally and quadratically whenever `H` has no eigenvalues on the
//!    imaginary axis — exactly the condition for a stabilising solution to exist — and
//!    fails loudly (singular or non-convergent iterates) otherwise.
//! 4. **Newton refinement** (Kleinman 1968, in correction form): with
//!    `A_cl = A − GP`, solve the Lyapunov equation `A_clᵀ Δ + Δ A_cl = −Res(P)` and set
//!    `P ← P + Δ`, until the relative residual is below
//!    [`CareOptions::target_residual`] (default 10⁻¹²) or stops improving (at least one
//!    step is always taken). This removes the (condition-dependent) error of the sign
//!    function; it usually takes 1–3 steps.
//!    The Lyapunov equations are solved by vectorisation on the `n(n+1)/2` unknowns of the
//!    symmetric `Δ` with an LU factorisation — `O(n⁶)` work, negligible for the sizes of
//!    this project (n = 6 and n = 14, a 105 × 105 system) and acceptable up to n ≈ 40 at
//!    initialisation time.
//! 5. **Certification.** The relative residual
//!    ‖AᵀP + PA − PGP + Q‖_F / (‖AᵀP‖_F + ‖PA‖_F + ‖PGP‖_F + ‖Q‖_F) must be at most
//!    [`CareOptions::max_residual`] and the closed loop `A − BK` must be Hurwitz (largest
//!    real part of its eigenvalues negative; if the eigenvalue iteration does not converge,
//!    a Lyapunov test `A_clᵀX + XA_cl = −I, X ≻ 0` is used instead). A symmetric `P` that
//!    satisfies the Riccati equation and makes `A − BK` Hurwitz *is* the unique
//!    stabilising solution (and is then automatically positive semidefinite), so a
//!    returned `Ok` is a checked answer, never a silent wrong one.
//!
//! When a step fails, the inputs are examined (PBH tests on the eigenvalues of `A` with
//! non-negative real part, and the eigenvalues of `H` near the imaginary axis) so that a
//! problem without a stabilising solution is reported as
//! [`CareError::NoStabilisingSolution`] with the offending mode.
//!
//! The ordered real-Schur (Laub) method was not chosen because nalgebra has no eigenvalue
//! reordering, and a hand-written swap of 2 × 2 blocks is fragile for the near-imaginary
//! eigenvalue pairs of lightly damped flexible modes.
//!
//! Everything here is dynamically sized ([`DMatrix`]) and allocates: it runs once at
//! initialisation, never per integration step. [`solve_care_fixed`] and
//! [`lqr_gain_fixed`] wrap it for fixed-size nalgebra matrices.

mod diagnosis;
mod error;
mod lyapunov;
mod residual;
mod sign;
#[cfg(test)]
mod tests;
mod validation;

pub use error::CareError;

use diagnosis::*;
use lyapunov::*;
use residual::*;
use sign::*;
use validation::*;

use nalgebra::{Cholesky, Complex, DMatrix, DVector, Dyn, SMatrix, SVD, Schur, SymmetricEigen};

/// Tuning knobs of [`solve_care_with`]. The [`Default`] suits well-posed problems.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CareOptions {
    /// Newton refinement stops once the relative residual is at most this (default 1e-12).
    pub target_residual: f64,
    /// A solution with a larger relative residual is rejected with
    /// [`CareError::InaccurateSolution`] (default 1e-9).
    pub max_residual: f64,
    /// Iteration budget of the matrix-sign-function iteration (default 100).
    pub max_sign_iterations: usize,
    /// Maximum number of Newton refinement steps (default 20). At least one step is taken
    /// unless this is 0.
    pub max_newton_iterations: usize,
    /// Relative tolerance for the symmetry of `Q` and `R` and the semidefiniteness of `Q`
    /// (default 1e-10).
    pub symmetry_tolerance: f64,
    /// Apply symplectic balancing before the sign iteration (default `true`).
    pub balance: bool,
}

impl Default for CareOptions {
    fn default() -> Self {
        Self {
            target_residual: 1e-12,
            max_residual: 1e-9,
            max_sign_iterations: 100,
            max_newton_iterations: 20,
            symmetry_tolerance: 1e-10,
            balance: true,
        }
    }
}

/// Solution of the Riccati equation with diagnostics, returned by [`solve_care_with`].
#[derive(Debug, Clone, PartialEq)]
pub struct CareSolution {
    /// Stabilising solution `P` (n × n, symmetric positive semidefinite).
    pub p: DMatrix<f64>,
    /// LQR gain `K = R⁻¹ Bᵀ P` (m × n) of the feedback `u = −K x`.
    pub k: DMatrix<f64>,
    /// Relative residual of `P`, see [`relative_residual`].
    pub relative_residual: f64,
    /// Largest real part of the eigenvalues of `A − BK` (negative). `None` if the
    /// eigenvalue iteration did not converge and stability was certified by a Lyapunov
    /// test instead.
    pub closed_loop_abscissa: Option<f64>,
    /// Iterations of the matrix-sign-function iteration.
    pub sign_iterations: usize,
    /// Newton refinement steps taken.
    pub newton_iterations: usize,
}

/// Stabilising solution `P` of `AᵀP + PA − P B R⁻¹ Bᵀ P + Q = 0`, with default
/// [`CareOptions`].
///
/// `a` is n × n, `b` n × m, `q` n × n symmetric positive semidefinite, `r` m × m symmetric
/// positive definite (n, m ≥ 1).
///
/// # Errors
/// See [`CareError`]; an `Ok` result has been checked to satisfy the equation to a relative
/// residual ≤ 1e-9 and to make `A − B R⁻¹ Bᵀ P` Hurwitz.
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, CareError> {
    solve_care_with(a, b, q, r, &CareOptions::default()).map(|s| s.p)
}

/// LQR gain `K = R⁻¹ Bᵀ P` (m × n, feedback `u = −K x`) and the Riccati solution `P`,
/// with default [`CareOptions`].
///
/// # Errors
/// As [`solve_care`].
pub fn lqr_gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), CareError> {
    solve_care_with(a, b, q, r, &CareOptions::default()).map(|s| (s.k, s.p))
}

/// [`solve_care`] for fixed-size matrices: `A` N × N, `B` N × M, `Q` N × N, `R` M × M.
///
/// # Errors
/// As [`solve_care`].
pub fn solve_care_fixed<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    q: &SMatrix<f64, N, N>,
    r: &SMatrix<f64, M, M>,
) -> Result<SMatrix<f64, N, N>, CareError> {
    lqr_gain_fixed(a, b, q, r).map(|(_, p)| p)
}

/// [`lqr_gain`] for fixed-size matrices: returns `(K, P)` with `K` M × N and `P` N × N.
///
/// # Errors
/// As [`solve_care`].
pub fn lqr_gain_fixed<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SMatrix<f64, N, M>,
    q: &SMatrix<f64, N, N>,
    r: &SMatrix<f64, M, M>,
) -> Result<(SMatrix<f64, M, N>, SMatrix<f64, N, N>), CareError> {
    let sol = solve_care_with(
        &DMatrix::from_column_slice(N, N, a.as_slice()),
        &DMatrix::from_column_slice(N, M, b.as_slice()),
        &DMatrix::from_column_slice(N, N, q.as_slice()),
        &DMatrix::from_column_slice(M, M, r.as_slice()),
        &CareOptions::default(),
    )?;
    Ok((
        SMatrix::<f64, M, N>::from_column_slice(sol.k.as_slice()),
        SMatrix::<f64, N, N>::from_column_slice(sol.p.as_slice()),
    ))
}

/// Relative residual of a candidate solution `p`:
///
/// ```text
/// ‖AᵀP + PA − P B R⁻¹ Bᵀ P + Q‖_F / (‖AᵀP‖_F + ‖PA‖_F + ‖P B R⁻¹ Bᵀ P‖_F + ‖Q‖_F)
/// ```
///
/// (0 if numerator and denominator vanish). A backward-error-like measure in [0, 1]:
/// values near machine precision mean `p` solves the equation as well as rounding allows.
/// `P B R⁻¹ Bᵀ P` is evaluated as `(L⁻¹BᵀP)ᵀ(L⁻¹BᵀP)` with `R = LLᵀ` (see the module
/// documentation for why).
///
/// Returns NaN if the dimensions are inconsistent or `(R + Rᵀ)/2` is not positive
/// definite.
pub fn relative_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n
        || b.nrows() != n
        || q.shape() != (n, n)
        || r.shape() != (m, m)
        || p.shape() != (n, n)
    {
        return f64::NAN;
    }
    let Some(chol) = Cholesky::new(symmetrised(r)) else {
        return f64::NAN;
    };
    residual_factored(a, &weighted_input(b, &chol), q, p)
}

/// [`solve_care`] with explicit options, returning the solution with diagnostics.
///
/// # Errors
/// See [`CareError`].
pub fn solve_care_with(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
) -> Result<CareSolution, CareError> {
    let n = check_shapes(a, b, q, r)?;
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(name, mat)?;
    }
    let q = checked_q(q, opts.symmetry_tolerance)?;
    let chol = checked_r(r, opts.symmetry_tolerance)?;
    // B̃ = B L⁻ᵀ with R = LLᵀ, so that G = B R⁻¹ Bᵀ = B̃ B̃ᵀ. The quadratic term is always
    // evaluated as (B̃ᵀP)ᵀ(B̃ᵀP): forming G explicitly loses accuracy when P is
    // ill-conditioned (G large where P is small).
    let bt = weighted_input(b, &chol);
    let bal = Balanced::new(a, &bt, &q, n, opts.balance);
    let (p0, sign_iterations) = bal.sign_solution(opts.max_sign_iterations)?;

    // Newton–Kleinman refinement in the balanced coordinates; the stopping test uses the
    // residual in the user's coordinates.
    let resid = |ps: &DMatrix<f64>| residual_factored(a, &bt, &q, &bal.unscale(ps));
    let (best, best_res, newton_iterations) = bal.refine(p0, resid, opts);

    let p = bal.unscale(&best);
    let k = chol.solve(&(b.transpose() * &p));
    let a_cl = a - b * &k;
    let closed_loop_abscissa = match check_hurwitz(&a_cl) {
        Ok(alpha) => alpha,
        Err(err) => return Err(bal.diagnose(err)),
    };
    if best_res.is_nan() || best_res > opts.max_residual {
        let err = CareError::InaccurateSolution {
            relative_residual: best_res,
            tolerance: opts.max_residual,
        };
        return Err(bal.diagnose(err));
    }
    Ok(CareSolution {
        p,
        k,
        relative_residual: best_res,
        closed_loop_abscissa,
        sign_iterations,
        newton_iterations,
    })
}

/// The problem in symplectically balanced coordinates: A, B̃ and Q scaled by exact powers
/// of two `d` (state i scaled by 1/d_i), so that the scaling itself rounds nothing.
struct Balanced {
    d: Vec<f64>,
    a: DMatrix<f64>,
    bt: DMatrix<f64>,
    q: DMatrix<f64>,
}

impl Balanced {
    fn new(a: &DMatrix<f64>, bt: &DMatrix<f64>, q: &DMatrix<f64>, n: usize, balance: bool) -> Self {
        let exps = if balance {
            balancing_exponents(a, &(bt * bt.transpose()), q)
        } else {
            vec![0; n]
        };
        let d: Vec<f64> = exps.iter().map(|&e| 2f64.powi(e)).collect();
        Self {
            a: DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]),
            bt: DMatrix::from_fn(n, bt.ncols(), |i, j| bt[(i, j)] / d[i]),
            q: DMatrix::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]),
            d,
        }
    }

    /// P in the user's coordinates from P in the balanced ones.
    fn unscale(&self, ps: &DMatrix<f64>) -> DMatrix<f64> {
        let (n, d) = (self.d.len(), &self.d);
        DMatrix::from_fn(n, n, |i, j| ps[(i, j)] / (d[i] * d[j]))
    }

    /// `err` with the diagnosis of why the balanced problem has no stabilising solution.
    fn diagnose(&self, err: CareError) -> CareError {
        diagnose(&self.a, &self.bt, &self.q, err)
    }

    /// The stabilising solution from the matrix sign function of the Hamiltonian, and the
    /// number of sign iterations it took.
    fn sign_solution(&self, max_iterations: usize) -> Result<(DMatrix<f64>, usize), CareError> {
        let g = &self.bt * self.bt.transpose();
        let h = hamiltonian(&self.a, &g, &self.q);
        let (w, sign_iterations) = match matrix_sign(&h, max_iterations) {
            Ok(ok) => ok,
            Err(SignFailure::Singular) => {
                let err = CareError::NoStabilisingSolution {
                    reason: "the Hamiltonian matrix [[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]] is singular, so \
                             it has an eigenvalue on the imaginary axis"
                        .to_owned(),
                };
                return Err(self.diagnose(err));
            }
            Err(SignFailure::NotConverged(iterations)) => {
                let err = CareError::NotConverged {
                    method: "the matrix-sign-function iteration on the Hamiltonian matrix",
                    iterations,
                };
                return Err(self.diagnose(err));
            }
        };
        match graph_solution(&w) {
            Ok(p) => Ok((p, sign_iterations)),
            Err(reason) => Err(self.diagnose(CareError::NoStabilisingSolution { reason })),
        }
    }

    /// Newton–Kleinman steps from `p_s`: at least one (it is cheap and usually gains one or
    /// two digits), then until the target residual is met or the residual (`resid`, in the
    /// user's coordinates) stops improving. Returns the best iterate, its residual and the
    /// number of steps.
    fn refine(
        &self,
        mut p_s: DMatrix<f64>,
        resid: impl Fn(&DMatrix<f64>) -> f64,
        opts: &CareOptions,
    ) -> (DMatrix<f64>, f64, usize) {
        let mut best_res = resid(&p_s);
        let mut best = p_s.clone();
        let mut newton_iterations = 0;
        let mut non_improving = 0;
        while newton_iterations < opts.max_newton_iterations
            && (best_res.is_nan()
                || best_res > opts.target_residual
                || (newton_iterations == 0 && best_res > 0.0))
        {
            let kt = self.bt.tr_mul(&p_s);
            let a_cl = &self.a - &self.bt * &kt;
            let res_mat = riccati_residual(&self.a, &kt, &self.q, &p_s);
            let Some(delta) = solve_lyapunov_sym(&a_cl, &(-res_mat)) else {
                break;
            };
            p_s = symmetrised(&(&p_s + delta));
            newton_iterations += 1;
            let res = resid(&p_s);
            if !res.is_finite() {
                break;
            }
            if res < best_res || !best_res.is_finite() {
                best_res = res;
                best.copy_from(&p_s);
                non_improving = 0;
            } else {
                non_improving += 1;
                if non_improving >= 2 {
                    break;
                }
            }
        }
        (best, best_res, newton_iterations)
    }
}
