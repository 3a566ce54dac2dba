//! The closed loop linearised at a rest configuration: the eigenvalues of the sampled
//! loop and the coordinates each closed-loop mode lives in. This is how a draw of the
//! nominal model that diverges is explained (docs/CONTROLLER.md, "why the draws fail").
//!
//! **The analysis model** ([`Analysis`], [`step_map`]) is built from the model-level pieces,
//! not from the FMUs, and it is not a simulation of them: the plant's dynamics
//! (`flexrobot::Robot`) and the designed controller (`flexrobot_control::controller`), one
//! communication step h with the command held: the law evaluated for that hold, as the FMU
//! does (`flexrobot_control::hold`: the measured state predicted h/2 ahead), and the hybrid
//! state (no re-anchoring), the hybrid generator (Eq. (36)) advanced by one
//! RK4 step of h with the measured state held (the -NV laws keep it), and the plant by
//! fixed-step RK4 with 0.1 ms substeps (a smooth map of the state, where the FMU's
//! Dormand–Prince with step-size control is not). A state outside the model's domain
//! maps to NaN. The controller's parameters are set by their FMU names through the
//! controller FMU's own variable table ([`Analysis::of_scenario`]), so the analysis and
//! the runs of [`crate::study`] name them alike.
//!
//! The equilibrium: the plant at rest at q (σ = 0, δ = 0, q_b = 0), q_d ≡ q, the hybrid
//! state z = 0; every command is then zero, for any nominal model. The map
//! w_k = \[y_k, z_k\] ↦ w_{k+1} (26 states) is differentiated by central differences. Its
//! eigenvalues μ are reported as continuous-time rates λ = ln(μ)/h (s⁻¹): Re λ > 0 is a
//! mode that grows.
//!
//! The fixed-time law is not differentiable at e_r = 0 (sig(e)^a2 and sig(s)^(2a4−1) have
//! infinite slope there), so the differences use a finite perturbation `eps`: the rigid
//! modes of the sliding law depend on it (its gain grows as eps shrinks), the flexible
//! modes hardly do; [`closed_loop_modes`] takes `eps` so that this can be checked.

use crate::study::Scenario;
use cosim::description::Type;
use cosim::{Description, Value};
use flexrobot::params::SPECS;
use flexrobot::state::{COORDINATES, N_DOF, N_STATES, Q1, QM, State};
use flexrobot::{Inputs, Params, Robot};
use flexrobot_control::controller::{Controller, Hybrid, Mode};
use flexrobot_control::gains::{ControllerError, ControllerGains};
use flexrobot_control::lqr_design::DesignConfiguration;
use flexrobot_control::trajectory::Desired;
use fmu_controller::IfsmController;
use nalgebra::{Complex, DMatrix, DVector};
use numerics::integrate::{Integrator, Method, Tolerances};

/// States of the linearised loop: the plant's 20 and the hybrid generator's 6.
pub const N_LOOP: usize = N_STATES + 6;

/// The plant's RK4 substep in the analysis model \[s\].
pub const PLANT_SUBSTEP: f64 = 1e-4;

/// The units in which [`LoopMode::shares`] compares coordinates: 1 cm of q_b, 10 mrad of
/// q and σ and e_h, 1 mm of δ (about the peaks of the nominal run after its transient).
pub const SCALE: [f64; N_DOF + 3] = [
    1e-2, 1e-2, 1e-2, 1e-2, 1e-3, 1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2,
];

/// What the analysis model is made of: the plant, the controller's law, nominal model,
/// gains and design configuration, and the communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Analysis {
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
    /// The communication step h \[s\].
    pub step: f64,
}

impl Default for Analysis {
    /// The FMUs' defaults: paper parameters for plant and model, IFSM at the default gains,
    /// designed at the start configuration, 1 ms.
    fn default() -> Self {
        Self {
            plant: Params::default(),
            nominal: Params::default(),
            mode: Mode::Ifsm,
            gains: ControllerGains::default(),
            design: DesignConfiguration::default(),
            step: 1e-3,
        }
    }
}

