//! `IfsmController`: the integrated fixed-time sliding-mode controller of Fu, Ai & Chen
//! (Appl. Sci. 2021, Sec. 3–4) and the comparison laws of Sec. 5, as an FMI 2.0
//! Co-Simulation FMU.
//!
//! A thin adapter over `flexrobot::controller`. Outputs at t are computed from the
//! inputs set at t (direct feedthrough); `fmi2DoStep` integrates the hybrid-trajectory
//! generator (Eq. (36)) across the step with the inputs held.

pub mod variables;

use flexrobot::control::{Desired, paper_trajectory};
use flexrobot::controller::{Command, Controller, ControllerGains, Hybrid, Mode};
use flexrobot::integrate::{Integrator, Method, Tolerances};
use flexrobot::lqr_design::DesignConfiguration;
use flexrobot::params::SPECS;
use flexrobot::state::initial_state;
use flexrobot::{Params, Robot, State};
use fmi2_export::serial::{Reader, Writer};
use fmi2_export::{Experiment, Model, ModelError, ModelResult};
use model_description::ModelInfo;
use nalgebra::Vector3;
use variables::{exponents_to_array, gains_from_array, gains_to_array, vr};

/// Step of the RK4 integration of the (linear, slow) hybrid generator within a step [s].
const HYBRID_STEP: f64 = 1e-3;

/// One instance of the controller.
#[derive(Clone, Debug)]
pub struct IfsmController {
    /// Measured plant state (inputs).
    y: State,
    /// ref_* inputs.
    reference: [f64; 9],
    nominal: [f64; 14],
    gains: [f64; 26],
    exponents: [i32; 8],
    mode: i32,
    trajectory: i32,
    eh_from_state: bool,
    /// Current time (start of the next step).
    time: f64,
    /// Hybrid generator state [e_h, ė_h].
    z: Hybrid,
    /// Designed at exit-initialisation, from the parameters and this measured state.
    controller: Option<Controller>,
    /// The measured state the controller was designed at (kept so that a serialised
    /// FMU state re-designs exactly the same gains).
    y_design: State,
    /// The command for the current inputs, time and hybrid state (cleared by every
    /// change), so that reading n outputs evaluates the law once.
    cached: Option<Command>,
}

impl Default for IfsmController {
    fn default() -> Self {
        let g = ControllerGains::default();
        Self {
            y: initial_state(),
            reference: [0.0; 9],
            nominal: SPECS.map(|s| s.default),
            gains: gains_to_array(&g),
            exponents: exponents_to_array(&g),
            mode: 1,
            trajectory: 1,
            eh_from_state: true,
            time: 0.0,
            z: Hybrid::zeros(),
            controller: None,
            y_design: initial_state(),
            cached: None,
        }
    }
}

fn mode_of(v: i32) -> Option<Mode> {
    [Mode::Ifsm, Mode::IfsmNv, Mode::Ism, Mode::IsmNv]
        .get((v - 1) as usize)
        .copied()
}

impl IfsmController {
    fn desired(&self, t: f64) -> Desired {
        if self.trajectory == 2 {
            let r = &self.reference;
            Desired {
                q: Vector3::new(r[0], r[1], r[2]),
                qd: Vector3::new(r[3], r[4], r[5]),
                qdd: Vector3::new(r[6], r[7], r[8]),
            }
        } else {
            paper_trajectory(t)
        }
    }

    /// Designs the controller from the parameters and the measured state, naming the
    /// first invalid parameter.
    fn design(&self, y: &State) -> ModelResult<Controller> {
        let nominal = Robot::new(Params::from_array(self.nominal)).map_err(|e| {
            ModelError::error(format!(
                "invalid nominal_{} = {}: it must be finite and > 0",
                e.name, e.value
            ))
        })?;
        let mode = mode_of(self.mode)
            .ok_or_else(|| ModelError::error(format!("mode = {} is not a Mode item", self.mode)))?;
        let gains = gains_from_array(&self.gains, &self.exponents);
        Controller::new(mode, nominal, gains, &DesignConfiguration::of_state(y))
            .map_err(|e| ModelError::error(e.to_string()))
    }

