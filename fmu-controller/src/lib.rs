//! `IfsmController`: the integrated fixed-time sliding-mode controller of Fu, Ai & Chen
//! (Appl. Sci. 2021, Sec. 3–4) and the comparison laws of Sec. 5, as an FMI 2.0
//! Co-Simulation FMU.
//!
//! A thin adapter over `flexrobot_control::controller` (the `mode` Enumeration of its
//! laws is [`ModeItem`]). Outputs at t are computed from the
//! inputs set at t (direct feedthrough), for the command the host holds over the next step
//! (`flexrobot_control::hold`: the law at the middle of the hold; the hold is `sample_time`,
//! or by default the step of the last `fmi2DoStep`); `fmi2DoStep` refuses a step larger
//! than the design holds and integrates the hybrid-trajectory generator (Eq. (36)) across
//! the step with the inputs held.
#![forbid(unsafe_code)]

pub mod variables;

use flexrobot::params::{N_PARAMS, SPECS};
use flexrobot::state::initial_state;
use flexrobot::{Params, Robot, State};
use flexrobot_control::controller::{Command, Controller, Hybrid, Mode};
use flexrobot_control::gains::ControllerGains;
use flexrobot_control::lqr_design::DesignConfiguration;
use flexrobot_control::trajectory::{Desired, paper_trajectory};
use fmi2_export::serial::{Reader, Writer};
use fmi2_export::table::Table;
use fmi2_export::{Context, Model, ModelError, ModelResult};
use numerics::integrate::{Integrator, Method, Tolerances};

/// Step of the RK4 integration of the (linear, slow) hybrid generator within a step [s].
const HYBRID_STEP: f64 = 1e-3;

fmi2_export::choice! {
    /// The `Trajectory` enumeration: where the desired trajectory comes from.
    pub enum Trajectory {
        /// The paper's trajectory of Sec. 5.
        Paper = 1, "Paper",
            "q_d0 = cos(pi t/5) - 1, q_d1 = sin(pi t/5), q_d2 = cos(pi t/5) (Sec. 5)";
        /// q_d, q̇_d, q̈_d from the `ref_*` inputs.
        Inputs = 2, "Inputs", "q_d and its first and second derivatives from the ref_* inputs";
    }
}

fmi2_export::choice! {
    /// The `Mode` enumeration: which law ([`Mode`]), named as in the paper (Sec. 5) with
    /// `_` for its "-".
    pub enum ModeItem {
        /// [`Mode::Ifsm`].
        Ifsm = 1, "IFSM", "fixed-time sliding mode on the hybrid trajectory + fast LQR + \
            flexible compensation (the paper's IFSM)";
        /// [`Mode::IfsmNv`].
        IfsmNv = 2, "IFSM_NV", "fixed-time sliding mode on q_d, no vibration suppression";
        /// [`Mode::Ism`].
        Ism = 3, "ISM", "conventional sliding mode (s = de/dt + lambda e) on the hybrid \
            trajectory + fast LQR";
        /// [`Mode::IsmNv`].
        IsmNv = 4, "ISM_NV", "conventional sliding mode on q_d, no vibration suppression";
    }
}

impl From<ModeItem> for Mode {
    fn from(item: ModeItem) -> Self {
        match item {
            ModeItem::Ifsm => Mode::Ifsm,
            ModeItem::IfsmNv => Mode::IfsmNv,
            ModeItem::Ism => Mode::Ism,
            ModeItem::IsmNv => Mode::IsmNv,
        }
    }
}

/// One evaluation of the law: the command and what it was computed with.
#[derive(Clone, Copy, Debug)]
struct Evaluation {
    /// The time it is for.
    t: f64,
    command: Command,
    desired: Desired,
    /// The (re-anchored) hybrid state.
    z: Hybrid,
}

