//! A system of Co-Simulation FMUs wired by name, and the one fixed-step loop that steps
//! it: in a whole run ([`System::run`]) or step by step ([`System::init`],
//! [`System::step`], get and set by name, FMU states).
//!
//! At each communication point t_k = t_0 + k·h the members exchange, the recording takes
//! its row, and every member does `fmi2DoStep(t_k, h)`, in member order. The exchange
//! follows the [`Coupling`]:
//!
//! - **Gauss–Seidel** from a first member: in turn, each member gets its signals, its
//!   outputs are read and set on the inputs they feed, so that a member with direct
//!   feedthrough (a controller) answers the outputs of the members before it at the same
//!   point;
//! - **Jacobi**: every member's outputs are read, then every input is set (at t_0 the
//!   connectors hold their start values or zero, or get the outputs after initialisation).
//!
//! Initialisation: `fmi2SetupExperiment` and the start values, then Initialization Mode,
//! in which a Gauss–Seidel system exchanges once (so that a controller sees the plant's
//! initial state before `fmi2ExitInitializationMode`).
//!
//! Instances are kept between runs (`fmi2Reset`, FMPy's parameter-variation pattern) when
//! a run asks to keep them; a member that ended in `fmi2Fatal`, whose reset fails, or whose
//! logging changes is instantiated anew.

use crate::archive::Fmu;
use crate::description::{Causality, Variable};
use crate::error::{EngineError, unknown, usage};
use crate::outcome::{Outcome, Status};
use crate::plan::{Plan, Source};
use crate::signal::Signal;
use crate::value::{self, Value};
use crate::wiring::Wiring;
use fmi_import::{CallError, LogLine, LogSink, Slave, StateId};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How the members exchange at a communication point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coupling {
    /// Gauss–Seidel, starting with this member, then the others in member order.
    GaussSeidel {
        /// The index of the member that goes first.
        first: usize,
    },
    /// Jacobi: all outputs read, then all inputs set.
    Jacobi {
        /// What the wired inputs hold before the first exchange.
        connectors: Connectors,
    },
}

/// The value of a Jacobi connector before its first exchange.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Connectors {
    /// The input's start value: no exchange at t_0 (the plant's first step holds its
    /// inputs' start values).
    Start,
    /// Zero (false, ""): no exchange at t_0 either (FMPy's SSP runner).
    Zero,
    /// The outputs after initialisation: an exchange at t_0 too (ecos's SSP runner).
    Outputs,
}

/// The experiment of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// t_0 \[s\].
    pub start_time: f64,
    /// The stop time handed to `fmi2SetupExperiment` (`None`: not defined).
    pub stop_time: Option<f64>,
    /// The tolerance handed to `fmi2SetupExperiment` (`None`: not defined).
    pub tolerance: Option<f64>,
}

/// Everything a run is given besides the system.
pub struct RunSpec {
    /// The experiment; `stop_time` is where the run stops.
    pub experiment: Experiment,
    /// The communication step h \[s\]; (stop − start) must be a multiple of it.
    pub step: f64,
    /// Start values and parameters: (member, variable name, value), set before
    /// Initialization Mode.
    pub start_values: Vec<(usize, String, Value)>,
    /// External signals: (member, input names, signal).
    pub signals: Vec<(usize, Vec<String>, Signal)>,
    /// The names to record (see [`System::resolve`]).
    pub record: Vec<String>,
    /// Bounds (name, low, high) on values, checked at every point.
    pub bounds: Vec<(String, f64, f64)>,
    /// Keep every n-th communication point (the last always).
    pub decimate: usize,
    /// `loggingOn` of `fmi2Instantiate`.
    pub logging_on: bool,
    /// Keep the instances for the next run (reset then) instead of freeing them.
    pub keep: bool,
    /// A wall-clock limit for the run: past it, the run stops with
    /// [`Status::Timeout`] (checked every [`TIMEOUT_CHECK`] communication points).
    pub timeout: Option<Duration>,
}

/// Communication points between two reads of the clock for [`RunSpec::timeout`] (a read
/// costs about as much as an FMI call).
pub const TIMEOUT_CHECK: usize = 64;

