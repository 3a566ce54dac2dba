//! `FlexibleSpaceRobot`: the fully flexible space robot of Fu, Ai & Chen (Appl. Sci.
//! 2021, Sec. 2) as an FMI 2.0 Co-Simulation and Model Exchange FMU.
//!
//! A thin adapter: the physics is `flexrobot`, the C ABI is `fmi2-export`, and the
//! variables are declared once in [`variables`]. `fmi2DoStep` integrates the 20 states
//! across the communication step with the inputs held (zero-order hold), by
//! Dormand–Prince 5(4) (default, error-controlled) or the paper's fixed-step RK4.
#![forbid(unsafe_code)]

pub mod variables;

use flexrobot::dynamics::DynamicsError;
use flexrobot::params::{N_PARAMS, SPECS};
use flexrobot::state::{COORDINATES, N_DOF, N_STATES, initial_state, joint_deflection};
use flexrobot::{Inputs, Params, Robot, State};
use fmi2_export::serial::{Reader, Writer};
use fmi2_export::table::Table;
use fmi2_export::{Context, Experiment, Model, ModelError, ModelResult};
use numerics::integrate::{ConfigError, IntegrateError, Integrator, Method, Tolerances};
use std::sync::OnceLock;

fmi2_export::choice! {
    /// The `Integrator` enumeration: how `fmi2DoStep` integrates.
    pub enum IntegratorKind {
        /// Embedded Runge–Kutta 5(4), error-controlled (`rtol`, `atol`).
        DormandPrince45 = 1, "DormandPrince45",
            "embedded Runge-Kutta 5(4), error-controlled (rtol, atol)";
        /// Classical fixed-step RK4 with step `rk4_step` (the paper's method, Sec. 5).
        Rk4 = 2, "RK4",
            "classical fixed-step Runge-Kutta 4 with step rk4_step (the paper's method)";
    }
}

/// One instance of the plant.
#[derive(Clone, Debug)]
pub struct Plant {
    /// Physical parameters in `SPECS` order, as set (validated at exit-initialisation).
    params: [f64; N_PARAMS],
    /// The 20 states.
    y: State,
    /// tau0, tau_m1, tau_m2, d0, d1, d2.
    inputs: [f64; 6],
    integrator: IntegratorKind,
    rtol: f64,
    atol: f64,
    rk4_step: f64,
    /// Built at exit-initialisation from the validated parameters.
    running: Option<Running>,
}

/// What exists only after a successful `fmi2ExitInitializationMode`.
#[derive(Clone, Debug)]
struct Running {
    robot: Robot,
    stepper: Integrator<N_STATES>,
    /// The state, inputs and derivative ẏ at the end of the last step, if the integrator
    /// computed ẏ there (Dormand–Prince's last stage).
    last_stage: Option<LastStage>,
}

/// ẏ = f(y, u) at the end of a step, reused as the first stage of the next step when the
/// state and inputs are bit for bit those it was computed for (f does not depend on t):
/// the step's result is then the same as with f evaluated afresh, one evaluation cheaper.
/// Not part of the serialised FMU state: a restored instance evaluates f itself, to the
/// same bits.
#[derive(Clone, Copy, Debug)]
struct LastStage {
    y: State,
    inputs: [f64; 6],
    dy: State,
}

impl LastStage {
    /// ẏ if it was computed for exactly this state and these inputs.
    fn derivative_at(&self, y: &State, inputs: &[f64; 6]) -> Option<&State> {
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
        (same(self.y.as_slice(), y.as_slice()) && same(&self.inputs, inputs)).then_some(&self.dy)
    }
}

impl Default for Plant {
    fn default() -> Self {
        Self {
            params: SPECS.map(|s| s.default),
            y: initial_state(),
            inputs: [0.0; 6],
            integrator: IntegratorKind::DormandPrince45,
            rtol: variables::DEFAULT_RTOL,
            atol: variables::DEFAULT_ATOL,
            rk4_step: variables::DEFAULT_RK4_STEP,
            running: None,
        }
    }
}

/// Interface name of state `i`.
fn state_name(i: usize) -> &'static str {
    if i < N_DOF {
        COORDINATES[i].name
    } else {
        COORDINATES[i - N_DOF].rate
    }
}

/// What a Real variable is, for the directional derivatives: a state (index into y), an
/// input (index into the inputs), a state derivative (index into ẏ), a joint deflection
/// output (index into [σ, σ̇]) or the energy.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Quantity {
    State(usize),
    Input(usize),
    Derivative(usize),
    Deflection(usize),
    Energy,
}

