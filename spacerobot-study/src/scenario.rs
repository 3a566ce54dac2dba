//! The paper's closed-loop scenario (Sec. 5) in pure Rust: the plant, the controller on
//! its own nominal model, a zero-order hold of the command over each communication step,
//! and the scores of docs/RESULTS.md.
//!
//! It repeats, call for call, what the two FMUs do under the Gauss–Seidel master of
//! `python/spacerobot/cosim.py` (exchange at t_k, then step both):
//!
//! - plant: Dormand–Prince 5(4) at rtol 1e-8, atol 1e-10 (the plant FMU's defaults), the
//!   step size carried across communication steps, a non-finite trial state handed back as
//!   NaN (so that the step is rejected and retried), the model's domain checked in every
//!   evaluation and at the end of every step ([`Robot::check_domain`]);
//! - controller: designed once at the design configuration, the hybrid generator
//!   (Eq. (36)) started on the measured state (e_h(0) = e(0), ė_h(0) = ė(0)) and integrated
//!   across each step by RK4 with 1 ms substeps with the measured state held; its clock
//!   set as the FMU's, t_k + h after the step from t_k.
//!
//! Checked against the two FMUs through FMPy (`python/spacerobot/cosim.py`, paper scenario, 10 s):
//! every state and torque bit for bit identical, at the defaults and with nominal EI2
//! ×1.2 (same discard at 6.777 s).
//!
//! The scores: "tracks" = every |e_i| < 0.0199 rad at every communication point of
//! \[5.6 s, end\] (the paper's IFSM system convergence bound,
//! `python/spacerobot/reproduce.py`) and the run reached its end; peaks of |q_b|, |σ_k|, |δ_kj| and |τ| over the whole run.

use flexrobot::state::{DELTA, N_STATES, Q0, QB, State, initial_state, joint_deflection};
use flexrobot::{Inputs, Params, Robot};
use flexrobot_control::controller::{Command, Controller, Hybrid, Mode};
use flexrobot_control::gains::{ControllerError, ControllerGains};
use flexrobot_control::lqr_design::DesignConfiguration;
use flexrobot_control::trajectory::{Desired, paper_trajectory};
use numerics::integrate::{IntegrateError, Integrator, Method, Tolerances};
use std::fmt;

/// The paper's tracking level: "the error is 0.0199 rad" (Sec. 5) \[rad\].
pub const TRACKING_THRESHOLD: f64 = 0.0199;
/// Start of the tracking window: the paper's IFSM system convergence bound \[s\].
pub const LATE_START: f64 = 5.6;
/// The hybrid generator's RK4 substep, as in the controller FMU \[s\].
pub const HYBRID_STEP: f64 = 1e-3;

/// One closed-loop experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// The plant's parameters.
    pub plant: Params,
    /// The controller's nominal model.
    pub nominal: Params,
    /// The law.
    pub mode: Mode,
    /// The controller's gains and options.
    pub gains: ControllerGains,
    /// Where both LQR gains are designed.
    pub design: DesignConfiguration,
    /// The plant's initial state.
    pub initial: State,
    /// Stop time \[s\].
    pub duration: f64,
    /// Communication step (zero-order hold of the command) \[s\].
    pub step: f64,
    /// Constant disturbances d0, d1, d2 \[N·m\].
    pub disturbance: [f64; 3],
    /// The desired trajectory.
    pub reference: Reference,
    /// How the master couples the FMUs.
    pub coupling: Coupling,
}

impl Default for Scenario {
    /// Sec. 5: paper parameters for plant and model, IFSM at the default gains, the
    /// paper's initial state, 10 s at 1 ms, no disturbance.
    fn default() -> Self {
        Self {
            plant: Params::default(),
            nominal: Params::default(),
            mode: Mode::Ifsm,
            gains: ControllerGains::default(),
            design: DesignConfiguration::default(),
            initial: initial_state(),
            duration: 10.0,
            step: 1e-3,
            disturbance: [0.0; 3],
            reference: Reference::Paper,
            coupling: Coupling::GaussSeidel,
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// It reached the stop time.
    Completed,
    /// The plant left its domain or its integration failed in the step from `t`
    /// (the plant FMU's fmi2Discard).
    Plant {
        /// Start of the failed step \[s\].
        t: f64,
        /// What happened.
        message: String,
    },
    /// The controller could not evaluate its law at `t` (singular nominal model,
    /// non-finite command or hybrid state; the controller FMU's fmi2Error/fmi2Discard).
    Controller {
        /// Communication point \[s\].
        t: f64,
        /// What happened.
        message: String,
    },
}

impl End {
    /// The time at which the run stopped early, or `None` if it completed.
    pub fn diverged_at(&self) -> Option<f64> {
        match self {
            End::Completed => None,
            End::Plant { t, .. } | End::Controller { t, .. } => Some(*t),
        }
    }
}

impl fmt::Display for End {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            End::Completed => write!(f, "completed"),
            End::Plant { t, message } => write!(f, "plant at {t:.3} s: {message}"),
            End::Controller { t, message } => write!(f, "controller at {t:.3} s: {message}"),
        }
    }
}

