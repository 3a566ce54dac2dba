//! The integrated controller of the paper (IFSM, Sec. 3–4) and its comparison laws
//! (IFSM-NV, ISM, ISM-NV, Sec. 5), built on the controller's own *nominal* model.
//!
//! Per evaluation, from the measured plant state y (all 20 states) at time t:
//!
//! 1. slow model at the measured configuration: M0, n0 = C q̇ + c1 (Eq. (18));
//! 2. reference: with vibration suppression (IFSM, ISM) the hybrid trajectory
//!    q_h = q_d + e_h, q̈_h = q̈_d + ë_h, ë_h = F − K1 ė_h − K2 e_h (Eq. (36)) with the
//!    virtual force F = −K_s q_s, q_s = \[δ, e, δ̇, ė\] (Eq. (41)–(42)); without (the -NV
//!    laws) the desired trajectory itself (Eq. (25)–(29));
//! 3. slow control τ_oj = M0 (q̈_ref + v) + n0 with v the sliding-mode error acceleration
//!    on e_r = q − q_ref (fixed-time, Eq. (28)/(38); or conventional, ISM);
//! 4. fast control τ_nf = −K_f \[q_b, q̇_b, σ − K_m⁻¹τ_ns, σ̇\] (Eq. (43)–(45)), zero for -NV;
//! 5. motor law τ_m = (I + K_c)(τ_ns + τ_nf) − K_c K_m σ (Eq. (12)–(13)), τ0 = τ_oj\[0\];
//! 6. optional actuator limits |τ| ≤ τ_max per channel (off by default).
//!
//! [`Controller::command_held`] evaluates it for a command the host holds over a step
//! ([`crate::hold`]).

use crate::decomposition::slow_subsystem;
use crate::gains::{ControllerError, ControllerGains};
use crate::hold;
use crate::lqr_design::{DesignConfiguration, LqrGains, design, diag};
use crate::trajectory::Desired;
use flexrobot::Robot;
use flexrobot::state::{DELTA, N_DOF, Q0, QB, State, joint_deflection, split};
use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};

/// Which law (paper Sec. 5). The FMU's `mode` Enumeration names them `IFSM`, `IFSM_NV`,
/// `ISM`, `ISM_NV` (fmu-controller's `ModeItem`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Fixed-time sliding mode on the hybrid trajectory + fast LQR + flexible compensation
    /// (the paper's IFSM).
    Ifsm,
    /// Fixed-time sliding mode on q_d, no vibration suppression.
    IfsmNv,
    /// Conventional sliding mode (s = ė + λe) on the hybrid trajectory + fast LQR.
    Ism,
    /// Conventional sliding mode on q_d, no vibration suppression.
    IsmNv,
}

impl Mode {
    /// Whether the vibration suppressors (virtual force, fast LQR) are on.
    pub fn suppresses_vibration(self) -> bool {
        matches!(self, Mode::Ifsm | Mode::Ism)
    }
}

/// The controller's outputs and diagnostics at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Command {
    /// Base torque τ0.
    pub tau0: f64,
    /// Motor torques τ_m.
    pub tau_m: [f64; 2],
    /// Desired trajectory q_d.
    pub q_desired: Vector3<f64>,
    /// Tracking error e = q − q_d.
    pub e: Vector3<f64>,
    /// Reference the sliding mode tracks (q_h, or q_d for the -NV laws).
    pub qh: Vector3<f64>,
    /// Sliding variables on e_r = q − q_h.
    pub s: Vector3<f64>,
    /// Virtual force F (zero for the -NV laws).
    pub force: Vector3<f64>,
}

impl Command {
    /// [τ0, τ_m1, τ_m2]: the outputs that drive the plant.
    pub fn torques(&self) -> [f64; 3] {
        [self.tau0, self.tau_m[0], self.tau_m[1]]
    }
}

/// A designed controller: nominal model, gains and the two LQR gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    mode: Mode,
    nominal: Robot,
    gains: ControllerGains,
    kc: Matrix2<f64>,
    k1: Matrix3<f64>,
    k2: Matrix3<f64>,
    /// Virtual-force gain K_s = R_s⁻¹ B_sᵀ P_s (3×14).
    ks: SMatrix<f64, 3, 14>,
    /// Fast gain K_f = R_f⁻¹ B_fᵀ P_f (2×6).
    kf: SMatrix<f64, 2, 6>,
    /// The fastest natural frequency of the nominal model at the design configuration
    /// \[rad/s\] (`flexrobot::modes`), which sets [`Controller::largest_step`].
    omega_max: f64,
}

/// The hybrid-trajectory state z = \[e_h, ė_h\] (Eq. (36)).
pub type Hybrid = SVector<f64, 6>;