impl Quantity {
    /// The quantity of the Real value reference `vr`, if it has one.
    fn of(vr: u32) -> Option<Quantity> {
        Self::by_reference().get(vr as usize).copied().flatten()
    }

    /// The quantity of every value reference that has one (indexed by the value
    /// reference: the table's are small and dense), from the variables' names.
    fn by_reference() -> &'static [Option<Quantity>] {
        static MAP: OnceLock<Vec<Option<Quantity>>> = OnceLock::new();
        MAP.get_or_init(|| {
            let info = Plant::info();
            let vr = |name: &str| info.vr(name).expect("a declared variable");
            let derivative_name = |i: usize| match i < N_DOF {
                true => COORDINATES[i].der,
                false => COORDINATES[i - N_DOF].accel,
            };
            let mut pairs = vec![(vr("energy"), Quantity::Energy)];
            for i in 0..N_STATES {
                pairs.push((vr(state_name(i)), Quantity::State(i)));
                pairs.push((vr(derivative_name(i)), Quantity::Derivative(i)));
            }
            for (i, (name, _)) in variables::INPUTS.iter().enumerate() {
                pairs.push((vr(name), Quantity::Input(i)));
            }
            for (i, (name, ..)) in variables::DEFLECTIONS.iter().enumerate() {
                pairs.push((vr(name), Quantity::Deflection(i)));
            }
            let len = pairs
                .iter()
                .map(|(vr, _)| *vr as usize + 1)
                .max()
                .unwrap_or(0);
            let mut quantities = vec![None; len];
            for (vr, q) in pairs {
                quantities[vr as usize] = Some(q);
            }
            quantities
        })
    }
}

/// The name of the Real variable `vr` (the layer has checked that it exists).
fn variable_name(vr: u32) -> &'static str {
    Plant::info()
        .real(vr)
        .map_or("an unknown variable", |v| v.name)
}

fn dynamics_error(e: DynamicsError) -> ModelError {
    ModelError::error(e.to_string())
}

impl Plant {
    fn inputs(&self) -> Inputs {
        Inputs::from_array(self.inputs)
    }

    /// The robot: the running one, or (before initialisation ends) one built from the
    /// parameters as set so far, so that calculated outputs can be read in
    /// initialisation mode.
    fn robot(&self) -> ModelResult<Robot> {
        match &self.running {
            Some(running) => Ok(running.robot),
            None => Robot::new(Params::from_array(self.params))
                .map_err(|e| ModelError::error(e.to_string())),
        }
    }

    /// The integrator the settings describe, naming the first invalid setting; the
    /// experiment's tolerance, if it has one, overrides `rtol`.
    fn stepper(&self, experiment: &Experiment) -> ModelResult<Integrator<N_STATES>> {
        let rtol = experiment.tolerance.unwrap_or(self.rtol);
        let tolerances = Tolerances::new(rtol, self.atol).map_err(|e| {
            let name = match e {
                ConfigError::InvalidRtol(_) => "rtol (or fmi2SetupExperiment's tolerance)",
                _ => "atol",
            };
            ModelError::error(format!("invalid {name}: {e}"))
        })?;
        let method = match self.integrator {
            IntegratorKind::Rk4 => Method::Rk4 { h: self.rk4_step },
            IntegratorKind::DormandPrince45 => Method::DormandPrince45,
        };
        Integrator::new(method, tolerances)
            .map_err(|e| ModelError::error(format!("invalid rk4_step = {}: {e}", self.rk4_step)))
    }

    fn derivative(&self) -> ModelResult<State> {
        self.robot()?
            .derivative(&self.y, &self.inputs())
            .map_err(dynamics_error)
    }
}

