//! What a controller is built from: the gains of every law (those the paper gives and those
//! it leaves open, [`ControllerGains`]), and why a controller cannot be built
//! ([`ControllerError`]). The LQR design ([`crate::lqr_design`]) and the controller
//! ([`crate::controller`]) both use them.

use crate::sliding_mode::{FixedTimeGains, GainError, SlidingGains};
use numerics::care::CareError;

/// Everything the paper leaves open or gives, with the defaults of docs/CONTROLLER.md
/// ([`ControllerGains::default`]) and the paper's law ([`ControllerGains::paper_law`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerGains {
    /// Fixed-time sliding mode (paper Sec. 5 values).
    pub fixed_time: FixedTimeGains,
    /// Conventional sliding mode (ISM).
    pub sliding: SlidingGains,
    /// Flexible compensation K_c = diag(kc1, kc2), Eq. (12).
    pub kc: [f64; 2],
    /// K1 = diag, hybrid-trajectory generator damping, Eq. (36).
    pub k1: [f64; 3],
    /// K2 = diag, hybrid-trajectory generator stiffness, Eq. (36).
    pub k2: [f64; 3],
    /// Q_s = diag(qs\[0\]·I4 on δ, qs\[1\]·I3 on e, qs\[2\]·I4 on δ̇, qs\[3\]·I3 on ė), Eq. (42).
    pub qs: [f64; 4],
    /// R_s = rs·I3.
    pub rs: f64,
    /// Q_f = diag(qf\[0\] on q_b, qf\[1\] on q̇_b, qf\[2\]·I2 on σ − σ̄, qf\[3\]·I2 on σ̇),
    /// Eq. (43).
    pub qf: [f64; 4],
    /// R_f = rf·I2.
    pub rf: f64,
    /// κ ∈ \[0, 1\]: the share of the links' elastic force −R12R22⁻¹K_δδ that n0
    /// compensates, n0 = h_q − R12R22⁻¹h_δ − κ R12R22⁻¹K_δδ. κ = 1 is the paper's c1
    /// (Eq. (18), (20)–(21)); κ < 1 keeps the compensation below the true force for a
    /// nominal K_δ that is too stiff (docs/CONTROLLER.md, "robust elastic compensation").
    pub elastic_compensation: f64,
    /// Actuator limits: |τ0|, |τ_m1|, |τ_m2| are clamped to these \[N·m\] (0: no limit).
    pub tau_max: [f64; 3],
    /// Re-anchoring threshold \[rad\]: where some |e_r,i| = |q_i − q_h,i| exceeds it, the
    /// hybrid trajectory restarts on the measured state ([`Controller::anchored_hybrid`](crate::controller::Controller::anchored_hybrid));
    /// 0: never after the start (the paper's generator).
    pub reanchor: f64,
}

impl Default for ControllerGains {
    /// The tuned defaults (docs/CONTROLLER.md, "defaults"): the robust elastic compensation
    /// κ = 0.75, K1 = K2 = 2, Q_s = diag(5e3, 1, 1, 0.6), the fixed-time gains γ1 = 110,
    /// β1 = 3, γ2 = 1.5, β2 = 6 (the paper's exponents), re-anchoring at 0.1 rad; K_c, Q_f,
    /// R_s, R_f and ISM's gains as in [`ControllerGains::paper_law`]. At the nominal model they
    /// meet the paper's bounds on max|q_b| and on |e| on 5.6–10 s (docs/RESULTS.md, claims
    /// table, rows 10 and 12), and most nominal models with lengths within ±2 % and the other
    /// 11 parameters within ±20 % track (the shares on 1000 draws: docs/CONTROLLER.md,
    /// "Robustness to the nominal model", and docs/RESULTS.md, "Drawn nominal models").
    fn default() -> Self {
        Self {
            fixed_time: FixedTimeGains {
                gamma1: 110.0,
                beta1: 3.0,
                gamma2: 1.5,
                beta2: 6.0,
                ..FixedTimeGains::default()
            },
            k1: [2.0; 3],
            k2: [2.0; 3],
            qs: [5e3, 1.0, 1.0, 0.6],
            elastic_compensation: 0.75,
            reanchor: 0.1,
            ..Self::paper_law()
        }
    }
}

impl ControllerGains {
    /// The paper's law as first reproduced (docs/RESULTS.md): the printed fixed-time gains
    /// (Sec. 5), the full compensation of c1 (κ = 1, Eq. (18)), no re-anchoring, no torque
    /// limit, and our choices for what the paper leaves open: K_c = 10 I, K1 = K2 = 4 I,
    /// Q_s = diag(1e4, 1, 1, 1), R_s = I, Q_f = diag(1e4, 1, 100, 1), R_f = I, ISM's λ = 1,
    /// ε = 2 with a 0.02 rad/s boundary layer.
    pub fn paper_law() -> Self {
        Self {
            fixed_time: FixedTimeGains::default(),
            sliding: SlidingGains {
                lambda: 1.0,
                epsilon: 2.0,
                boundary_layer: 0.02,
            },
            kc: [10.0, 10.0],
            k1: [4.0; 3],
            k2: [4.0; 3],
            qs: [1e4, 1.0, 1.0, 1.0],
            rs: 1.0,
            qf: [1e4, 1.0, 1e2, 1.0],
            rf: 1.0,
            elastic_compensation: 1.0,
            tau_max: [0.0; 3],
            reanchor: 0.0,
        }
    }
}

/// Why a controller cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// A gain is invalid.
    #[error(transparent)]
    Gain(#[from] GainError),
    /// An LQR design failed (which one, and why).
    #[error("the {which} LQR design failed: {error}")]
    Lqr {
        /// "virtual force (slow)" or "fast subsystem".
        which: &'static str,
        /// The solver's reason.
        error: CareError,
    },
    /// The nominal model is singular at the design configuration.
    #[error("the nominal model is singular at the design configuration")]
    Singular,
}