/// One communication point: time, measured state and the command applied over the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// t_k \[s\].
    pub t: f64,
    /// The plant state at t_k.
    pub y: State,
    /// The tracking error e = q − q_d at t_k (from the plant state).
    pub e: nalgebra::Vector3<f64>,
    /// The controller's command and diagnostics at t_k.
    pub command: Command,
}

/// The scores of a run (maxima over the communication points reached).
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// How it ended.
    pub end: End,
    /// max |e_i| over t ≥ [`LATE_START`] \[rad\] (0 if the run ended before).
    pub late_e: [f64; 3],
    /// max |q_b| \[m\].
    pub max_qb: f64,
    /// max |σ_k| \[rad\].
    pub max_sigma: [f64; 2],
    /// max |δ_kj| \[m\].
    pub max_delta: [f64; 4],
    /// max |τ0|, |τ_m1|, |τ_m2| \[N·m\].
    pub max_tau: [f64; 3],
}

impl Metrics {
    fn new() -> Self {
        Self {
            end: End::Completed,
            late_e: [0.0; 3],
            max_qb: 0.0,
            max_sigma: [0.0; 2],
            max_delta: [0.0; 4],
            max_tau: [0.0; 3],
        }
    }

    fn observe(&mut self, s: &Sample) {
        let up = |m: &mut f64, v: f64| *m = m.max(v.abs());
        if s.t >= LATE_START {
            for (m, e) in self.late_e.iter_mut().zip(s.e.iter()) {
                up(m, *e);
            }
        }
        up(&mut self.max_qb, s.y[QB]);
        let (sigma, _) = joint_deflection(&s.y);
        for (m, v) in self.max_sigma.iter_mut().zip(sigma) {
            up(m, v);
        }
        for (i, m) in self.max_delta.iter_mut().enumerate() {
            up(m, s.y[DELTA + i]);
        }
        let c = &s.command;
        for (m, v) in self
            .max_tau
            .iter_mut()
            .zip([c.tau0, c.tau_m[0], c.tau_m[1]])
        {
            up(m, v);
        }
    }

    /// The run completed and every |e_i| < [`TRACKING_THRESHOLD`] on \[5.6 s, end\].
    pub fn tracks(&self) -> bool {
        self.end == End::Completed && self.late_e.iter().all(|e| *e < TRACKING_THRESHOLD)
    }

    /// max_i of [`Metrics::late_e`].
    pub fn late_error(&self) -> f64 {
        self.late_e.iter().copied().fold(0.0, f64::max)
    }
}

/// The desired trajectory of a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reference {
    /// The paper's q_d(t) (Sec. 5, [`paper_trajectory`]).
    Paper,
    /// A constant q_d (zero rates): regulation at a configuration.
    Hold([f64; 3]),
}

impl Reference {
    /// q_d, q̇_d, q̈_d at t.
    pub fn at(&self, t: f64) -> Desired {
        match self {
            Reference::Paper => paper_trajectory(t),
            Reference::Hold(q) => Desired {
                q: (*q).into(),
                ..Desired::default()
            },
        }
    }
}

/// The plant and the designed controller with their integrators: what the two FMUs do
/// at one communication point ([`ClosedLoop::command`], then [`ClosedLoop::advance`]).
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The plant.
    pub robot: Robot,
    /// The designed controller.
    pub controller: Controller,
    plant: Integrator<N_STATES>,
    hybrid: Integrator<6>,
    disturbance: [f64; 3],
}