impl Model for Plant {
    fn table() -> &'static Table<Self> {
        variables::table()
    }

    fn exit_initialization(&mut self, ctx: &Context) -> ModelResult {
        let robot = self.robot()?;
        let stepper = self.stepper(ctx.experiment())?;
        robot
            .check_domain(&self.y)
            .map_err(|e| ModelError::error(format!("invalid initial state: {e}")))?;
        self.running = Some(Running {
            robot,
            stepper,
            last_stage: None,
        });
        Ok(())
    }

    fn do_step(&mut self, _ctx: &Context, t: f64, h: f64) -> ModelResult {
        let u = self.inputs();
        let Running {
            robot,
            stepper,
            last_stage,
        } = self
            .running
            .as_mut()
            .ok_or_else(|| ModelError::error("the model is not initialised"))?;
        // The integrator never evaluates f at a non-finite trial state (it rejects the
        // trial step and retries smaller). A finite state outside the model's domain ends
        // the step where it happens, naming the variable.
        let rhs = |tau: f64, y: &State| robot.checked_derivative(tau, y, &u);
        let dy0 = last_stage
            .as_ref()
            .and_then(|s| s.derivative_at(&self.y, &self.inputs));
        let (y1, dy1) = match stepper.advance_fsal(rhs, t, &self.y, dy0, t + h) {
            Ok(a) => (a.y, a.dy),
            Err(IntegrateError::NonFinite { t, index }) => {
                return Err(ModelError::discard(format!(
                    "{} became non-finite at t = {t} s",
                    state_name(index)
                )));
            }
            Err(IntegrateError::Rhs(message)) => return Err(ModelError::discard(message)),
            Err(e) => {
                return Err(ModelError::discard(format!(
                    "integration from t = {t} s failed: {e}"
                )));
            }
        };
        robot
            .check_domain(&y1)
            .map_err(|e| ModelError::discard(format!("at t = {} s: {e}", t + h)))?;
        *last_stage = dy1.map(|dy| LastStage {
            y: y1,
            inputs: self.inputs,
            dy,
        });
        self.y = y1;
        Ok(())
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> ModelResult {
        x.copy_from_slice(self.y.as_slice());
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> ModelResult {
        self.y.copy_from_slice(x);
        Ok(())
    }

    fn get_derivatives(&mut self, _ctx: &Context, dx: &mut [f64]) -> ModelResult {
        dx.copy_from_slice(self.derivative()?.as_slice());
        Ok(())
    }

    /// Exact directional derivatives ([`flexrobot::tangent`]): of the states, their
    /// derivatives and the outputs, with respect to the 20 states and the 6 inputs.
    fn directional_derivative(
        &mut self,
        _ctx: &Context,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> ModelResult {
        let mut dy = State::zeros();
        let mut du = [0.0; 6];
        for (vr, s) in knowns.iter().zip(seed) {
            match Quantity::of(*vr) {
                Some(Quantity::State(i)) => dy[i] += s,
                Some(Quantity::Input(i)) => du[i] += s,
                _ => {
                    return Err(ModelError::error(format!(
                        "cannot differentiate with respect to {}: the plant's directional \
                         derivatives are with respect to its {N_STATES} states and 6 inputs",
                        variable_name(*vr)
                    )));
                }
            }
        }
        let du = Inputs::from_array(du);
        let needs_dynamics = (unknowns.iter()).any(|vr| {
            matches!(
                Quantity::of(*vr),
                Some(Quantity::Derivative(N_DOF..) | Quantity::Energy)
            )
        });
        let robot = self.robot()?;
        let tangent = match needs_dynamics {
            true => Some(
                robot
                    .tangent(&self.y, &self.inputs())
                    .map_err(dynamics_error)?,
            ),
            false => None,
        };
        let d_dynamics = match &tangent {
            Some(t) => Some(t.apply(&dy, &du).map_err(dynamics_error)?),
            None => None,
        };
        let (d_sigma, d_sigma_dot) = joint_deflection(&dy);
        for (o, vr) in out.iter_mut().zip(unknowns) {
            *o = match (Quantity::of(*vr), &tangent, &d_dynamics) {
                (Some(Quantity::State(i)), _, _) => dy[i],
                (Some(Quantity::Derivative(i)), _, _) if i < N_DOF => dy[N_DOF + i],
                (Some(Quantity::Derivative(i)), _, Some(d)) => d[i],
                (Some(Quantity::Deflection(i)), _, _) => [d_sigma, d_sigma_dot].as_flattened()[i],
                (Some(Quantity::Energy), Some(t), _) => t.energy(&dy),
                _ => {
                    return Err(ModelError::error(format!(
                        "cannot differentiate {}: the plant's directional derivatives are of \
                         its states, their derivatives and its outputs",
                        variable_name(*vr)
                    )));
                }
            };
        }
        Ok(())
    }

    fn save_internal(&self, w: &mut Writer) {
        w.bool(self.running.is_some());
        let carried = self
            .running
            .as_ref()
            .and_then(|running| running.stepper.carried_step());
        w.bool(carried.is_some());
        w.f64(carried.unwrap_or(0.0));
    }

    fn load_internal(&mut self, ctx: &Context, r: &mut Reader) -> ModelResult {
        let running = r.bool()?;
        let has_carried = r.bool()?;
        let carried = r.f64()?;
        if running {
            self.exit_initialization(ctx)?;
            if let Some(running) = self.running.as_mut() {
                running
                    .stepper
                    .set_carried_step(has_carried.then_some(carried))
                    .map_err(|e| ModelError::error(format!("serialized FMU state: {e}")))?;
            }
        }
        Ok(())
    }
}

fmi2_export::export_fmu!(Plant);

#[cfg(test)]
mod tests {
    use super::*;

    fn vr(name: &str) -> u32 {
        Plant::info().vr(name).unwrap()
    }

    /// A context at time 0 without a tolerance (the plant's own rtol holds).
    fn ctx() -> Context<'static> {
        Context::detached(0.0, &Experiment::NONE)
    }

    fn set(p: &mut Plant, name: &str, value: f64) {
        Plant::table().set_real(p, vr(name), value).unwrap();
    }

    #[test]
    fn the_variable_table_is_valid_fmi() {
        model_description::validate(Plant::info()).unwrap();
        let xml = model_description::model_description_xml(Plant::info()).unwrap();
        assert!(xml.contains(r#"name="der(delta22_dot)""#) && xml.contains(r#"name="tau_m2""#));
        assert!(xml.contains(r#"name="der(q_b)""#));
    }

    #[test]
    fn every_derivative_is_a_calculated_initial_unknown_in_state_order() {
        use model_description::{Causality, Initial};
        let info = Plant::info();
        let s = &info.structure;
        assert_eq!(info.n_states, N_STATES);
        assert_eq!(s.derivatives.len(), N_STATES);
        for (i, d) in s.derivatives.iter().enumerate() {
            let var = info.real(d.vr).unwrap();
            // fmusim expects every derivative among the initial unknowns
            assert!(
                s.initial_unknowns.iter().any(|u| u.vr == d.vr),
                "{}",
                var.name
            );
            assert_eq!(var.causality, Causality::Local, "{}", var.name);
            assert_eq!(var.effective_initial(), Some(Initial::Calculated));
            // the state vector's order: [x, q_m, ẋ, q̇_m], as fmi2GetContinuousStates
            let state = info.real(var.derivative_of().unwrap()).unwrap();
            assert_eq!(state.name, state_name(i));
            let expected = if i < N_DOF {
                format!("der({})", COORDINATES[i].name)
            } else {
                format!("der({})", COORDINATES[i - N_DOF].rate)
            };
            assert_eq!(var.name, expected);
        }
        // the rates stay states and outputs under their names, with initial exact
        let rate = info.real(vr("q_b_dot")).unwrap();
        assert_eq!(rate.causality, Causality::Output);
        assert_eq!(rate.effective_initial(), Some(Initial::Exact));
        assert_eq!(rate.derivative_of(), None);
    }

    #[test]
    fn der_variables_equal_fmi2_get_derivatives_bit_for_bit() {
        let mut p = Plant::default();
        set(&mut p, "delta11", 0.01);
        set(&mut p, "q0_dot", 0.2);
        p.exit_initialization(&ctx()).unwrap();
        p.do_step(&ctx(), 0.0, 0.01).unwrap();
        let mut dx = [0.0; N_STATES];
        p.get_derivatives(&ctx(), &mut dx).unwrap();
        let derivatives = Plant::info().structure.derivatives.clone();
        for (d, expected) in derivatives.iter().zip(dx) {
            let got = Plant::table().get_real(&mut p, &ctx(), d.vr).unwrap();
            assert_eq!(got.to_bits(), expected.to_bits(), "vr {}", d.vr);
        }
    }

    #[test]
    fn serialised_state_round_trips_and_truncation_is_rejected() {
        let mut p = Plant::default();
        set(&mut p, "k_b", 400.0);
        p.exit_initialization(&ctx()).unwrap();
        set(&mut p, "tau0", 1.5);
        p.do_step(&ctx(), 0.0, 0.01).unwrap();
        let mut bytes = Vec::new();
        p.serialize(&mut bytes);
        let mut q = Plant::deserialize(&ctx(), &bytes).unwrap();
        p.do_step(&ctx(), 0.01, 0.01).unwrap();
        q.do_step(&ctx(), 0.01, 0.01).unwrap();
        assert_eq!(p.y, q.y);
        assert!(Plant::deserialize(&ctx(), &bytes[..bytes.len() - 1]).is_err());
    }

    #[test]
    fn reusing_the_last_stage_changes_no_bit() {
        // `a` steps on, reusing its last stage while state and inputs are unchanged; `b` is
        // restored from `a`'s serialised state before every step, so it evaluates afresh.
        let mut a = Plant::default();
        set(&mut a, "delta11", 0.01);
        a.exit_initialization(&ctx()).unwrap();
        for k in 0..20 {
            if k == 10 {
                set(&mut a, "tau_m1", 0.5);
            }
            let mut bytes = Vec::new();
            a.serialize(&mut bytes);
            let mut b = Plant::deserialize(&ctx(), &bytes).unwrap();
            let reused = |p: &Plant| {
                let r = p.running.as_ref().unwrap();
                let stage = r.last_stage.as_ref();
                stage
                    .and_then(|s| s.derivative_at(&p.y, &p.inputs))
                    .is_some()
            };
            assert_eq!(reused(&a), k != 0 && k != 10, "step {k}");
            assert!(!reused(&b));
            let t = k as f64 * 1e-3;
            a.do_step(&ctx(), t, 1e-3).unwrap();
            b.do_step(&ctx(), t, 1e-3).unwrap();
            assert_eq!(a.y.map(f64::to_bits), b.y.map(f64::to_bits), "step {k}");
        }
    }

    #[test]
    fn reading_energy_before_initialisation_reports_a_bad_parameter() {
        let mut p = Plant::default();
        set(&mut p, "m0", -40.0);
        let err = Plant::table()
            .get_real(&mut p, &ctx(), vr("energy"))
            .unwrap_err();
        assert!(err.message.contains("m0"), "{}", err.message);
    }

    /// The hook through value references: states and inputs as knowns, a state, a
    /// derivative, a deflection and the energy as unknowns, against `flexrobot::tangent`;
    /// a parameter is refused on either side, naming it.
    #[test]
    fn directional_derivatives_by_value_reference() {
        let mut p = Plant::default();
        set(&mut p, "delta11", 0.01);
        set(&mut p, "q1_dot", 0.3);
        set(&mut p, "tau_m1", 0.7);
        p.exit_initialization(&ctx()).unwrap();
        let knowns = [vr("q1"), vr("tau_m1"), vr("qm2")];
        let seed = [1.0, -2.0, 0.5];
        let unknowns = [
            vr("q1"),
            vr("der(q1)"),
            vr("der(q1_dot)"),
            vr("der(qm2_dot)"),
        ];
        let unknowns = [&unknowns[..], &[vr("sigma2"), vr("energy")]].concat();
        let mut out = vec![0.0; unknowns.len()];
        p.directional_derivative(&ctx(), &unknowns, &knowns, &seed, &mut out)
            .unwrap();
        let robot = p.robot().unwrap();
        let t = robot.tangent(&p.y, &p.inputs()).unwrap();
        let mut dy = State::zeros();
        dy[2] = 1.0;
        dy[flexrobot::state::QM + 1] = 0.5;
        let du = Inputs {
            tau_m: [-2.0, 0.0],
            ..Inputs::default()
        };
        let d = t.apply(&dy, &du).unwrap();
        let expected = [1.0, 0.0, d[N_DOF + 2], d[N_DOF + 9], 0.5, t.energy(&dy)];
        assert_eq!(out, expected);
        let err = p
            .directional_derivative(&ctx(), &[vr("q1")], &[vr("k_b")], &[1.0], &mut [0.0])
            .unwrap_err();
        assert!(
            err.message.contains("with respect to k_b"),
            "{}",
            err.message
        );
        let err = p
            .directional_derivative(&ctx(), &[vr("rtol")], &[vr("q1")], &[1.0], &mut [0.0])
            .unwrap_err();
        assert!(
            err.message.contains("cannot differentiate rtol"),
            "{}",
            err.message
        );
    }

    #[test]
    fn integrator_items_round_trip() {
        for m in IntegratorKind::ALL {
            assert_eq!(IntegratorKind::try_from(i32::from(m)), Ok(m));
        }
        assert_eq!(IntegratorKind::try_from(3), Err(3));
    }
}