    /// The controller: the designed one, or during initialisation one designed now.
    fn controller(&self) -> ModelResult<Controller> {
        match self.controller {
            Some(c) => Ok(c),
            None => self.design(&self.y),
        }
    }

    fn z_now(&self) -> Hybrid {
        match self.controller {
            Some(_) => self.z,
            None => {
                Controller::initial_hybrid(&self.y, &self.desired(self.time), self.eh_from_state)
            }
        }
    }

    fn command(&mut self) -> ModelResult<Command> {
        if let Some(cmd) = self.cached {
            return Ok(cmd);
        }
        let c = self.controller()?;
        let cmd = c
            .command(&self.y, &self.desired(self.time), &self.z_now())
            .ok_or_else(|| {
                ModelError::error("the nominal model is singular at the measured state")
            })?;
        let values = [cmd.tau0, cmd.tau_m[0], cmd.tau_m[1]];
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::error(format!(
                "the command {} is not finite at t = {} s",
                ["tau0", "tau_m1", "tau_m2"][i],
                self.time
            )));
        }
        self.cached = Some(cmd);
        Ok(cmd)
    }
}

impl Model for IfsmController {
    fn info() -> &'static ModelInfo {
        variables::info()
    }

    fn setup_experiment(&mut self, experiment: Experiment) -> ModelResult {
        self.cached = None;
        self.time = experiment.start_time;
        Ok(())
    }

    fn exit_initialization(&mut self) -> ModelResult {
        self.cached = None;
        let c = self.design(&self.y)?;
        self.y_design = self.y;
        self.z = Controller::initial_hybrid(&self.y, &self.desired(self.time), self.eh_from_state);
        self.controller = Some(c);
        Ok(())
    }

    fn get_real(&mut self, r: u32) -> ModelResult<f64> {
        Ok(match r {
            _ if r < vr::REF => self.y[r as usize],
            _ if r < vr::TAU => self.reference[(r - vr::REF) as usize],
            _ if r < vr::DIAGNOSTICS => {
                let c = self.command()?;
                [c.tau0, c.tau_m[0], c.tau_m[1]][(r - vr::TAU) as usize]
            }
            _ if r < vr::HYBRID => {
                let c = self.command()?;
                let i = (r - vr::DIAGNOSTICS) as usize;
                [c.qd, c.e, c.qh, c.s, c.force][i / 3][i % 3]
            }
            _ if r < vr::NOMINAL => self.z_now()[(r - vr::HYBRID) as usize],
            _ if r < vr::GAIN => self.nominal[(r - vr::NOMINAL) as usize],
            _ if r < vr::T_FIXED => self.gains[(r - vr::GAIN) as usize],
            vr::T_FIXED => {
                let g = gains_from_array(&self.gains, &self.exponents).fixed_time;
                g.validate().map_err(|e| ModelError::error(e.to_string()))?;
                g.t_fixed()
            }
            _ => {
                return Err(ModelError::no_variable("Real", r));
            }
        })
    }

    fn set_real(&mut self, r: u32, value: f64) -> ModelResult {
        self.cached = None;
        match r {
            _ if r < vr::REF => self.y[r as usize] = value,
            _ if r < vr::TAU => self.reference[(r - vr::REF) as usize] = value,
            _ if (vr::NOMINAL..vr::GAIN).contains(&r) => {
                self.nominal[(r - vr::NOMINAL) as usize] = value
            }
            _ if (vr::GAIN..vr::T_FIXED).contains(&r) => {
                self.gains[(r - vr::GAIN) as usize] = value
            }
            _ => {
                return Err(ModelError::not_settable("Real", r));
            }
        }
        Ok(())
    }

    fn get_integer(&mut self, r: u32) -> ModelResult<i32> {
        match r {
            vr::MODE => Ok(self.mode),
            vr::TRAJECTORY => Ok(self.trajectory),
            _ if (vr::EXPONENT..vr::EXPONENT + 8).contains(&r) => {
                Ok(self.exponents[(r - vr::EXPONENT) as usize])
            }
            _ => Err(ModelError::no_variable("Integer", r)),
        }
    }

    fn set_integer(&mut self, r: u32, value: i32) -> ModelResult {
        self.cached = None;
        match r {
            vr::MODE => self.mode = value,
            vr::TRAJECTORY => self.trajectory = value,
            _ if (vr::EXPONENT..vr::EXPONENT + 8).contains(&r) => {
                self.exponents[(r - vr::EXPONENT) as usize] = value
            }
            _ => {
                return Err(ModelError::no_variable("Integer", r));
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, r: u32) -> ModelResult<bool> {
        match r {
            vr::EH_FROM_STATE => Ok(self.eh_from_state),
            _ => Err(ModelError::no_variable("Boolean", r)),
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> ModelResult {
        self.cached = None;
        match r {
            vr::EH_FROM_STATE => self.eh_from_state = value,
            _ => {
                return Err(ModelError::no_variable("Boolean", r));
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> ModelResult {
        self.cached = None;
        let c = self
            .controller
            .ok_or_else(|| ModelError::error("the controller is not initialised"))?;
        if c.mode().suppresses_vibration() {
            let y = self.y;
            let rhs = |tt: f64, z: &Hybrid| {
                Ok::<_, std::convert::Infallible>(c.hybrid_derivative(&y, &self.desired(tt), z))
            };
            let mut rk4: Integrator<6> =
                Integrator::new(Method::Rk4 { h: HYBRID_STEP }, Tolerances::default())
                    .map_err(|e| ModelError::error(e.to_string()))?;
            let (z1, _) = rk4.advance(rhs, t, &self.z, t + h).map_err(|e| {
                ModelError::discard(format!("hybrid trajectory generator at t = {t} s: {e}"))
            })?;
            self.z = z1;
        }
        self.time = t + h;
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new(out);
        w.f64s(self.y.as_slice());
        w.f64s(&self.reference);
        w.f64s(&self.nominal);
        w.f64s(&self.gains);
        self.exponents.iter().for_each(|v| w.i32(*v));
        w.i32(self.mode);
        w.i32(self.trajectory);
        w.bool(self.eh_from_state);
        w.f64(self.time);
        w.f64s(self.z.as_slice());
        w.bool(self.controller.is_some());
        w.f64s(self.y_design.as_slice());
    }

    fn deserialize(bytes: &[u8]) -> ModelResult<Self> {
        let mut r = Reader::new(bytes);
        let mut c = Self::default();
        r.f64s(c.y.as_mut_slice())?;
        r.f64s(&mut c.reference)?;
        r.f64s(&mut c.nominal)?;
        r.f64s(&mut c.gains)?;
        for v in c.exponents.iter_mut() {
            *v = r.i32()?;
        }
        c.mode = r.i32()?;
        c.trajectory = r.i32()?;
        c.eh_from_state = r.bool()?;
        c.time = r.f64()?;
        let mut z = [0.0; 6];
        r.f64s(&mut z)?;
        let designed = r.bool()?;
        r.f64s(c.y_design.as_mut_slice())?;
        r.finish()?;
        if designed {
            // The design is a deterministic function of the parameters and y_design.
            c.controller = Some(c.design(&c.y_design)?);
        }
        c.z = Hybrid::from(z);
        Ok(c)
    }
}

fmi2_export::export_fmu!(IfsmController);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_variable_table_is_valid_fmi() {
        model_description::validate(IfsmController::info()).unwrap();
    }

    #[test]
    fn t_fixed_at_the_paper_gains() {
        let mut c = IfsmController {
            gains: gains_to_array(&ControllerGains::paper_law()),
            ..IfsmController::default()
        };
        assert!((c.get_real(vr::T_FIXED).unwrap() - 3.2958).abs() < 5e-5);
    }
}