/// One instance of the controller.
#[derive(Clone, Debug)]
pub struct IfsmController {
    /// Measured plant state (inputs).
    y: State,
    /// The ref_* inputs (trajectory = Inputs).
    reference: Desired,
    /// The controller's model of the plant's parameters, in `SPECS` order.
    nominal: [f64; N_PARAMS],
    gains: ControllerGains,
    /// Where both LQR gains are designed (parameters `design_q0..2`), never the inputs.
    design: DesignConfiguration,
    mode: ModeItem,
    trajectory: Trajectory,
    eh_from_state: bool,
    /// The hold the law allows for \[s\] (parameter `sample_time`); 0: the last step.
    sample_time: f64,
    /// The size of the last `fmi2DoStep` \[s\] (0 before the first).
    last_step: f64,
    /// Hybrid generator state [e_h, ė_h].
    z: Hybrid,
    /// Designed at exit-initialisation from the parameters (a function of them only).
    controller: Option<Controller>,
    /// The law evaluated for the current inputs, time and hybrid state (cleared by every
    /// change), so that reading n outputs evaluates it once and the step starts from it.
    cached: Option<Evaluation>,
}

impl Default for IfsmController {
    fn default() -> Self {
        Self {
            y: initial_state(),
            reference: Desired::default(),
            nominal: SPECS.map(|s| s.default),
            gains: ControllerGains::default(),
            design: DesignConfiguration::default(),
            mode: ModeItem::Ifsm,
            trajectory: Trajectory::Paper,
            eh_from_state: true,
            sample_time: 0.0,
            last_step: 0.0,
            z: Hybrid::zeros(),
            controller: None,
            cached: None,
        }
    }
}

impl IfsmController {
    /// What the law is designed from, as the parameters are set: the law, the nominal
    /// model, the gains and the design configuration. For model-level analyses of the
    /// controller that set its parameters through [`variables::table`] by their FMU names
    /// (`spacerobot-study`'s linearisation); the FMU itself does not use it.
    pub fn law_parameters(&self) -> (Mode, Params, ControllerGains, DesignConfiguration) {
        (
            self.mode.into(),
            Params::from_array(self.nominal),
            self.gains,
            self.design,
        )
    }

    fn desired(&self, t: f64) -> Desired {
        match self.trajectory {
            Trajectory::Inputs => self.reference,
            Trajectory::Paper => paper_trajectory(t),
        }
    }

    /// Designs the controller from the parameters (at the design configuration, whatever
    /// the inputs hold), naming the first invalid parameter. A design already made in this
    /// process from the same parameters is reused ([`designs`]).
    fn design(&self) -> ModelResult<Controller> {
        let key = designs::key(self.mode, &self.nominal, &self.gains, &self.design);
        if let Some(r) = designs::get(&key) {
            return r;
        }
        let r = self.design_uncached();
        designs::put(key, r.clone());
        r
    }

    /// [`Self::design`] without the cache: the two Riccati solves of `Controller::new`.
    fn design_uncached(&self) -> ModelResult<Controller> {
        // The rows keep every nominal_* parameter > 0, which is all Robot::new needs.
        let nominal = Robot::new(Params::from_array(self.nominal))
            .map_err(|e| ModelError::error(format!("the nominal model: {e}")))?;
        Controller::new(self.mode.into(), nominal, self.gains, &self.design)
            .map_err(|e| ModelError::error(e.to_string()))
    }

    /// The hybrid state at the current time for the current inputs: before the design,
    /// started on the measured state (or on q_d); after it, the integrated one, restarted on
    /// the measured state where the plant is further than `reanchor` from it
    /// ([`Controller::anchored_hybrid`]; only when the trajectory starts on the measured
    /// state, `eh_from_state`).
    fn z_at(&self, desired: &Desired) -> Hybrid {
        match &self.controller {
            Some(c) if self.eh_from_state => c.anchored_hybrid(&self.y, desired, &self.z),
            Some(_) => self.z,
            None => Controller::initial_hybrid(&self.y, desired, self.eh_from_state),
        }
    }

    /// The hybrid state at the FMU's time `t` ([`Self::z_at`]).
    fn z_now(&self, t: f64) -> Hybrid {
        self.reference(t).1
    }

    /// The desired trajectory and the hybrid state ([`Self::z_at`]) at the FMU's time `t`.
    fn reference(&self, t: f64) -> (Desired, Hybrid) {
        let desired = self.desired(t);
        (desired, self.z_at(&desired))
    }

    /// The evaluation of the law cached for the FMU's time `t` (bit for bit), if any.
    fn cached_at(&self, t: f64) -> Option<&Evaluation> {
        self.cached
            .as_ref()
            .filter(|e| e.t.to_bits() == t.to_bits())
    }