impl ClosedLoop {
    /// Designs the controller of `s` and sets up both integrators as the FMUs do.
    pub fn new(s: &Scenario) -> Result<Self, ControllerError> {
        let robot = Robot::new(s.plant).map_err(|_| ControllerError::Singular)?;
        let nominal = Robot::new(s.nominal).map_err(|_| ControllerError::Singular)?;
        Ok(Self {
            robot,
            controller: Controller::new(s.mode, nominal, s.gains, &s.design)?,
            plant: Integrator::new(Method::DormandPrince45, Tolerances::default())
                .expect("valid default tolerances"),
            hybrid: Integrator::new(Method::Rk4 { h: HYBRID_STEP }, Tolerances::default())
                .expect("valid RK4 step"),
            disturbance: s.disturbance,
        })
    }

    /// The same loop with the plant integrated by `method` (e.g. fixed-step RK4, a smooth
    /// map of the state for [`crate::linearisation`]).
    pub fn with_plant_method(mut self, method: Method) -> Self {
        self.plant = Integrator::new(method, Tolerances::default()).expect("valid method");
        self
    }

    /// The controller's output for the measured state y, the hybrid state z and the
    /// desired trajectory at the controller's clock, or why it has none.
    pub fn command(
        &self,
        t: f64,
        y: &State,
        z: &Hybrid,
        desired: &Desired,
    ) -> Result<Command, End> {
        let fail = |message: &str| End::Controller {
            t,
            message: message.into(),
        };
        let command = self
            .controller
            .command(y, desired, z)
            .ok_or_else(|| fail("the nominal model is singular at the measured state"))?;
        if [command.tau0, command.tau_m[0], command.tau_m[1]]
            .iter()
            .all(|v| v.is_finite())
        {
            Ok(command)
        } else {
            Err(fail("the command is not finite"))
        }
    }

    /// The controller's fmi2DoStep from t to t + h: the hybrid generator integrated with
    /// the measured state held at y (RK4, 1 ms substeps); z unchanged for the -NV laws.
    pub fn advance_hybrid(
        &mut self,
        t: f64,
        h: f64,
        y: &State,
        z: &Hybrid,
        reference: &Reference,
    ) -> Result<Hybrid, End> {
        let ctl = &self.controller;
        if !ctl.mode().suppresses_vibration() {
            return Ok(*z);
        }
        let rhs = |tt: f64, zz: &Hybrid| {
            Ok::<_, std::convert::Infallible>(ctl.hybrid_derivative(y, &reference.at(tt), zz))
        };
        self.hybrid
            .advance(rhs, t, z, t + h)
            .map(|(z1, _)| z1)
            .map_err(|e| End::Controller {
                t,
                message: format!("hybrid trajectory generator: {e}"),
            })
    }

    /// The plant's fmi2DoStep from t to t + h with the command held (Dormand–Prince, the
    /// domain checked as the plant FMU does).
    pub fn advance_plant(
        &mut self,
        t: f64,
        h: f64,
        y: &State,
        command: &Command,
    ) -> Result<State, End> {
        let u = Inputs {
            tau0: command.tau0,
            tau_m: command.tau_m,
            d: self.disturbance,
        };
        let robot = &self.robot;
        let rhs = |tau: f64, y: &State| {
            if y.iter().any(|v| !v.is_finite()) {
                return Ok(State::repeat(f64::NAN));
            }
            robot.checked_derivative(tau, y, &u)
        };
        let plant_end = |message| End::Plant { t, message };
        let y1 = match self.plant.advance(rhs, t, y, t + h) {
            Ok((y1, _)) => y1,
            Err(IntegrateError::Rhs(message)) => return Err(plant_end(message)),
            Err(e) => return Err(plant_end(e.to_string())),
        };
        robot
            .check_domain(&y1)
            .map_err(|e| plant_end(format!("at t = {} s: {e}", t + h)))?;
        Ok(y1)
    }

    /// Both fmi2DoSteps from t to t + h, the controller's measured state and the plant's
    /// command being y and `command` (the Gauss–Seidel exchange): y(t + h), z(t + h).
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        y: &State,
        z: &Hybrid,
        command: &Command,
        reference: &Reference,
    ) -> Result<(State, Hybrid), End> {
        let z1 = self.advance_hybrid(t, h, y, z, reference)?;
        Ok((self.advance_plant(t, h, y, command)?, z1))
    }
}