impl Analysis {
    /// The analysis of a scenario: the controller's nominal model and start values set by
    /// name on the controller FMU's variable table (as the FMU would take them), the
    /// plant's parameters among the plant's start values (its initial state is not used:
    /// the loop is linearised at rest), and the scenario's step.
    pub fn of_scenario(s: &Scenario) -> Result<Self, String> {
        let table = fmu_controller::variables::table();
        let description = Description::of_table(table.info()).map_err(|e| e.to_string())?;
        let mut c = IfsmController::default();
        let nominal = s.nominal.iter().map(|(n, v)| (n, Value::Real(*v)));
        let controller = s.controller.iter().map(|(n, v)| (n, v.clone()));
        for (name, value) in nominal.chain(controller) {
            set_by_name(&description, &mut c, name, &value)?;
        }
        let (mode, nominal, gains, design) = c.law_parameters();
        let mut plant = Params::default().to_array();
        for (name, value) in &s.plant {
            if let Some(j) = SPECS.iter().position(|p| p.name == name) {
                plant[j] = value
                    .as_f64()
                    .ok_or_else(|| format!("plant.{name}: {value} is not a number"))?;
            }
        }
        Ok(Self {
            plant: Params::from_array(plant),
            nominal,
            mode,
            gains,
            design,
            step: s.step,
        })
    }
}

/// Sets the controller parameter `name` through its variable table, typed by its
/// declaration (an Enumeration by item name or value, a Boolean from 0 or 1).
fn set_by_name(
    description: &Description,
    c: &mut IfsmController,
    name: &str,
    value: &Value,
) -> Result<(), String> {
    let table = fmu_controller::variables::table();
    let v = description
        .variable(name)
        .ok_or_else(|| format!("the controller has no variable {name:?}"))?;
    let number = || {
        value
            .as_f64()
            .ok_or_else(|| format!("controller.{name}: {value} is not a number"))
    };
    let set = match (&v.kind, value) {
        (Type::Real, _) => table.set_real(c, v.vr, number()?),
        (Type::Enumeration(items), Value::String(item)) => {
            let found = items
                .iter()
                .find(|(n, _)| n == item)
                .ok_or_else(|| format!("controller.{name}: {item:?} is not one of its items"))?;
            table.set_integer(c, v.vr, found.1)
        }
        (Type::Integer | Type::Enumeration(_), _) => table.set_integer(c, v.vr, number()? as i32),
        (Type::Boolean, Value::Boolean(b)) => table.set_boolean(c, v.vr, *b),
        (Type::Boolean, _) => table.set_boolean(c, v.vr, number()? != 0.0),
        (Type::String, _) => return Err(format!("controller.{name} is not a number")),
    };
    set.map_err(|e| format!("controller.{name}: {}", e.message))
}

/// One eigenvalue of the linearised loop.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopMode {
    /// Continuous-time rate λ = ln(μ)/h \[s⁻¹\] (Im λ ≥ 0 of a conjugate pair).
    pub lambda: Complex<f64>,
    /// Share of each coordinate in the eigenvector's positions (total 1): q_b, q0, q1, q2,
    /// δ11 … δ22, the joint deflections σ1, σ2 (in place of q_m1, q_m2) and e_h0 … e_h2,
    /// each in units of [`SCALE`].
    pub shares: [f64; N_DOF + 3],
}

impl LoopMode {
    /// The name of coordinate `i` of [`LoopMode::shares`].
    pub fn coordinate(i: usize) -> &'static str {
        const OTHERS: [&str; 5] = ["sigma1", "sigma2", "e_h0", "e_h1", "e_h2"];
        if i < QM {
            COORDINATES[i].name
        } else {
            OTHERS[i - QM]
        }
    }

    /// Frequency |Im λ| \[rad/s\].
    pub fn frequency(&self) -> f64 {
        self.lambda.im.abs()
    }
}

/// The plant and the designed controller of an [`Analysis`].
#[derive(Clone, Debug)]
pub struct AnalysisModel {
    robot: Robot,
    controller: Controller,
    step: f64,
}

impl AnalysisModel {
    /// Designs the controller of `a`.
    pub fn new(a: &Analysis) -> Result<Self, ControllerError> {
        let robot = Robot::new(a.plant).map_err(|_| ControllerError::Singular)?;
        let nominal = Robot::new(a.nominal).map_err(|_| ControllerError::Singular)?;
        Ok(Self {
            robot,
            controller: Controller::new(a.mode, nominal, a.gains, &a.design)?,
            step: a.step,
        })
    }
}

