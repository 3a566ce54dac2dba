//! The controller's two LQR designs (paper Sec. 4.2–4.3): the virtual force of the
//! hybrid trajectory (Eq. (39)–(42)) and the fast subsystem (Eq. (19), (43)–(45)), both on
//! the controller's *nominal* model linearised at a **design configuration**.
//!
//! The design configuration is a parameter of the controller, not the measured state:
//! a controller designed at exit-initialisation from whatever its inputs hold then fails
//! (or silently changes) with a master that has not yet delivered the plant's state
//! (docs/CONTROLLER.md). The default, [`DesignConfiguration::default`], is the paper's
//! start configuration (Sec. 5), the one at which the FMU was always designed in the
//! paper scenario, so the default design is unchanged.

use crate::decomposition::{fast_subsystem, slow_subsystem, virtual_force_system};
use crate::gains::{ControllerError, ControllerGains};
use flexrobot::Robot;
use flexrobot::state::{COORDINATES, Q0, QM, State, Vec8, split};
use nalgebra::{DMatrix, SMatrix, SVector};

/// The configuration at which both LQR gains are designed: the rigid angles
/// q = \[q0, q1, q2\] with the base spring, the link modes, the joint deflections and all
/// rates at zero (the slow manifold, Eq. (17)). Only q1 and q2 change the design (the
/// model is invariant under a rotation of the whole robot, so q0 does not).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignConfiguration {
    /// q0, q1, q2 \[rad\].
    pub q: [f64; 3],
}

impl Default for DesignConfiguration {
    /// The paper's (and the plant's) start configuration, Sec. 5: q = \[0.5, 0.3, 0.9\] rad.
    fn default() -> Self {
        Self {
            q: [0, 1, 2].map(|i| COORDINATES[Q0 + i].initial),
        }
    }
}

impl DesignConfiguration {
    /// The rigid angles of a measured state (its q_b, δ and rates are dropped).
    pub fn of_state(y: &State) -> Self {
        Self {
            q: [0, 1, 2].map(|i| y[Q0 + i]),
        }
    }

    /// The full state of this configuration: q as given, q_m = q_j (σ = 0), everything
    /// else zero. At the default it is `state::initial_state()`.
    pub fn state(&self) -> State {
        let mut y = State::zeros();
        for i in 0..3 {
            y[Q0 + i] = self.q[i];
        }
        y[QM] = self.q[1];
        y[QM + 1] = self.q[2];
        y
    }
}

/// One LQR design problem: minimise ∫ xᵀQx + uᵀRu for ẋ = Ax + Bu.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrProblem {
    /// "virtual force (slow)" (Eq. (41)–(42)) or "fast subsystem" (Eq. (19), (43)–(45)).
    pub name: &'static str,
    /// A.
    pub a: DMatrix<f64>,
    /// B.
    pub b: DMatrix<f64>,
    /// Q.
    pub q: DMatrix<f64>,
    /// R.
    pub r: DMatrix<f64>,
}

fn dynamic<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

/// A diagonal matrix.
pub(crate) fn diag<const N: usize>(v: [f64; N]) -> SMatrix<f64, N, N> {
    SMatrix::from_diagonal(&SVector::from(v))
}

/// The two LQR problems of the design, on the nominal model at the design configuration:
/// the virtual-force system (A_s, B_s) with Q_s, R_s, and the fast subsystem (A_f, B_f)
/// with Q_f, R_f. Public so that the Riccati solutions can be checked independently.
pub fn lqr_problems(
    nominal: &Robot,
    gains: &ControllerGains,
    design: &DesignConfiguration,
) -> Result<[LqrProblem; 2], ControllerError> {
    let (kc, k1, k2) = (diag(gains.kc), diag(gains.k1), diag(gains.k2));
    let (x, x_dot): (Vec8, Vec8) = split(&design.state());
    let slow = slow_subsystem(nominal, &kc, &x, &x_dot).ok_or(ControllerError::Singular)?;
    let (a_s, b_s) = virtual_force_system(&slow, &k1, &k2);
    let q = gains.qs;
    let q_s = diag([
        q[0], q[0], q[0], q[0], q[1], q[1], q[1], q[2], q[2], q[2], q[2], q[3], q[3], q[3],
    ]);
    let (a_f, b_f) = fast_subsystem(nominal, &kc, &x).ok_or(ControllerError::Singular)?;
    let q = gains.qf;
    let q_f = diag([q[0], q[1], q[2], q[2], q[3], q[3]]);
    Ok([
        LqrProblem {
            name: "virtual force (slow)",
            a: dynamic(&a_s),
            b: dynamic(&b_s),
            q: dynamic(&q_s),
            r: DMatrix::identity(3, 3) * gains.rs,
        },
        LqrProblem {
            name: "fast subsystem",
            a: dynamic(&a_f),
            b: dynamic(&b_f),
            q: dynamic(&q_f),
            r: DMatrix::identity(2, 2) * gains.rf,
        },
    ])
}

/// The designed gains: virtual force K_s = R_s⁻¹B_sᵀP_s (3×14, F = −K_s q_s, Eq. (42)) and
/// fast K_f = R_f⁻¹B_fᵀP_f (2×6, τ_nf = −K_f q_f, Eq. (45)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrGains {
    /// K_s.
    pub ks: SMatrix<f64, 3, 14>,
    /// K_f.
    pub kf: SMatrix<f64, 2, 6>,
}

/// Solves both problems of [`lqr_problems`] (Riccati solver of [`numerics::care`]).
pub fn design(
    nominal: &Robot,
    gains: &ControllerGains,
    configuration: &DesignConfiguration,
) -> Result<LqrGains, ControllerError> {
    let [slow, fast] = lqr_problems(nominal, gains, configuration)?;
    let solve = |p: &LqrProblem| {
        numerics::care::lqr_gain(&p.a, &p.b, &p.q, &p.r).map_err(|error| ControllerError::Lqr {
            which: p.name,
            error,
        })
    };
    Ok(LqrGains {
        ks: SMatrix::from_iterator(solve(&slow)?.0.iter().copied()),
        kf: SMatrix::from_iterator(solve(&fast)?.0.iter().copied()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexrobot::state::initial_state;

    #[test]
    fn the_default_configuration_is_the_paper_start_state() {
        assert_eq!(DesignConfiguration::default().state(), initial_state());
        assert_eq!(
            DesignConfiguration::of_state(&initial_state()),
            DesignConfiguration::default()
        );
    }
}