impl Controller {
    /// Checks the relations between the fixed-time gains and designs both LQR gains on the nominal model at the design
    /// configuration (`lqr_design`; the gains are then constant). The measured state
    /// enters only through [`Controller::initial_hybrid`] and [`Controller::command`].
    pub fn new(
        mode: Mode,
        nominal: Robot,
        gains: ControllerGains,
        configuration: &DesignConfiguration,
    ) -> Result<Self, ControllerError> {
        // Each gain's own bounds (> 0, >= 0, odd, ...) are the FMU rows' (checked when
        // they are set); here only the relations between gains the paper requires.
        gains.fixed_time.validate()?;
        let LqrGains { ks, kf } = design(&nominal, &gains, configuration)?;
        let (kc, k1, k2) = (diag(gains.kc), diag(gains.k1), diag(gains.k2));
        let (x, _) = split(&configuration.state());
        let omega_max = flexrobot::modes::natural_frequencies(&nominal, &x)
            .ok_or(ControllerError::Singular)?[N_DOF - 1];
        Ok(Self {
            mode,
            nominal,
            gains,
            kc,
            k1,
            k2,
            ks,
            kf,
            omega_max,
        })
    }

    /// The largest communication step the design holds \[s\] ([`hold::largest_step`] of
    /// the nominal model's fastest natural frequency at the design configuration).
    pub fn largest_step(&self) -> f64 {
        hold::largest_step(self.omega_max)
    }

    /// The fastest natural frequency of the nominal model at the design configuration
    /// \[rad/s\].
    pub fn fastest_mode(&self) -> f64 {
        self.omega_max
    }

    /// The designed LQR gains K_s, K_f.
    pub fn lqr_gains(&self) -> LqrGains {
        LqrGains {
            ks: self.ks,
            kf: self.kf,
        }
    }

    /// The law.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The fixed-time bound of Eq. (35) for these gains.
    pub fn t_fixed(&self) -> f64 {
        self.gains.fixed_time.t_fixed()
    }

    /// The initial hybrid state: e_h(0) = e(0), ė_h(0) = ė(0) (start on the actual state,
    /// docs/CONTROLLER.md), or zero (start on q_d).
    pub fn initial_hybrid(y0: &State, desired: &Desired, from_state: bool) -> Hybrid {
        let mut z = Hybrid::zeros();
        if from_state {
            for i in 0..3 {
                z[i] = y0[Q0 + i] - desired.q[i];
                z[3 + i] = y0[N_DOF + Q0 + i] - desired.q_dot[i];
            }
        }
        z
    }

    /// The hybrid state to evaluate the law with at a communication point: z itself, or,
    /// if the measured configuration is further than [`ControllerGains::reanchor`] from the
    /// hybrid trajectory in some coordinate (|q_i − q_h,i| > threshold), z restarted on the
    /// measured state, e_h = e, ė_h = ė ([`Controller::initial_hybrid`]), so that e_r = 0.
    ///
    /// By construction e_r starts at 0 and the sliding law keeps it small (docs/RESULTS.md,
    /// "Where the tracking error is"); a larger e_r means that the hybrid trajectory was started
    /// on a state that is not the plant's: a master that fed zeros or stale start values
    /// into the inputs at initialisation or for its first step (docs/CONTROLLER.md). The
    /// -NV laws track q_d and have no hybrid state: z is returned unchanged.
    pub fn anchored_hybrid(&self, y: &State, desired: &Desired, z: &Hybrid) -> Hybrid {
        if !self.mode.suppresses_vibration() {
            return *z;
        }
        let threshold = self.gains.reanchor;
        let far = (0..3).any(|i| (y[Q0 + i] - desired.q[i] - z[i]).abs() > threshold);
        if threshold > 0.0 && far {
            Self::initial_hybrid(y, desired, true)
        } else {
            *z
        }
    }

    /// Virtual force F = −K_s q_s, q_s = \[δ, e, δ̇, ė\] (Eq. (42)); zero for the -NV laws.
    fn virtual_force(&self, y: &State, desired: &Desired) -> Vector3<f64> {
        if !self.mode.suppresses_vibration() {
            return Vector3::zeros();
        }
        let mut qs = SVector::<f64, 14>::zeros();
        for i in 0..4 {
            qs[i] = y[DELTA + i];
            qs[7 + i] = y[N_DOF + DELTA + i];
        }
        for i in 0..3 {
            qs[4 + i] = y[Q0 + i] - desired.q[i];
            qs[11 + i] = y[N_DOF + Q0 + i] - desired.q_dot[i];
        }
        -(self.ks * qs)
    }

    /// ż of the hybrid-trajectory generator, ë_h = F − K1 ė_h − K2 e_h (Eq. (36), with the
    /// printed "K2 ė_h" read as K2 e_h).
    pub fn hybrid_derivative(&self, y: &State, desired: &Desired, z: &Hybrid) -> Hybrid {
        self.hybrid_derivative_with(&self.virtual_force(y, desired), z)
    }