/// What a run recorded and how it ended.
#[derive(Debug)]
pub struct RunResult {
    /// The communication points recorded.
    pub time: Vec<f64>,
    /// One column per recorded name, as long as `time`.
    pub columns: Vec<Vec<f64>>,
    /// How the run ended.
    pub outcome: Outcome,
    /// The communication steps completed.
    pub steps: usize,
    /// Per member, the time spent inside its FMI calls but the exchange's set calls (not
    /// timed: a clock read costs as much as one of them); zero unless
    /// [`System::set_timing`].
    pub fmu_time: Vec<Duration>,
    /// Every log line of the run, in order.
    pub log: Vec<LogLine>,
}

/// The phase a run is in, for the outcome of a failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiate,
    Setup,
    Initialization,
    Step,
}

impl Phase {
    fn name(self) -> &'static str {
        match self {
            Self::Instantiate => "instantiate",
            Self::Setup => "setup",
            Self::Initialization => "initialization",
            Self::Step => "step",
        }
    }
}

/// Why a run stopped early.
enum Stop {
    Call { member: usize, error: CallError },
    Check(Box<Outcome>),
    Instantiate { member: usize, message: String },
    Usage(Box<EngineError>),
}

/// One FMU of a system. Field order matters: the instance is freed before the FMU's
/// folder is removed.
struct Member {
    name: String,
    slave: Option<Slave>,
    logging_on: bool,
    elapsed: Duration,
    instantiations: usize,
    resets: usize,
    fmu: Fmu,
}

/// FMUs wired by name.
pub struct System {
    members: Vec<Member>,
    wiring: Wiring,
    coupling: Coupling,
    sink: Arc<LogSink>,
    active: Option<Active>,
    timing: bool,
}

/// A system between `init` and the end of its run.
struct Active {
    plan: Plan,
    t: f64,
    k: usize,
    clock: Clock,
    phase: Phase,
    failed: Option<Status>,
}

/// The communication points of a run, t_k = t_b + (k − k_b)·h: a whole number of steps
/// from the last change of the step size, never a sum of steps (so that a step-by-step
/// run passes the FMUs the very times a whole run does).
#[derive(Clone, Copy, Debug)]
struct Clock {
    t: f64,
    k: usize,
    h: Option<f64>,
}

impl Clock {
    /// The point after k, stepping by h.
    fn next(&mut self, t: f64, k: usize, h: f64) -> f64 {
        if self.h != Some(h) {
            *self = Self { t, k, h: Some(h) };
        }
        self.t + (k + 1 - self.k) as f64 * h
    }
}

impl System {
    /// The members (name, FMU), wired by equal names; Gauss–Seidel from the first member.
    pub fn new(members: Vec<(String, Fmu)>) -> Result<Self, EngineError> {
        if members.is_empty() {
            return Err(usage("a system needs at least one FMU"));
        }
        for (i, (a, _)) in members.iter().enumerate() {
            if members[..i].iter().any(|(b, _)| b == a) {
                return Err(usage(format!("two members are named {a:?}")));
            }
        }
        let names: Vec<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
        let descriptions: Vec<_> = members.iter().map(|(_, f)| f.description()).collect();
        let wiring = Wiring::by_name(&names, &descriptions);
        let members = members
            .into_iter()
            .map(|(name, fmu)| Member {
                name,
                slave: None,
                logging_on: false,
                elapsed: Duration::ZERO,
                instantiations: 0,
                resets: 0,
                fmu,
            })
            .collect();
        Ok(Self {
            members,
            wiring,
            coupling: Coupling::GaussSeidel { first: 0 },
            sink: Arc::default(),
            active: None,
            timing: false,
        })
    }

    /// Sets the coupling of the next runs.
    pub fn set_coupling(&mut self, coupling: Coupling) -> Result<(), EngineError> {
        if let Coupling::GaussSeidel { first } = coupling
            && first >= self.members.len()
        {
            return Err(usage(format!("no member {first} to go first")));
        }
        self.coupling = coupling;
        Ok(())
    }

    /// Whether runs measure the time spent inside each member's calls
    /// ([`RunResult::fmu_time`]; off by default: a clock read costs about as much as a
    /// cheap FMI call).
    pub fn set_timing(&mut self, on: bool) {
        self.timing = on;
    }

    /// The wiring.
    pub fn wiring(&self) -> &Wiring {
        &self.wiring
    }

    /// The members' names, in order.
    pub fn member_names(&self) -> Vec<&str> {
        self.members.iter().map(|m| m.name.as_str()).collect()
    }