    /// The hold the command is computed for: `sample_time`, or the last step.
    fn hold(&self) -> f64 {
        if self.sample_time > 0.0 {
            self.sample_time
        } else {
            self.last_step
        }
    }

    /// The largest communication step the design holds (parameter `max_step`).
    fn max_step(&mut self) -> ModelResult<f64> {
        Ok(self.design()?.largest_step())
    }

    /// A step of `h` (or a `sample_time` of `h`), or the error that names why the design
    /// cannot hold it.
    fn check_step(c: &Controller, what: &str, h: f64) -> ModelResult {
        if h <= c.largest_step() {
            return Ok(());
        }
        Err(ModelError::error(format!(
            "{what} = {h} s is larger than max_step = {:.6} s, the largest step this design \
             holds: the law allows for the hold of the command by predicting the state half \
             a step ahead, which needs the fastest natural frequency of the nominal model \
             ({:.2} rad/s at the design configuration) sampled with omega h <= 3 pi / 4 \
             (docs/CONTROLLER.md, \"The host's step\")",
            c.largest_step(),
            c.fastest_mode(),
        )))
    }

    /// The fixed-time bound of Eq. (35) for the gains as set.
    fn t_fixed(&self) -> ModelResult<f64> {
        let g = self.gains.fixed_time;
        g.validate().map_err(|e| ModelError::error(e.to_string()))?;
        Ok(g.t_fixed())
    }

    /// The law at the FMU's time `t` (the instance's, from the layer).
    fn command(&mut self, t: f64) -> ModelResult<Command> {
        if let Some(e) = self.cached_at(t) {
            return Ok(e.command);
        }
        // The designed controller (by reference: it is large), or during initialisation
        // one designed now.
        let designed;
        let c = match &self.controller {
            Some(c) => c,
            None => {
                designed = self.design()?;
                &designed
            }
        };
        let (desired, z) = self.reference(t);
        let cmd = c
            .command_held(&self.y, &desired, &z, self.hold())
            .ok_or_else(|| {
                ModelError::error("the nominal model is singular at the measured state")
            })?;
        if let Some(i) = cmd.torques().iter().position(|v| !v.is_finite()) {
            return Err(ModelError::error(format!(
                "the command {} is not finite at t = {t} s",
                ["tau0", "tau_m1", "tau_m2"][i],
            )));
        }
        self.cached = Some(Evaluation {
            t,
            command: cmd,
            desired,
            z,
        });
        Ok(cmd)
    }
}

/// The designs made in this process, by the parameters they were made from, so that
/// instantiating again with the same parameters (a parameter sweep's repeated points, an
/// importer that re-instantiates or resets per run, restoring an FMU state) skips the two
/// Riccati solves. The design is a deterministic function of the parameters
/// (`Controller::new`), and the cached one is a copy of that very value, so the results
/// are bit-identical with and without the cache. A failed design (its error, with the
/// same message) is kept too: a Riccati equation without a solution is the slowest case.
mod designs {
    use super::{
        Controller, ControllerGains, DesignConfiguration, ModeItem, ModelResult, N_PARAMS,
    };
    use model_description::hash::fnv1a64;
    use std::collections::VecDeque;
    use std::sync::{Mutex, MutexGuard, PoisonError};

    /// The most recent designs kept (a `Controller` is a plain `Copy` value). A fuzzing
    /// build (`cfg(fuzzing)`, set by cargo-fuzz) keeps more, so that the parameter sets
    /// that recur over a campaign's corpus are served from the cache: the same code, with
    /// the Riccati equations solved once per parameter set instead of once per input
    /// (fuzz/README.md).
    pub(super) const CAPACITY: usize = if cfg!(fuzzing) { 4096 } else { 16 };

    /// A key, its hash (compared first, so a lookup costs one `u64` per design kept) and
    /// the design.
    type Designs = VecDeque<(u64, String, ModelResult<Controller>)>;

    static DESIGNS: Mutex<Designs> = Mutex::new(VecDeque::new());