fn split(w: &DVector<f64>) -> (State, Hybrid) {
    (
        State::from_iterator(w.iter().take(N_STATES).copied()),
        Hybrid::from_iterator(w.iter().skip(N_STATES).copied()),
    )
}

/// RK4 over \[0, h\] with substeps no longer than `substep`; `None` if the right-hand
/// side fails.
fn rk4<const N: usize>(
    substep: f64,
    h: f64,
    x: &nalgebra::SVector<f64, N>,
    rhs: impl FnMut(f64, &nalgebra::SVector<f64, N>) -> Result<nalgebra::SVector<f64, N>, String>,
) -> Option<nalgebra::SVector<f64, N>> {
    let mut integrator = Integrator::new(Method::Rk4 { h: substep }, Tolerances::default())
        .expect("a valid RK4 step");
    integrator.advance(rhs, 0.0, x, h).ok().map(|(x1, _)| x1)
}

/// The analysis model's one communication step from w = \[y, z\] with q_d ≡ q (module
/// docs); NaN where the law has no command or the plant leaves its domain.
pub fn step_map(m: &AnalysisModel, q: [f64; 3], w: &DVector<f64>) -> DVector<f64> {
    let desired = Desired {
        q: q.into(),
        ..Desired::default()
    };
    let (y, z) = split(w);
    let (ctl, robot, h) = (&m.controller, &m.robot, m.step);
    let next = ctl.command_held(&y, &desired, &z, h).and_then(|c| {
        let z1 = if ctl.mode().suppresses_vibration() {
            rk4(
                h,
                h,
                &z,
                |_, zz| Ok(ctl.hybrid_derivative(&y, &desired, zz)),
            )?
        } else {
            z
        };
        let u = Inputs {
            tau0: c.tau0,
            tau_m: c.tau_m,
            d: [0.0; 3],
        };
        let y1 = rk4(PLANT_SUBSTEP, h, &y, |t, yy| {
            robot.checked_derivative(t, yy, &u)
        })?;
        robot.check_domain(&y1).ok().map(|()| (y1, z1))
    });
    match next {
        Some((y1, z1)) => DVector::from_iterator(N_LOOP, y1.iter().chain(z1.iter()).copied()),
        None => DVector::from_element(N_LOOP, f64::NAN),
    }
}

/// The rest state w_0 = \[y at rest at q, z = 0\].
fn rest(q: [f64; 3]) -> DVector<f64> {
    let y = DesignConfiguration { q }.state();
    DVector::from_iterator(N_LOOP, y.iter().copied().chain(std::iter::repeat_n(0.0, 6)))
}

/// The Jacobian of the one-step map at rest at q (central differences, step `eps` on every
/// state) of the analysis model of `a`.
pub fn one_step_jacobian(
    a: &Analysis,
    q: [f64; 3],
    eps: f64,
) -> Result<DMatrix<f64>, ControllerError> {
    let m = AnalysisModel::new(a)?;
    let w0 = rest(q);
    let mut j = DMatrix::zeros(N_LOOP, N_LOOP);
    for c in 0..N_LOOP {
        let (mut wp, mut wm) = (w0.clone(), w0.clone());
        wp[c] += eps;
        wm[c] -= eps;
        let d = (step_map(&m, q, &wp) - step_map(&m, q, &wm)) / (2.0 * eps);
        j.set_column(c, &d);
    }
    Ok(j)
}

/// Eigenvector of `j` for the eigenvalue `mu` by inverse iteration (complex LU).
fn eigenvector(j: &DMatrix<f64>, mu: Complex<f64>) -> DVector<Complex<f64>> {
    let n = j.nrows();
    let shift = mu + Complex::new(1e-10 * mu.norm().max(1.0), 0.0);
    let a = j.map(|x| Complex::new(x, 0.0)) - DMatrix::identity(n, n) * shift;
    let lu = a.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        if let Some(next) = lu.solve(&v) {
            let norm = next.norm();
            if norm > 0.0 && norm.is_finite() {
                v = next / Complex::new(norm, 0.0);
            }
        }
    }
    v
}