    /// The index of the member called `name`.
    pub fn member(&self, name: &str) -> Result<usize, EngineError> {
        self.members
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| unknown(format!("no member {name:?}")))
    }

    /// The FMU of member `m`.
    pub fn fmu(&self, m: usize) -> &Fmu {
        &self.members[m].fmu
    }

    /// (instantiations, resets) of member `m` so far.
    pub fn lifecycle_counts(&self, m: usize) -> (usize, usize) {
        (self.members[m].instantiations, self.members[m].resets)
    }

    /// (member, variable index) for a name: `member.variable` explicitly, else the
    /// first member that outputs it, else the first that has it.
    pub fn resolve(&self, name: &str) -> Result<(usize, usize), EngineError> {
        if let Some((member, var)) = name.split_once('.')
            && let Ok(m) = self.member(member)
        {
            let v = self
                .variable_index(m, var)
                .ok_or_else(|| unknown(format!("{member} has no variable {var:?}")))?;
            return Ok((m, v));
        }
        let find = |output: bool| {
            self.members.iter().enumerate().find_map(|(m, member)| {
                member
                    .fmu
                    .description()
                    .variables
                    .iter()
                    .position(|v| v.name == name && (!output || v.causality == Causality::Output))
                    .map(|v| (m, v))
            })
        };
        find(true)
            .or_else(|| find(false))
            .ok_or_else(|| unknown(format!("no member has a variable {name:?}")))
    }

    fn variable_index(&self, m: usize, name: &str) -> Option<usize> {
        let variables = &self.members[m].fmu.description().variables;
        variables.iter().position(|v| v.name == name)
    }

    fn variable(&self, m: usize, v: usize) -> &Variable {
        &self.members[m].fmu.description().variables[v]
    }

    /// A whole run: init, the steps to the stop time, recorded; a failure is the
    /// outcome, not an error (an error is a request that cannot be carried out).
    pub fn run(&mut self, mut spec: RunSpec) -> Result<RunResult, EngineError> {
        let stop_time = spec
            .experiment
            .stop_time
            .ok_or_else(|| usage("a run needs a stop time"))?;
        let n = steps_between(spec.experiment.start_time, stop_time, spec.step)?;
        let decimate = spec.decimate.max(1);
        let rows = n / decimate + 1 + usize::from(n % decimate != 0);
        let record: Vec<(usize, usize)> = spec
            .record
            .iter()
            .map(|r| self.resolve(r))
            .collect::<Result<_, _>>()?;
        let mut time = Vec::with_capacity(rows);
        // One allocation per column (`vec![v; n]` clones, and a clone does not keep the
        // capacity: the columns would grow while recording).
        let mut columns: Vec<Vec<f64>> = (0..record.len())
            .map(|_| Vec::with_capacity(rows))
            .collect();
        let signals = std::mem::take(&mut spec.signals);
        let deadline = spec.timeout.map(|limit| (Instant::now() + limit, limit));
        let started = self.start(&spec, signals, &record);
        let mut stop = started.err();
        if stop.is_none() {
            let h = spec.step;
            for k in 0..=n {
                let t = spec.experiment.start_time + k as f64 * h;
                if let Some((at, limit)) = deadline
                    && k % TIMEOUT_CHECK == 0
                    && Instant::now() > at
                {
                    stop = Some(Stop::Check(Box::new(Outcome::timed_out(t, limit))));
                    break;
                }
                let done = self.point(k, t, true).and_then(|()| {
                    if k % decimate == 0 || k == n {
                        time.push(t);
                        self.store(&mut columns)?;
                    }
                    if k < n { self.do_step(t, h) } else { Ok(()) }
                });
                if let Err(s) = done {
                    stop = Some(s);
                    break;
                }
            }
        }
        let steps = self
            .active
            .as_ref()
            .map_or(0, |a| if a.phase == Phase::Step { a.k } else { 0 });
        if let Some(Stop::Usage(e)) = stop {
            self.finish(None, spec.experiment.start_time, false);
            return Err(*e);
        }
        let outcome = self.finish(stop, spec.experiment.start_time, spec.keep);
        Ok(RunResult {
            time,
            columns,
            outcome,
            steps,
            fmu_time: self.members.iter().map(|m| m.elapsed).collect(),
            log: self.take_run_log(),
        })
    }

    /// Instantiates (or resets), sets up, sets the start values and initialises, ready
    /// for [`System::step`] at `experiment.start_time`. The signals are evaluated at every
    /// point; `record` and `bounds` of the spec are ignored here (read with
    /// [`System::get`]).
    pub fn init(&mut self, mut spec: RunSpec) -> Result<(), EngineError> {
        let signals = std::mem::take(&mut spec.signals);
        self.start(&spec, signals, &[])
            .map_err(|stop| self.error_of(stop, spec.experiment.start_time))
    }

    /// One communication step from the current time: exchange, then every member's
    /// `fmi2DoStep(t, h)`.
    pub fn step(&mut self, h: f64) -> Result<(), EngineError> {
        let (k, t) = self.position()?;
        self.point(k, t, true)
            .and_then(|()| self.do_step(t, h))
            .map_err(|stop| self.error_of(stop, t))
    }

    /// The exchange at the current point only (as at the start of [`System::step`]).
    pub fn exchange(&mut self) -> Result<(), EngineError> {
        let (k, t) = self.position()?;
        self.point(k, t, true)
            .map_err(|stop| self.error_of(stop, t))
    }

    /// Every member's `fmi2DoStep(t, h)` from the current time, without an exchange.
    pub fn do_steps(&mut self, h: f64) -> Result<(), EngineError> {
        let (_, t) = self.position()?;
        self.do_step(t, h).map_err(|stop| self.error_of(stop, t))
    }

    /// The current communication point.
    pub fn time(&self) -> Option<f64> {
        self.active.as_ref().map(|a| a.t)
    }

    fn position(&self) -> Result<(usize, f64), EngineError> {
        match &self.active {
            Some(a) if a.failed.is_none() => Ok((a.k, a.t)),
            Some(_) => Err(usage("the system failed; init it again")),
            None => Err(usage("the system is not initialised (call init)")),
        }
    }

    /// The value of a variable by name (see [`System::resolve`]).
    pub fn get(&mut self, name: &str) -> Result<Value, EngineError> {
        let (m, v) = self.resolve(name)?;
        let var = self.variable(m, v).clone();
        self.on_member(m, |slave| value::get(slave, &var))
    }

    /// Sets a variable by name, typed from its declaration.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<(), EngineError> {
        let (m, v) = self.resolve(name)?;
        let var = self.variable(m, v);
        let (vr, typed) = (var.vr, value::typed(&self.members[m].name, var, value)?);
        self.on_member(m, |slave| value::put(slave, vr, &typed))
    }

    /// `f` on member `m`'s instance; a failed call is an error that carries its log.
    fn on_member<T>(
        &mut self,
        m: usize,
        f: impl FnOnce(&mut Slave) -> Result<T, CallError>,
    ) -> Result<T, EngineError> {
        let member = &mut self.members[m];
        let slave = member
            .slave
            .as_mut()
            .ok_or_else(|| usage(format!("{} is not instantiated", member.name)))?;
        f(slave).map_err(|e| call_error(&self.sink, member, e))
    }

    /// The FMU state of every member (`fmi2GetFMUstate`), with the system's time.
    pub fn save_state(&mut self) -> Result<SavedState, EngineError> {
        let (k, t) = self.position()?;
        let ids = (0..self.members.len())
            .map(|m| self.on_member(m, Slave::get_state))
            .collect::<Result<_, _>>()?;
        let clock = self.active.as_ref().expect("active").clock;
        Ok(SavedState { ids, k, t, clock })
    }

    /// Restores what [`System::save_state`] saved (`fmi2SetFMUstate`).
    pub fn restore_state(&mut self, state: &SavedState) -> Result<(), EngineError> {
        self.position()?;
        for (m, &id) in state.ids.iter().enumerate() {
            self.on_member(m, |slave| slave.set_state(id))?;
        }
        if let Some(a) = &mut self.active {
            (a.k, a.t, a.clock) = (state.k, state.t, state.clock);
        }
        Ok(())
    }

    /// Frees what [`System::save_state`] saved (`fmi2FreeFMUstate`).
    pub fn free_state(&mut self, state: SavedState) -> Result<(), EngineError> {
        for (m, &id) in state.ids.iter().enumerate() {
            if self.members[m].slave.is_some() {
                self.on_member(m, |slave| slave.free_state(id))?;
            }
        }
        Ok(())
    }

    /// Ends the step-by-step use: terminates and frees every instance.
    pub fn terminate(&mut self) {
        self.active = None;
        for member in &mut self.members {
            if let Some(mut slave) = member.slave.take() {
                let _ = slave.terminate();
            }
        }
        self.sink.take();
    }

    /// The log lines since the last call (of a run, or of the step-by-step use).
    pub fn take_run_log(&mut self) -> Vec<LogLine> {
        self.sink.take()
    }

    fn start(
        &mut self,
        spec: &RunSpec,
        signals: Vec<(usize, Vec<String>, Signal)>,
        record: &[(usize, usize)],
    ) -> Result<(), Stop> {
        self.sink.take();
        for m in &mut self.members {
            m.elapsed = Duration::ZERO;
        }
        let plan = self
            .plan(signals, record, &spec.bounds)
            .map_err(|e| Stop::Usage(Box::new(e)))?;
        let t0 = spec.experiment.start_time;
        self.active = Some(Active {
            plan,
            t: t0,
            k: 0,
            clock: Clock {
                t: t0,
                k: 0,
                h: None,
            },
            phase: Phase::Instantiate,
            failed: None,
        });
        for m in 0..self.members.len() {
            self.acquire(m, spec.logging_on)?;
        }
        self.set_phase(Phase::Setup);
        let e = spec.experiment;
        for m in 0..self.members.len() {
            self.call(m, |s| {
                s.setup_experiment(e.tolerance, e.start_time, e.stop_time)
            })?;
        }
        for (m, name, value) in &spec.start_values {
            self.set_start(*m, name, value)?;
        }
        self.set_phase(Phase::Initialization);
        for m in 0..self.members.len() {
            self.call(m, Slave::enter_initialization_mode)?;
        }
        self.initial_exchange(e.start_time)?;
        for m in 0..self.members.len() {
            self.call(m, Slave::exit_initialization_mode)?;
        }
        self.set_phase(Phase::Step);
        Ok(())
    }

    fn plan(
        &self,
        signals: Vec<(usize, Vec<String>, Signal)>,
        record: &[(usize, usize)],
        bounds: &[(String, f64, f64)],
    ) -> Result<Plan, EngineError> {
        let members: Vec<&[Variable]> = self
            .members
            .iter()
            .map(|m| m.fmu.description().variables.as_slice())
            .collect();
        let bounds = bounds
            .iter()
            .map(|(name, low, high)| self.resolve(name).map(|(m, v)| (m, v, *low, *high)))
            .collect::<Result<_, _>>()?;
        Plan::new(&members, &self.wiring, signals, record, bounds)
    }

    fn set_phase(&mut self, phase: Phase) {
        if let Some(a) = &mut self.active {
            a.phase = phase;
        }
    }

    fn set_start(&mut self, m: usize, name: &str, value: &Value) -> Result<(), Stop> {
        let member = &self.members[m];
        let v = self.variable_index(m, name).ok_or_else(|| {
            Stop::Usage(Box::new(unknown(format!(
                "{} has no variable {name:?}",
                member.name
            ))))
        })?;
        let var = self.variable(m, v);
        let typed = value::typed(&member.name, var, value).map_err(|e| Stop::Usage(Box::new(e)))?;
        let vr = var.vr;
        self.call(m, |s| value::put(s, vr, &typed)).map(drop)
    }

    /// The instance of member `m` for a new run: reset, or instantiated anew.
    fn acquire(&mut self, m: usize, logging_on: bool) -> Result<(), Stop> {
        let sink = self.sink.clone();
        let member = &mut self.members[m];
        if member.slave.is_some() && member.logging_on != logging_on {
            member.slave = None;
        }
        if let Some(slave) = member.slave.as_mut() {
            let reset = timed(self.timing, &mut member.elapsed, || slave.reset());
            if reset.is_ok() {
                member.resets += 1;
                return Ok(());
            }
            member.slave = None;
        }
        let member = &mut self.members[m];
        let (fmu, name) = (&member.fmu, &member.name);
        let slave = timed(self.timing, &mut member.elapsed, || {
            fmu.instantiate_into(name, logging_on, sink)
        })
        .map_err(|e| Stop::Instantiate {
            member: m,
            message: e.to_string(),
        })?;
        member.slave = Some(slave);
        member.logging_on = logging_on;
        member.instantiations += 1;
        Ok(())
    }

    /// Member `m`'s FMI call, timed if timing is on; a warning is not a failure.
    fn call<T>(
        &mut self,
        m: usize,
        f: impl FnOnce(&mut Slave) -> Result<T, CallError>,
    ) -> Result<Option<T>, Stop> {
        let on = self.timing;
        let member = &mut self.members[m];
        let slave = member.slave.as_mut().ok_or_else(|| Stop::Instantiate {
            member: m,
            message: format!("{} is not instantiated", member.name),
        })?;
        tolerated(m, timed(on, &mut member.elapsed, || f(slave)))
    }

    /// Member `m`'s FMI call, never timed (the exchange's set calls and the other-typed
    /// wires: a clock read costs as much as one of them).
    fn quick<T>(
        &mut self,
        m: usize,
        f: impl FnOnce(&mut Slave) -> Result<T, CallError>,
    ) -> Result<Option<T>, Stop> {
        let on = std::mem::replace(&mut self.timing, false);
        let r = self.call(m, f);
        self.timing = on;
        r
    }

    fn initial_exchange(&mut self, t: f64) -> Result<(), Stop> {
        match self.coupling {
            Coupling::GaussSeidel { .. } => self.point(0, t, false),
            Coupling::Jacobi { connectors } => {
                if connectors == Connectors::Zero {
                    for w in self.wiring.wires.clone() {
                        let var = self.variable(w.to, w.input);
                        let zero = value::typed("", var, &value::zero(&var.kind))
                            .map_err(|e| Stop::Usage(Box::new(e)))?;
                        let vr = var.vr;
                        self.call(w.to, |s| value::put(s, vr, &zero))?;
                    }
                }
                for m in 0..self.members.len() {
                    self.feed(m, t)?;
                }
                Ok(())
            }
        }
    }

    /// The exchange at point k (time t); `check`: refuse non-finite values and bounds.
    fn point(&mut self, k: usize, t: f64, check: bool) -> Result<(), Stop> {
        if let Some(a) = &mut self.active {
            (a.k, a.t) = (k, t);
        }
        match self.coupling {
            Coupling::GaussSeidel { first } => {
                let n = self.members.len();
                for m in std::iter::once(first).chain((0..n).filter(|&m| m != first)) {
                    self.feed(m, t)?;
                    self.read(m, t, check)?;
                    self.send(m)?;
                }
            }
            Coupling::Jacobi { connectors } => {
                for m in 0..self.members.len() {
                    self.read(m, t, check)?;
                }
                if k > 0 || connectors == Connectors::Outputs {
                    for m in 0..self.members.len() {
                        self.send(m)?;
                    }
                }
                for m in 0..self.members.len() {
                    self.feed(m, t)?;
                }
            }
        }
        if check { self.check_bounds(t) } else { Ok(()) }
    }

    fn active(&mut self) -> &mut Active {
        self.active.as_mut().expect("a run is active")
    }

    fn feed(&mut self, m: usize, t: f64) -> Result<(), Stop> {
        let plan = &mut self.active.as_mut().expect("a run is active").plan;
        if plan.feeds.is_empty() {
            return Ok(());
        }
        for f in plan.feeds.iter_mut().filter(|f| f.member == m) {
            if let Err(message) = f.signal.eval(t, &mut f.values) {
                return Err(Stop::Check(Box::new(Outcome::of_check(
                    Status::Error,
                    t,
                    &self.members[m].name,
                    "signal",
                    format!("a signal failed: {message}"),
                ))));
            }
            let slave = self.members[m].slave.as_mut().expect("instantiated");
            tolerated(m, slave.set_real(&f.vrs, &f.values))?;
        }
        Ok(())
    }

    fn read(&mut self, m: usize, t: f64, check: bool) -> Result<(), Stop> {
        let plan = &mut self.active.as_mut().expect("a run is active").plan;
        let (vrs, values) = (&plan.read_vrs[m], &mut plan.read_values[m]);
        if !vrs.is_empty() {
            // Timed: a controller computes its outputs here (direct feedthrough).
            let member = &mut self.members[m];
            let slave = member.slave.as_mut().expect("instantiated");
            tolerated(
                m,
                timed(self.timing, &mut member.elapsed, || {
                    slave.get_real(vrs, values)
                }),
            )?;
        }
        // x · 0 is NaN exactly for a NaN or an infinity: one branch for the whole buffer.
        let all_finite = values.iter().fold(0.0, |acc, x| acc + x * 0.0) == 0.0;
        if check
            && !all_finite
            && let Some(i) = values.iter().position(|x| !x.is_finite())
        {
            let bad: Vec<&str> = values
                .iter()
                .zip(&plan.read_names[m])
                .filter(|(x, _)| !x.is_finite())
                .map(|(_, n)| n.as_str())
                .collect();
            let member = &self.members[m].name;
            return Err(Stop::Check(Box::new(Outcome::of_check(
                Status::NonFinite,
                t,
                member,
                &plan.read_names[m][i],
                format!("non-finite {} from {member}", bad.join(", ")),
            ))));
        }
        Ok(())
    }

    fn send(&mut self, m: usize) -> Result<(), Stop> {
        let plan = &mut self.active.as_mut().expect("a run is active").plan;
        let read = &plan.read_values[m];
        for l in plan.links.iter_mut().filter(|l| l.from == m) {
            let values = match &l.run {
                Some(run) => &read[run.clone()],
                None => {
                    for (v, &p) in l.values.iter_mut().zip(&l.positions) {
                        *v = read[p];
                    }
                    &l.values
                }
            };
            let slave = self.members[l.to].slave.as_mut().expect("instantiated");
            tolerated(l.to, slave.set_real(&l.vrs, values))?;
        }
        if plan.others.is_empty() {
            return Ok(());
        }
        let others: Vec<_> = plan
            .others
            .iter()
            .filter(|w| w.from == m)
            .map(|w| (w.output, w.to, w.input))
            .collect();
        for (output, to, input) in others {
            let (out, inp) = (
                self.variable(m, output).clone(),
                self.variable(to, input).clone(),
            );
            let Some(v) = self.quick(m, |s| value::get(s, &out))? else {
                continue;
            };
            let typed = value::typed(&self.members[to].name, &inp, &v)
                .map_err(|e| Stop::Usage(Box::new(e)))?;
            self.quick(to, |s| value::put(s, inp.vr, &typed))?;
        }
        Ok(())
    }

    fn value_of(&mut self, source: Source) -> Result<f64, Stop> {
        match source {
            Source::Read { member, position } => {
                Ok(self.active().plan.read_values[member][position])
            }
            Source::Own { member, variable } => {
                let var = self.variable(member, variable).clone();
                let v = self.call(member, |s| value::get(s, &var))?;
                Ok(v.and_then(|v| v.as_f64()).unwrap_or(f64::NAN))
            }
        }
    }

    fn check_bounds(&mut self, t: f64) -> Result<(), Stop> {
        for i in 0..self.active().plan.bounds.len() {
            let source = self.active().plan.bounds[i].source;
            let x = self.value_of(source)?;
            let b = &self.active().plan.bounds[i];
            if !(b.low <= x && x <= b.high) {
                let message = format!("{} = {x:.6} outside [{}, {}]", b.name, b.low, b.high);
                let (member, name) = (b.member, b.name.clone());
                return Err(Stop::Check(Box::new(Outcome::of_check(
                    Status::Bound,
                    t,
                    &self.members[member].name,
                    &name,
                    message,
                ))));
            }
        }
        Ok(())
    }

    fn store(&mut self, columns: &mut [Vec<f64>]) -> Result<(), Stop> {
        for (i, column) in columns.iter_mut().enumerate() {
            let source = self.active().plan.record[i];
            column.push(self.value_of(source)?);
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), Stop> {
        for m in 0..self.members.len() {
            self.call(m, |s| s.do_step(t, h))?;
        }
        let a = self.active();
        let next = a.clock.next(t, a.k, h);
        (a.k, a.t) = (a.k + 1, next);
        Ok(())
    }

    /// The outcome of a run's end, and what happens to the instances.
    fn finish(&mut self, stop: Option<Stop>, start_time: f64, keep: bool) -> Outcome {
        let phase = self.active.as_ref().map_or(Phase::Instantiate, |a| a.phase);
        let t = self.active.as_ref().map_or(start_time, |a| a.t);
        let outcome = match stop {
            None => Outcome::ok(),
            Some(stop) => self.outcome_of(
                stop,
                if phase == Phase::Step { t } else { start_time },
                phase,
            ),
        };
        let failed = outcome
            .member
            .as_ref()
            .filter(|_| matches!(outcome.status, Status::Error | Status::Fatal))
            .and_then(|name| self.member(name).ok());
        for (m, member) in self.members.iter_mut().enumerate() {
            let this_failed = failed == Some(m);
            if !keep || (this_failed && outcome.status == Status::Fatal) {
                if let Some(mut slave) = member.slave.take()
                    && failed.is_none()
                {
                    let _ = slave.terminate();
                }
            } else if !this_failed
                && phase == Phase::Step
                && let Some(slave) = member.slave.as_mut()
            {
                let _ = slave.terminate();
            }
        }
        self.active = None;
        outcome
    }

    fn outcome_of(&mut self, stop: Stop, t: f64, phase: Phase) -> Outcome {
        let mut outcome = match stop {
            Stop::Check(o) => *o,
            Stop::Usage(e) => usage_outcome(*e),
            Stop::Instantiate { member, message } => Outcome {
                status: Status::Error,
                time: Some(t),
                member: Some(self.members[member].name.clone()),
                function: Some("fmi2Instantiate"),
                variable: None,
                message,
                log: Vec::new(),
            },
            Stop::Call { member, error } => {
                let name = &self.members[member].name;
                let log: Vec<LogLine> = self
                    .sink
                    .peek()
                    .into_iter()
                    .filter(|l| &l.instance == name)
                    .collect();
                let names = self.members[member].fmu.description().variables.iter();
                Outcome::of_call(&error, t, name, log, names.map(|v| v.name.as_str()))
            }
        };
        if let Some(a) = &mut self.active {
            a.failed = Some(outcome.status);
        }
        if phase != Phase::Step {
            outcome.message = format!("during {}: {}", phase.name(), outcome.message);
        }
        outcome
    }

    fn error_of(&mut self, stop: Stop, t: f64) -> EngineError {
        if let Stop::Usage(e) = stop {
            return *e;
        }
        let phase = self.active.as_ref().map_or(Phase::Instantiate, |a| a.phase);
        EngineError::Failed(Box::new(self.outcome_of(stop, t, phase)))
    }
}