    /// Everything the design reads, exactly: the derived `Debug` names every field, and
    /// `f64`'s `Debug` is the shortest text that reads back to the same bits (it tells
    /// -0.0 from 0.0), so equal keys mean bit-equal inputs (NaN aside, which the design
    /// rejects).
    pub(super) fn key(
        mode: ModeItem,
        nominal: &[f64; N_PARAMS],
        gains: &ControllerGains,
        design: &DesignConfiguration,
    ) -> String {
        format!("{mode:?} {nominal:?} {gains:?} {design:?}")
    }

    fn lock() -> MutexGuard<'static, Designs> {
        // Nothing in the critical sections below can leave the list inconsistent.
        DESIGNS.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn find<'a>(designs: &'a Designs, hash: u64, key: &str) -> Option<&'a ModelResult<Controller>> {
        designs
            .iter()
            .find(|(h, k, _)| *h == hash && k == key)
            .map(|(_, _, r)| r)
    }

    pub(super) fn get(key: &str) -> Option<ModelResult<Controller>> {
        find(&lock(), fnv1a64(key.as_bytes()), key).cloned()
    }

    pub(super) fn put(key: String, r: ModelResult<Controller>) {
        let mut designs = lock();
        let hash = fnv1a64(key.as_bytes());
        if find(&designs, hash, &key).is_some() {
            return;
        }
        if designs.len() == CAPACITY {
            designs.pop_front();
        }
        designs.push_back((hash, key, r));
    }
}