/// The modes of the loop linearised at rest at q, most unstable first (conjugate pairs
/// listed once).
pub fn closed_loop_modes(
    a: &Analysis,
    q: [f64; 3],
    eps: f64,
) -> Result<Vec<LoopMode>, ControllerError> {
    let j = one_step_jacobian(a, q, eps)?;
    let h = a.step;
    let mut modes: Vec<LoopMode> = j
        .complex_eigenvalues()
        .iter()
        .filter(|mu| mu.im >= 0.0)
        .map(|mu| {
            let v = eigenvector(&j, *mu);
            let mut shares = [0.0; N_DOF + 3];
            for (c, share) in shares.iter_mut().enumerate() {
                let x = match c {
                    _ if c < QM => v[c],
                    _ if c < N_DOF => v[c] - v[Q1 + c - QM],
                    _ => v[N_STATES + c - N_DOF],
                };
                *share = (x / Complex::new(SCALE[c], 0.0)).norm_sqr();
            }
            let total: f64 = shares.iter().sum();
            shares.iter_mut().for_each(|x| *x /= total);
            LoopMode {
                lambda: Complex::new(mu.norm().ln(), mu.im.atan2(mu.re)) / h,
                shares,
            }
        })
        .collect();
    modes.sort_by(|a, b| b.lambda.re.total_cmp(&a.lambda.re));
    Ok(modes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slow modes (below 60 rad/s) of ISM (linear inside its boundary layer) with the
    /// paper's law, linearised at rest with the links folded, q = (0, 0.3, −1) rad.
    fn slow_modes(
        nominal: flexrobot::Params,
        gains: flexrobot_control::gains::ControllerGains,
    ) -> Vec<LoopMode> {
        let a = Analysis {
            mode: Mode::Ism,
            nominal,
            gains,
            ..Analysis::default()
        };
        closed_loop_modes(&a, [0.0, 0.3, -1.0], 1e-6)
            .unwrap()
            .into_iter()
            .filter(|m| m.frequency() < 60.0)
            .collect()
    }

    #[test]
    fn a_too_stiff_nominal_link_2_destabilises_a_slow_mode_that_the_robust_compensation_keeps_stable()
     {
        let paper = flexrobot_control::gains::ControllerGains::paper_law();
        let stiff = {
            let mut p = flexrobot::Params::default();
            p.ei[1] *= 1.2;
            p
        };
        let nominal = slow_modes(flexrobot::Params::default(), paper);
        assert!(
            nominal.iter().all(|m| m.lambda.re < 0.0),
            "{:?}",
            nominal[0]
        );
        let worst = &slow_modes(stiff, paper)[0];
        assert!(worst.lambda.re > 0.5, "{worst:?}");
        assert!((worst.frequency() - 29.3).abs() < 1.0, "{worst:?}");
        let joints = worst.shares[QM] + worst.shares[QM + 1];
        assert!(joints > 0.5, "{worst:?}");
        let robust = flexrobot_control::gains::ControllerGains {
            elastic_compensation: 0.8,
            ..paper
        };
        let modes = slow_modes(stiff, robust);
        assert!(modes.iter().all(|m| m.lambda.re < 0.0), "{:?}", modes[0]);
    }

    #[test]
    fn the_rest_configuration_is_an_equilibrium_and_shares_are_normalised() {
        let a = Analysis::default();
        let q = DesignConfiguration::default().q;
        let m = AnalysisModel::new(&a).unwrap();
        let w0 = rest(q);
        assert!((step_map(&m, q, &w0) - &w0).norm() < 1e-15);
        for m in closed_loop_modes(&a, q, 1e-6).unwrap() {
            assert!((m.shares.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_scenario_sets_the_analysis_by_the_controllers_fmu_names() {
        let s = Scenario {
            nominal: vec![("nominal_EI2".into(), 2.0)],
            ..Scenario::default()
        }
        .with_mode("ISM")
        .with("elastic_compensation", Value::Real(0.5))
        .with("exp_m1", Value::Real(7.0))
        .with("kc2", Value::Real(3.0));
        let a = Analysis::of_scenario(&s).unwrap();
        assert_eq!(a.mode, Mode::Ism);
        assert_eq!(a.nominal.ei[1], 2.0);
        assert_eq!(a.gains.elastic_compensation, 0.5);
        assert_eq!(a.gains.fixed_time.a1.num, 7);
        assert_eq!(a.gains.kc[1], 3.0);
        assert_eq!(a.plant, Params::default());
        let unknown = Scenario::default().with("no_such_gain", Value::Real(1.0));
        assert!(Analysis::of_scenario(&unknown).is_err());
    }
}