    /// [`Self::hybrid_derivative`] for the virtual force F already computed.
    fn hybrid_derivative_with(&self, force: &Vector3<f64>, z: &Hybrid) -> Hybrid {
        let (eh, eh_dot) = (
            z.fixed_rows::<3>(0).into_owned(),
            z.fixed_rows::<3>(3).into_owned(),
        );
        let eh_ddot = force - self.k1 * eh_dot - self.k2 * eh;
        let mut dz = Hybrid::zeros();
        dz.fixed_rows_mut::<3>(0).copy_from(&eh_dot);
        dz.fixed_rows_mut::<3>(3).copy_from(&eh_ddot);
        dz
    }

    /// The command for a host that holds it over the next `hold` seconds: the law at the
    /// middle of the hold ([`crate::hold`]: the measured state and the desired trajectory
    /// predicted h/2 ahead), reported at t (q_d, e and q_h of the sample, as measured).
    /// `hold` = 0 is [`Controller::command`] exactly.
    pub fn command_held(
        &self,
        y: &State,
        desired: &Desired,
        z: &Hybrid,
        hold: f64,
    ) -> Option<Command> {
        let lead = hold::lead(hold);
        let ahead = hold::desired_ahead(desired, lead);
        let mut cmd = self.command(&hold::predicted(y, lead), &ahead, z)?;
        let q = Vector3::new(y[Q0], y[Q0 + 1], y[Q0 + 2]);
        cmd.qh -= ahead.q - desired.q;
        cmd.q_desired = desired.q;
        cmd.e = q - desired.q;
        Some(cmd)
    }

    /// The command for the measured state y, the desired trajectory sample and the hybrid
    /// state z (ignored by the -NV laws). `None` if the nominal model is singular at y.
    pub fn command(&self, y: &State, desired: &Desired, z: &Hybrid) -> Option<Command> {
        let (x, x_dot) = split(y);
        let q = x.fixed_rows::<3>(Q0).into_owned();
        let q_dot = x_dot.fixed_rows::<3>(Q0).into_owned();
        let slow = slow_subsystem(&self.nominal, &self.kc, &x, &x_dot)?;
        let force = self.virtual_force(y, desired);
        let (q_ref, q_dot_ref, q_ddot_ref) = if self.mode.suppresses_vibration() {
            let dz = self.hybrid_derivative_with(&force, z);
            let eh = z.fixed_rows::<3>(0).into_owned();
            let eh_dot = z.fixed_rows::<3>(3).into_owned();
            (
                desired.q + eh,
                desired.q_dot + eh_dot,
                desired.q_ddot + dz.fixed_rows::<3>(3),
            )
        } else {
            (desired.q, desired.q_dot, desired.q_ddot)
        };
        let (er, er_dot) = (q - q_ref, q_dot - q_dot_ref);
        let (v, s) = match self.mode {
            Mode::Ifsm | Mode::IfsmNv => self.gains.fixed_time.law(&er, &er_dot),
            Mode::Ism | Mode::IsmNv => self.gains.sliding.law(&er, &er_dot),
        };
        let n0 = slow.n - slow.elastic * (1.0 - self.gains.elastic_compensation);
        let tau_oj = slow.m * (q_ddot_ref + v) + n0;
        let tau_ns = Vector2::new(tau_oj[1], tau_oj[2]);
        let p = self.nominal.params();
        let km = Matrix2::from_diagonal(&p.km.into());
        let (sigma, sigma_dot) = joint_deflection(y);
        let (sigma, sigma_dot) = (Vector2::from(sigma), Vector2::from(sigma_dot));
        let tau_nf = if self.mode.suppresses_vibration() {
            let sigma_bar = Vector2::new(tau_ns[0] / p.km[0], tau_ns[1] / p.km[1]);
            let ds = sigma - sigma_bar;
            let qf = SVector::<f64, 6>::from([
                y[QB],
                y[N_DOF + QB],
                ds[0],
                ds[1],
                sigma_dot[0],
                sigma_dot[1],
            ]);
            -(self.kf * qf)
        } else {
            Vector2::zeros()
        };
        let tau_m = (Matrix2::identity() + self.kc) * (tau_ns + tau_nf) - self.kc * km * sigma;
        let limit = |v: f64, max: f64| if max > 0.0 { v.clamp(-max, max) } else { v };
        let lim = &self.gains.tau_max;
        Some(Command {
            tau0: limit(tau_oj[0], lim[0]),
            tau_m: [limit(tau_m[0], lim[1]), limit(tau_m[1], lim[2])],
            q_desired: desired.q,
            e: q - desired.q,
            qh: q_ref,
            s,
            force,
        })
    }
}
