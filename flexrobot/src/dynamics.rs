//! Equations of motion of the fully flexible space robot (paper Eq. (6)–(11)).
//!
//! ```text
//! D(x) ẍ + h(x, ẋ) + [k_b q_b, 0, −τ, K_δ δ] = [0, τ0 + d0, 0₂, 0₄]     (9)
//! J_m q̈_m + τ = τ_m + d_m                                              (10)
//! τ = K_m σ,  σ = q_m − q_j                                             (11)
//! ```
//!
//! With the system centre of mass fixed at the origin (ṙ_C = 0, Eq. (3)), the base
//! position is eliminated: r0 = −U/m with U = Σ_k ρ_k ∫ u_k ds, and the kinetic energy
//! (Eq. (6)) becomes T = ½J0 q̇0² + ½ Σ_k ρ_k ∫ |u̇_k|² ds − ½ |U̇|²/m. Hence
//!
//! ```text
//! D = J0 e_q0 e_q0ᵀ + Σ_k Σ_ab M^k_ab G_aᵀ G_b − BᵀB/m,     B = Σ_k Σ_a m^k_a G_a
//! h =                 Σ_k Σ_ab M^k_ab G_aᵀ (Ġ_b ẋ) − Bᵀ b/m, b = Σ_k Σ_a m^k_a Ġ_a ẋ
//! ```
//!
//! (Lagrange's equations of T = ½∫ρ|ṙ|² give ∫ρ Jᵀ(J ẍ + J̇ ẋ)); see `docs/MODEL.md`.
//! [`Robot::mass_and_bias_by_particles`] evaluates these sums as written;
//! [`Robot::mass_and_bias`] evaluates the same D and h as straight-line code generated from
//! the Lagrangian ([`crate::generated::lagrangian`]), about five times cheaper, and is what
//! the model uses.

use crate::generated::lagrangian::{self, N_COEFFICIENTS};
use crate::generated::mass_solve;
use crate::kinematics::{LinkIntegrals, N_SHAPES, link_vectors};
use crate::params::{ParamError, Params};
use crate::state::{DELTA, Mat8, N_DOF, N_X, Q0, Q1, QB, QM, State, Vec8, joint_deflection, split};
use nalgebra::SMatrix;
use numerics::finite::first_non_finite;

/// The external inputs, held constant over a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Base attitude control torque τ0 [N·m].
    pub tau0: f64,
    /// Motor torques τ_m1, τ_m2 [N·m].
    pub tau_m: [f64; 2],
    /// Disturbance torques d0 (on q0), d1, d2 (on the motor rotors) [N·m].
    pub d: [f64; 3],
}

impl Inputs {
    /// The inputs from [τ0, τ_m1, τ_m2, d0, d1, d2] (the plant FMU's order).
    #[inline]
    pub fn from_array(u: [f64; 6]) -> Self {
        Self {
            tau0: u[0],
            tau_m: [u[1], u[2]],
            d: [u[3], u[4], u[5]],
        }
    }

    /// [τ0, τ_m1, τ_m2, d0, d1, d2].
    pub fn to_array(&self) -> [f64; 6] {
        let (t, d) = (self.tau_m, self.d);
        [self.tau0, t[0], t[1], d[0], d[1], d[2]]
    }

    /// Whether every component is finite.
    #[inline(always)]
    pub fn is_finite(&self) -> bool {
        self.tau0.is_finite() && self.tau_m.iter().chain(&self.d).all(|v| v.is_finite())
    }
}

/// Why the accelerations could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// D(x) is not positive definite (cannot happen for valid parameters and finite x).
    #[error("the mass matrix D(x) is not positive definite")]
    MassMatrixNotPositiveDefinite,
    /// A state or input component is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
    },
}

/// The robot: validated parameters and the constant modal integrals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    params: Params,
    links: [LinkIntegrals; 2],
    /// diag(k_δ11, k_δ12, k_δ21, k_δ22), Eq. (7).
    k_delta: [f64; 4],
    /// The parameter-only coefficients of the generated D and h.
    pub(crate) coefficients: [f64; N_COEFFICIENTS],
}