impl Model for IfsmController {
    fn table() -> &'static Table<Self> {
        variables::table()
    }

    fn changed(&mut self) {
        self.cached = None;
    }

    fn exit_initialization(&mut self, ctx: &Context) -> ModelResult {
        self.cached = None;
        let c = self.design()?;
        if self.sample_time > 0.0 {
            Self::check_step(&c, "sample_time", self.sample_time)?;
        }
        let desired = self.desired(ctx.time());
        self.z = Controller::initial_hybrid(&self.y, &desired, self.eh_from_state);
        self.controller = Some(c);
        Ok(())
    }

    fn do_step(&mut self, ctx: &Context, t: f64, h: f64) -> ModelResult {
        // The step starts where the outputs at the FMU's time were computed from
        // (re-anchored if so).
        let now = ctx.time();
        let (d0, z0) = match self.cached_at(now) {
            Some(e) => (e.desired, e.z),
            None => self.reference(now),
        };
        self.cached = None;
        let c = self
            .controller
            .as_ref()
            .ok_or_else(|| ModelError::error("the controller is not initialised"))?;
        Self::check_step(c, "the communication step h", h)?;
        if c.mode().suppresses_vibration() {
            let y = self.y;
            // q_d at the last stage's time (RK4 asks for t, t + h/2 twice, t + h); d0 is
            // q_d at the FMU's time, which t matches to TIME_RTOL.
            let mut last = (now, d0);
            let rhs = |tt: f64, z: &Hybrid| {
                if tt != last.0 {
                    last = (tt, self.desired(tt));
                }
                Ok::<_, std::convert::Infallible>(c.hybrid_derivative(&y, &last.1, z))
            };
            let mut rk4: Integrator<6> =
                Integrator::new(Method::Rk4 { h: HYBRID_STEP }, Tolerances::default())
                    .map_err(|e| ModelError::error(e.to_string()))?;
            let (z1, _) = rk4.advance(rhs, t, &z0, t + h).map_err(|e| {
                ModelError::discard(format!("hybrid trajectory generator at t = {t} s: {e}"))
            })?;
            self.z = z1;
        }
        self.last_step = h;
        Ok(())
    }

    fn save_internal(&self, w: &mut Writer) {
        w.f64(self.last_step);
        w.f64s(self.z.as_slice());
        w.bool(self.controller.is_some());
    }

    fn load_internal(&mut self, _ctx: &Context, r: &mut Reader) -> ModelResult {
        self.last_step = r.f64()?;
        if !(self.last_step.is_finite() && self.last_step >= 0.0) {
            return Err(ModelError::error(format!(
                "the saved last step {} s is not a step (finite and >= 0)",
                self.last_step
            )));
        }
        r.f64s(self.z.as_mut_slice())?;
        let designed = r.bool()?;
        if designed {
            // The design is a deterministic function of the parameters.
            self.controller = Some(self.design()?);
        }
        Ok(())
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
    fn t_fixed_follows_the_gains_as_set() {
        let table = IfsmController::table();
        let vr = |name| IfsmController::info().vr(name).unwrap();
        let mut c = IfsmController::default();
        // The tuned defaults (gamma1 110, beta1 3, gamma2 1.5, beta2 6): Eq. (35) gives 3.939 s.
        let ctx = Context::detached(0.0, &fmi2_export::Experiment::NONE);
        let t_fixed = table.get_real(&mut c, &ctx, vr("T_fixed")).unwrap();
        assert!((t_fixed - 3.9390).abs() < 5e-4, "{t_fixed}");
        // The paper's printed gains: 3.2958 s.
        for (name, v) in [
            ("gamma1", 40.0),
            ("beta1", 3.0),
            ("gamma2", 3.0),
            ("beta2", 5.0),
        ] {
            table.set_real(&mut c, vr(name), v).unwrap();
        }
        let t_fixed = table.get_real(&mut c, &ctx, vr("T_fixed")).unwrap();
        assert!((t_fixed - 3.2958).abs() < 5e-5, "{t_fixed}");
    }

    #[test]
    fn a_cached_design_is_the_design_bit_for_bit() {
        let bits = |c: &Controller| format!("{c:?}");
        let mut m = IfsmController::default();
        let fresh = m.design_uncached().unwrap();
        m.design().unwrap();
        assert_eq!(bits(&m.design().unwrap()), bits(&fresh));
        // Other parameters, other design, whatever is cached; -0.0 is not 0.0.
        for change in [
            |m: &mut IfsmController| m.gains.qs[0] = 4e3,
            |m: &mut IfsmController| m.nominal[0] *= 1.01,
            |m: &mut IfsmController| m.design.q[1] = 0.2,
            |m: &mut IfsmController| m.mode = ModeItem::Ism,
            |m: &mut IfsmController| m.gains.tau_max[0] = -0.0,
        ] {
            change(&mut m);
            let fresh = m.design_uncached().unwrap();
            m.design().unwrap();
            assert_eq!(bits(&m.design().unwrap()), bits(&fresh));
        }
        // A failed design: the same error from the cache.
        m.gains.rs = 0.0;
        let fresh = m.design_uncached().unwrap_err();
        m.design().unwrap_err();
        assert_eq!(m.design().unwrap_err(), fresh);
        assert_ne!(
            designs::key(m.mode, &m.nominal, &m.gains, &m.design),
            designs::key(
                m.mode,
                &m.nominal,
                &ControllerGains {
                    tau_max: [0.0; 3],
                    ..m.gains
                },
                &m.design
            )
        );
    }

    #[test]
    fn the_design_cache_keeps_the_most_recent_designs() {
        let key = |i: usize| format!("eviction test {i}");
        let failed = |i: usize| Err(ModelError::error(format!("design {i}")));
        for i in 0..=designs::CAPACITY {
            designs::put(key(i), failed(i));
        }
        assert!(
            designs::get(&key(0)).is_none(),
            "the oldest design is evicted"
        );
        let last = designs::CAPACITY;
        assert_eq!(designs::get(&key(last)), Some(failed(last)));
        // A key already kept is not added twice.
        designs::put(key(last), failed(0));
        assert_eq!(designs::get(&key(last)), Some(failed(last)));
    }

    #[test]
    fn a_saved_state_with_a_step_that_is_no_step_is_rejected() {
        let m = IfsmController::default();
        for bad in [f64::NAN, -1e-3, f64::INFINITY] {
            let mut bytes = Vec::new();
            let mut w = Writer::new(&mut bytes);
            w.f64(bad);
            w.f64s(m.z.as_slice());
            w.bool(false);
            let mut loaded = IfsmController::default();
            let ctx = Context::detached(0.0, &fmi2_export::Experiment::NONE);
            let e = (loaded.load_internal(&ctx, &mut Reader::new(&bytes))).unwrap_err();
            assert!(e.message.contains("is not a step"), "{bad}: {}", e.message);
        }
    }

    #[test]
    fn trajectory_items_round_trip() {
        for t in Trajectory::ALL {
            assert_eq!(Trajectory::try_from(i32::from(t)), Ok(t));
        }
        assert_eq!(Trajectory::try_from(0), Err(0));
    }
}