/// How the master couples the two FMUs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coupling {
    /// `python/spacerobot/cosim.py`: at t_k read the plant, set the controller's inputs, read its
    /// command, set the plant's inputs, then step both: no delay. The controller's inputs
    /// hold the plant's initial state at exit-initialisation.
    GaussSeidel,
    /// Step both, then copy every output to the other's inputs (FMPy's SSP runner, ecos,
    /// fmucontainer's default): the plant integrates \[t_k, t_k+1\] with the command the
    /// controller computed from y(t_k−1) (`tests/test_ssp.py`).
    Jacobi {
        /// What the controller's inputs hold at exit-initialisation: the plant's initial
        /// state (ecos), the controller's start values (FMPy's SSP runner: the contract's
        /// start configuration) or zeros (fmucontainer with the controller listed first).
        controller_start: State,
        /// Every connector starts at 0 (FMPy's SSP runner): the plant's first step gets
        /// zero torque and the controller's first step a zero state. Otherwise the
        /// connectors start at the outputs after initialisation.
        zero_connectors: bool,
    },
}

impl Scenario {
    /// Runs the closed loop, calling `observe` at every communication point reached
    /// (t_0 = 0 … t_N = duration, N = round(duration/step)) with the command applied over
    /// the step from it, and returns how it ended. Fails only if the controller cannot be
    /// designed. The hybrid state is re-anchored ([`Controller::anchored_hybrid`]) wherever
    /// the controller evaluates its law or steps.
    pub fn simulate(&self, mut observe: impl FnMut(&Sample)) -> Result<End, ControllerError> {
        let mut cl = ClosedLoop::new(self)?;
        let h = self.step;
        let n = (self.duration / h).round() as usize;
        let r = &self.reference;
        let sample = |t: f64, y: State, command: Command| Sample {
            t,
            y,
            e: y.fixed_rows::<3>(Q0) - r.at(t).q,
            command,
        };
        let mut y = self.initial;
        let mut clock = 0.0; // the controller FMU's time: t_k + h after its step from t_k
        match self.coupling {
            Coupling::GaussSeidel => {
                let mut z = Controller::initial_hybrid(&y, &r.at(0.0), true);
                for k in 0..=n {
                    let t = k as f64 * h; // the master's communication point
                    z = cl.controller.anchored_hybrid(&y, &r.at(clock), &z);
                    let command = match cl.command(t, &y, &z, &r.at(clock)) {
                        Ok(c) => c,
                        Err(end) => return Ok(end),
                    };
                    observe(&sample(t, y, command));
                    if k == n {
                        break;
                    }
                    (y, z) = match cl.advance(t, h, &y, &z, &command, r) {
                        Ok(next) => next,
                        Err(end) => return Ok(end),
                    };
                    clock = t + h;
                }
            }
            Coupling::Jacobi {
                controller_start,
                zero_connectors,
            } => {
                let mut y_in = controller_start; // the controller's inputs
                let mut z = Controller::initial_hybrid(&y_in, &r.at(0.0), true);
                let output = |cl: &ClosedLoop, t, y_in: &State, z: &Hybrid, clock| {
                    let z = cl.controller.anchored_hybrid(y_in, &r.at(clock), z);
                    cl.command(t, y_in, &z, &r.at(clock))
                };
                let mut command = match output(&cl, 0.0, &y_in, &z, clock) {
                    Ok(c) => c,
                    Err(end) => return Ok(end),
                };
                if zero_connectors {
                    y_in = State::zeros();
                    command = Command::default();
                } else {
                    y_in = y;
                }
                for k in 0..=n {
                    let t = k as f64 * h;
                    observe(&sample(t, y, command));
                    if k == n {
                        break;
                    }
                    z = cl.controller.anchored_hybrid(&y_in, &r.at(clock), &z);
                    z = match cl.advance_hybrid(t, h, &y_in, &z, r) {
                        Ok(z1) => z1,
                        Err(end) => return Ok(end),
                    };
                    clock = t + h;
                    let next = match output(&cl, t + h, &y_in, &z, clock) {
                        Ok(c) => c,
                        Err(end) => return Ok(end),
                    };
                    y = match cl.advance_plant(t, h, &y, &command) {
                        Ok(y1) => y1,
                        Err(end) => return Ok(end),
                    };
                    (y_in, command) = (y, next);
                }
            }
        }
        Ok(End::Completed)
    }

    /// Runs the closed loop and scores it.
    pub fn metrics(&self) -> Result<Metrics, ControllerError> {
        let mut m = Metrics::new();
        m.end = self.simulate(|s| m.observe(s))?;
        Ok(m)
    }
}