impl Robot {
    /// A robot with these parameters, or the first invalid one.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let links = [0, 1].map(|k| LinkIntegrals::new(params.rho[k], params.l[k]));
        let k_delta = [(0, 1), (0, 2), (1, 1), (1, 2)].map(|(k, j)| params.modal_stiffness(k, j));
        let coefficients = lagrangian::coefficients(
            params.l0,
            params.l[0],
            params.j0,
            params.total_mass(),
            [&links[0].mass, &links[1].mass],
        );
        Ok(Self {
            params,
            links,
            k_delta,
            coefficients,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Modal stiffnesses k_δ11, k_δ12, k_δ21, k_δ22.
    pub fn modal_stiffness(&self) -> [f64; 4] {
        self.k_delta
    }

    /// Mass matrix D(x) and Coriolis/centrifugal vector h(x, ẋ) of Eq. (9), by the
    /// generated code.
    #[inline]
    pub fn mass_and_bias(&self, x: &Vec8, x_dot: &Vec8) -> (Mat8, Vec8) {
        lagrangian::mass_and_bias(&self.coefficients, x, x_dot)
    }

    /// The same D and h by the generalised-particle sums of the module docs, term by term:
    /// the reference the generated code is tested against.
    pub fn mass_and_bias_by_particles(&self, x: &Vec8, x_dot: &Vec8) -> (Mat8, Vec8) {
        let p = &self.params;
        let mut d = Mat8::zeros();
        let mut h = Vec8::zeros();
        let mut b_jac = SMatrix::<f64, 2, N_X>::zeros();
        let mut b_acc = nalgebra::Vector2::zeros();
        for (k, li) in self.links.iter().enumerate() {
            let g = link_vectors(k, p.l0, p.l[0], x, x_dot);
            for a in 0..N_SHAPES {
                let mut jac = SMatrix::<f64, 2, N_X>::zeros();
                let mut acc = nalgebra::Vector2::zeros();
                for (bb, gb) in g.iter().enumerate() {
                    jac += gb.jac * li.mass[(a, bb)];
                    acc += gb.acc * li.mass[(a, bb)];
                }
                d += g[a].jac.transpose() * jac;
                h += g[a].jac.transpose() * acc;
                b_jac += g[a].jac * li.moment[a];
                b_acc += g[a].acc * li.moment[a];
            }
        }
        let m = p.total_mass();
        d -= b_jac.transpose() * b_jac / m;
        h -= b_jac.transpose() * b_acc / m;
        d[(Q0, Q0)] += p.j0;
        (d.symmetric_part(), h)
    }

    /// Mass matrix D(x) alone.
    pub fn mass_matrix(&self, x: &Vec8) -> Mat8 {
        self.mass_and_bias(x, &Vec8::zeros()).0
    }

    /// Generalised forces on x other than h: the right side of Eq. (9) minus the elastic
    /// terms, with the joint torque τ = K_m σ acting on q_j (Eq. (11)). Linear in (y, u).
    #[inline(always)]
    pub(crate) fn forces(&self, y: &State, u: &Inputs) -> Vec8 {
        let p = &self.params;
        let (sigma, _) = joint_deflection(y);
        let mut f = Vec8::zeros();
        f[QB] = -p.k_b * y[QB];
        f[Q0] = u.tau0 + u.d[0];
        for k in 0..2 {
            f[Q1 + k] = p.km[k] * sigma[k];
        }
        for (i, kd) in self.k_delta.iter().enumerate() {
            f[DELTA + i] = -kd * y[DELTA + i];
        }
        f
    }

    /// ẏ for the state y = [x, q_m, ẋ, q̇_m] and inputs u: Eq. (9)–(11) solved for ẍ
    /// (Cholesky of D over its sparsity, [`mass_solve`]) and q̈_m.
    #[inline(always)]
    pub fn derivative(&self, y: &State, u: &Inputs) -> Result<State, DynamicsError> {
        self.derivative_with(y, u, Self::mass_and_bias)
    }

    /// [`Self::derivative`] after [`Self::check_domain`], at time t: the right-hand side
    /// that the plant FMU (and the linearisation of `spacerobot_study`) integrate, its error
    /// the message a failed step reports ("at t = … s: …", naming the variable).
    #[inline(always)]
    pub fn checked_derivative(&self, t: f64, y: &State, u: &Inputs) -> Result<State, String> {
        self.check_domain(y)
            .map_err(|e| format!("at t = {t} s: {e}"))?;
        self.derivative(y, u)
            .map_err(|e| format!("at t = {t} s: {e}"))
    }

    /// [`Self::derivative`] with D and h by [`Self::mass_and_bias_by_particles`]: the
    /// reference for the generated code's tests and benchmarks.
    pub fn derivative_by_particles(&self, y: &State, u: &Inputs) -> Result<State, DynamicsError> {
        self.derivative_with(y, u, Self::mass_and_bias_by_particles)
    }

    #[inline(always)]
    fn derivative_with(
        &self,
        y: &State,
        u: &Inputs,
        mass_and_bias: impl Fn(&Self, &Vec8, &Vec8) -> (Mat8, Vec8),
    ) -> Result<State, DynamicsError> {
        if first_non_finite(y).is_some() {
            return Err(DynamicsError::NonFinite { what: "the state" });
        }
        if !u.is_finite() {
            return Err(DynamicsError::NonFinite { what: "an input" });
        }
        let (x, x_dot) = split(y);
        let (d, h) = mass_and_bias(self, &x, &x_dot);
        let x_ddot = mass_solve::solve(&d, &(self.forces(y, u) - h))
            .ok_or(DynamicsError::MassMatrixNotPositiveDefinite)?;
        Ok(self.assemble(y, u, &x_ddot))
    }

    /// ẏ = [ẋ, q̇_m, ẍ, q̈_m] from y, u and ẍ, with q̈_m by Eq. (10)–(11). Linear in
    /// (y, u, ẍ), so that it also assembles the tangent δẏ from (δy, δu, δẍ)
    /// ([`crate::tangent`]).
    #[inline(always)]
    pub(crate) fn assemble(&self, y: &State, u: &Inputs, x_ddot: &Vec8) -> State {
        let (sigma, _) = joint_deflection(y);
        let mut dy = State::zeros();
        dy.fixed_rows_mut::<N_DOF>(0)
            .copy_from(&y.fixed_rows::<N_DOF>(N_DOF));
        dy.fixed_rows_mut::<N_X>(N_DOF).copy_from(x_ddot);
        for k in 0..2 {
            let p = &self.params;
            dy[N_DOF + QM + k] = (u.tau_m[k] + u.d[1 + k] - p.km[k] * sigma[k]) / p.jm[k];
        }
        dy
    }

    /// Total mechanical energy T + V (Eq. (6)–(7)), in J.
    pub fn energy(&self, y: &State) -> f64 {
        let p = &self.params;
        let (x, x_dot) = split(y);
        let (sigma, _) = joint_deflection(y);
        let kinetic = 0.5 * x_dot.dot(&(self.mass_matrix(&x) * x_dot))
            + (0..2)
                .map(|k| 0.5 * p.jm[k] * y[N_DOF + QM + k].powi(2))
                .sum::<f64>();
        let potential = 0.5 * p.k_b * y[QB].powi(2)
            + (0..4)
                .map(|i| 0.5 * self.k_delta[i] * y[DELTA + i].powi(2))
                .sum::<f64>()
            + (0..2)
                .map(|k| 0.5 * p.km[k] * sigma[k].powi(2))
                .sum::<f64>();
        kinetic + potential
    }

    /// Power of the inputs, dE/dt = (τ0 + d0) q̇0 + Σ (τ_mk + d_k) q̇_mk, in W.
    pub fn input_power(&self, y: &State, u: &Inputs) -> f64 {
        (u.tau0 + u.d[0]) * y[N_DOF + Q0]
            + (0..2)
                .map(|k| (u.tau_m[k] + u.d[1 + k]) * y[N_DOF + QM + k])
                .sum::<f64>()
    }
}

/// A state outside the domain where the model is physically meaningful.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name} = {value:e} {reason}")]
pub struct DomainError {
    /// The coordinate's interface name.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// Why it is out of the model's domain.
    pub reason: String,
}

impl Robot {
    /// Checks that y is finite and inside the model's domain: the base spring has positive
    /// length (l0 + q_b > 0) and every modal amplitude is below its link's length (far
    /// beyond that the small-deflection Euler–Bernoulli model is meaningless). A closed
    /// loop that diverges hits this first; the FMU reports it naming the variable.
    #[inline]
    pub fn check_domain(&self, y: &State) -> Result<(), DomainError> {
        use crate::state::COORDINATES;
        let names = |i: usize| {
            if i < N_DOF {
                COORDINATES[i].name
            } else {
                COORDINATES[i - N_DOF].rate
            }
        };
        if let Some(i) = first_non_finite(y) {
            return Err(DomainError {
                name: names(i),
                value: y[i],
                reason: "is not finite".into(),
            });
        }
        let p = &self.params;
        if p.l0 + y[QB] <= 0.0 {
            let reason = format!("collapses the base spring (l0 = {} m)", p.l0);
            return Err(DomainError {
                name: names(QB),
                value: y[QB],
                reason,
            });
        }
        for i in 0..4 {
            let l = p.l[i / 2];
            if y[DELTA + i].abs() > l {
                let reason = format!(
                    "exceeds the link length {l} m: outside the small-deflection beam model"
                );
                return Err(DomainError {
                    name: names(DELTA + i),
                    value: y[DELTA + i],
                    reason,
                });
            }
        }
        Ok(())
    }
}