/// The FMU states of a system's members, saved together.
#[derive(Debug)]
pub struct SavedState {
    ids: Vec<StateId>,
    k: usize,
    t: f64,
    clock: Clock,
}

const WARNING: fmi_import::fmi_sys::fmi2::fmi2Status =
    fmi_import::fmi_sys::fmi2::fmi2Status_fmi2Warning;

/// The result of member `m`'s call: `None` for a warning (not a failure; the values a
/// getter wrote are kept), a stop for any other status.
fn tolerated<T>(m: usize, r: Result<T, CallError>) -> Result<Option<T>, Stop> {
    match r {
        Ok(x) => Ok(Some(x)),
        Err(CallError::Status { status, .. }) if status == WARNING => Ok(None),
        Err(error) => Err(Stop::Call { member: m, error }),
    }
}

/// `f()`, its time added to `elapsed` if `on`.
fn timed<T>(on: bool, elapsed: &mut Duration, f: impl FnOnce() -> T) -> T {
    if !on {
        return f();
    }
    let t0 = Instant::now();
    let r = f();
    *elapsed += t0.elapsed();
    r
}

fn call_error(sink: &LogSink, member: &Member, source: CallError) -> EngineError {
    EngineError::Call {
        member: member.name.clone(),
        source,
        log: sink
            .peek()
            .into_iter()
            .filter(|l| l.instance == member.name)
            .map(|l| l.message)
            .collect(),
    }
}

fn usage_outcome(e: EngineError) -> Outcome {
    Outcome {
        status: Status::Error,
        time: None,
        member: None,
        function: None,
        variable: None,
        message: e.to_string(),
        log: Vec::new(),
    }
}

/// The number of steps h from `start` to `stop`, which must be a whole number.
pub fn steps_between(start: f64, stop: f64, h: f64) -> Result<usize, EngineError> {
    if !(h > 0.0 && h.is_finite() && start.is_finite() && stop.is_finite()) {
        return Err(usage(format!(
            "the step {h} must be positive and the times finite"
        )));
    }
    let n = ((stop - start) / h).round();
    let tolerance = 1e-9 * stop.abs().max(1.0);
    if n < 1.0 || (start + n * h - stop).abs() > tolerance {
        return Err(usage(format!(
            "(stop_time - start_time) = {} is not a multiple of step = {h}",
            stop - start
        )));
    }
    Ok(n as usize)
}
