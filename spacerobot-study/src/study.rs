//! The paper's closed-loop scenario (Sec. 5) run on the two FMUs themselves: the plant and
//! the controller loaded in this process by the co-simulation engine (`cosim`), wired by
//! equal names, stepped at a fixed communication step, and scored by `spacerobot_scores`.
//! What the studies measure is therefore what the FMUs do, by construction.
//!
//! - A [`Scenario`] is said in FMU terms: start values of the controller by variable name
//!   (`mode` as an item name, every gain by its name), its nominal model (`nominal_*`),
//!   the plant's start values (parameters, initial state), constant disturbances on
//!   `d0..d2`, the duration, the step and the [`Coupling`].
//! - [`Fmus`] says where the FMUs come from: the built shared objects next to the
//!   executable with the model descriptions of their variable tables (as
//!   `tools/closed-loop` does), or two `.fmu` files.
//! - A [`Loop`] is one engine `System` of the two, kept across runs (the instances are
//!   reset, not re-instantiated): one per worker thread.
//! - [`Metrics`] are the scores of a run: late errors (peaks over t ≥
//!   [`spacerobot_scores::LATE`]), peaks of q_b, σ, δ and τ, and whether it tracks.

use cosim::{Connectors, EngineError, Experiment, Fmu, Outcome, RunResult, RunSpec, Signal};
use cosim::{Description, System, Value};
use model_description::ModelInfo;
use spacerobot_scores as scores;
use std::path::{Path, PathBuf};

/// The plant's member index (and name) in a [`Loop`].
pub const PLANT: usize = 0;
/// The controller's member index (and name) in a [`Loop`].
pub const CONTROLLER: usize = 1;
const NAMES: [&str; 2] = ["plant", "controller"];

/// What every run records, in this order: the columns [`Metrics::of`] reads.
pub const RECORDED: [&str; 13] = [
    "e0", "e1", "e2", "q_b", "sigma1", "sigma2", "delta11", "delta12", "delta21", "delta22",
    "tau0", "tau_m1", "tau_m2",
];

/// How the engine couples the two FMUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coupling {
    /// Gauss–Seidel from the plant (the master of `python/spacerobot/cosim.py`): at t_k the
    /// plant's outputs go to the controller, whose command goes to the plant, then both
    /// step. The controller sees the plant's initial state during initialisation.
    PlantFirst,
    /// Gauss–Seidel from the controller: it answers the plant's outputs of the previous
    /// point (a one-step delay of the measurement).
    ControllerFirst,
    /// Jacobi: both step, then every output is copied to the other's inputs; before the
    /// first copy the connectors hold their start values (the plant's torques 0, the
    /// controller's measured state its start configuration).
    Jacobi,
    /// Jacobi with every connector at 0 before the first copy (FMPy's SSP runner): the
    /// controller is initialised on an all-zero state.
    JacobiZero,
}

impl Coupling {
    /// The command-line names, in the order of the variants.
    pub const NAMES: [&'static str; 4] =
        ["gauss-seidel", "controller-first", "jacobi", "jacobi-zero"];

    /// The coupling called `name` (one of [`Coupling::NAMES`]).
    pub fn parse(name: &str) -> Result<Self, String> {
        let all = [
            Self::PlantFirst,
            Self::ControllerFirst,
            Self::Jacobi,
            Self::JacobiZero,
        ];
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| all[i])
            .ok_or_else(|| format!("unknown coupling {name}: one of {:?}", Self::NAMES))
    }

    /// The engine's coupling of the two members.
    pub fn engine(self) -> cosim::Coupling {
        match self {
            Self::PlantFirst => cosim::Coupling::GaussSeidel { first: PLANT },
            Self::ControllerFirst => cosim::Coupling::GaussSeidel { first: CONTROLLER },
            Self::Jacobi => cosim::Coupling::Jacobi {
                connectors: Connectors::Start,
            },
            Self::JacobiZero => cosim::Coupling::Jacobi {
                connectors: Connectors::Zero,
            },
        }
    }
}

/// One closed-loop experiment, in the FMUs' own terms. Everything not given is the FMUs'
/// start value (the paper's scenario: IFSM at the default gains, the nominal model equal
/// to the plant, the paper's initial state and trajectory).
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Start values of the controller by variable name (`mode` as an item name, e.g.
    /// `Value::String("ISM".into())`; gains and options by their names), set after
    /// [`Scenario::nominal`].
    pub controller: Vec<(String, Value)>,
    /// The controller's nominal model: values of its `nominal_*` parameters.
    pub nominal: Vec<(String, f64)>,
    /// Start values of the plant by variable name (its parameters, its initial state).
    pub plant: Vec<(String, Value)>,
    /// Constant disturbances on the plant's d0, d1, d2 \[N·m\] (fed only if one is not 0).
    pub disturbance: [f64; 3],
    /// Stop time \[s\] (a whole number of steps).
    pub duration: f64,
    /// Communication step (zero-order hold of every exchanged value) \[s\].
    pub step: f64,
    /// How the engine couples the FMUs.
    pub coupling: Coupling,
}

impl Default for Scenario {
    /// Sec. 5 at the FMUs' start values: 10 s at 1 ms, plant first, no disturbance.
    fn default() -> Self {
        Self {
            controller: Vec::new(),
            nominal: Vec::new(),
            plant: Vec::new(),
            disturbance: [0.0; 3],
            duration: 10.0,
            step: 1e-3,
            coupling: Coupling::PlantFirst,
        }
    }
}

impl Scenario {
    /// The scenario with the controller's start value `name` = `value` added.
    pub fn with(mut self, name: &str, value: Value) -> Self {
        self.controller.push((name.to_owned(), value));
        self
    }

    /// The scenario with the law `mode` (an item name: IFSM, IFSM_NV, ISM, ISM_NV).
    pub fn with_mode(self, mode: &str) -> Self {
        self.with("mode", Value::String(mode.to_owned()))
    }

    /// The start values of both members, in the order they are set.
    fn start_values(&self) -> Vec<(usize, String, Value)> {
        let plant = self
            .plant
            .iter()
            .map(|(n, v)| (PLANT, n.clone(), v.clone()));
        let nominal = self
            .nominal
            .iter()
            .map(|(n, v)| (CONTROLLER, n.clone(), Value::Real(*v)));
        let controller = self
            .controller
            .iter()
            .map(|(n, v)| (CONTROLLER, n.clone(), v.clone()));
        plant.chain(nominal).chain(controller).collect()
    }

    /// The engine's run of this scenario, recording `record`.
    fn spec(&self, record: Vec<String>) -> RunSpec {
        let mut signals = Vec::new();
        if self.disturbance.iter().any(|d| *d != 0.0) {
            signals.push((
                PLANT,
                ["d0", "d1", "d2"].map(String::from).to_vec(),
                Signal::Constant(self.disturbance.to_vec()),
            ));
        }
        RunSpec {
            experiment: Experiment {
                start_time: 0.0,
                stop_time: Some(self.duration),
                tolerance: None,
            },
            step: self.step,
            start_values: self.start_values(),
            signals,
            record,
            bounds: Vec::new(),
            decimate: 1,
            logging_on: false,
            keep: true,
            timeout: None,
        }
    }
}

/// Where the two FMUs come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fmus {
    /// The built shared objects `libfmu_plant.so` and `libfmu_controller.so` in this
    /// folder, described by the variable tables linked into this program (the XML the
    /// packaged FMUs ship).
    Built(PathBuf),
    /// Two `.fmu` files (or unpacked FMU folders).
    Files {
        /// The plant FMU.
        plant: PathBuf,
        /// The controller FMU.
        controller: PathBuf,
    },
}

impl Fmus {
    /// The built libraries next to the running executable: `target/<profile>/` for a
    /// binary, its parent for a test or bench in `target/<profile>/deps/`.
    pub fn built() -> Self {
        let exe = std::env::current_exe().unwrap_or_default();
        let dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
        let has = |d: &Path| d.join(library_name("fmu_plant")).exists();
        let dir = match dir.parent() {
            Some(up) if !has(&dir) && dir.ends_with("deps") => up.to_path_buf(),
            _ => dir,
        };
        Self::Built(dir)
    }

    fn member(&self, m: usize) -> Result<(String, Fmu), EngineError> {
        let fmu = match self {
            Self::Built(dir) => {
                let (library, info): (&str, &ModelInfo) = if m == PLANT {
                    ("fmu_plant", fmu_plant::variables::info())
                } else {
                    ("fmu_controller", fmu_controller::variables::info())
                };
                Fmu::from_table(&dir.join(library_name(library)), info)?
            }
            Self::Files { plant, controller } => {
                Fmu::open(if m == PLANT { plant } else { controller })?
            }
        };
        Ok((NAMES[m].to_owned(), fmu))
    }
}

/// This platform's file name of the shared object of crate `name`.
fn library_name(name: &str) -> String {
    use std::env::consts::{DLL_PREFIX, DLL_SUFFIX};
    format!("{DLL_PREFIX}{name}{DLL_SUFFIX}")
}

/// The two FMUs in one engine system, kept across runs.
pub struct Loop {
    system: System,
}

impl Loop {
    /// Loads the two FMUs and wires them by name.
    pub fn new(fmus: &Fmus) -> Result<Self, EngineError> {
        let system = System::new(vec![fmus.member(PLANT)?, fmus.member(CONTROLLER)?])?;
        Ok(Self { system })
    }

    /// The controller's model description.
    pub fn controller(&self) -> &Description {
        self.system.fmu(CONTROLLER).description()
    }

    /// Runs `s`, recording [`RECORDED`] then `extra` (names as [`System::resolve`] takes
    /// them). A failure of an FMU is the result's outcome; an error is a scenario the
    /// engine cannot run (an unknown name, a value of the wrong type).
    pub fn run(&mut self, s: &Scenario, extra: &[&str]) -> Result<RunResult, EngineError> {
        self.system.set_coupling(s.coupling.engine())?;
        let record = RECORDED.iter().chain(extra).map(|n| (*n).to_owned());
        self.system.run(s.spec(record.collect()))
    }

    /// Runs `s` and scores it.
    pub fn metrics(&mut self, s: &Scenario) -> Result<Metrics, EngineError> {
        self.run(s, &[]).map(|r| Metrics::of(&r))
    }
}

/// The scores of a run, over the communication points it reached.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// How it ended.
    pub outcome: Outcome,
    /// max |e_i| over t ≥ [`scores::LATE`] \[rad\] (NaN if the run ended before).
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
    /// The scores of a run of [`Loop::run`] (its first columns are [`RECORDED`]).
    pub fn of(r: &RunResult) -> Self {
        fn peaks<const N: usize>(r: &RunResult, from: usize, after: Option<f64>) -> [f64; N] {
            std::array::from_fn(|i| scores::peak(&r.time, &r.columns[from + i], after))
        }
        Self {
            outcome: r.outcome.clone(),
            late_e: peaks(r, 0, Some(scores::LATE)),
            max_qb: scores::peak(&r.time, &r.columns[3], None),
            max_sigma: peaks(r, 4, None),
            max_delta: peaks(r, 6, None),
            max_tau: peaks(r, 10, None),
        }
    }

    /// The run's outcome class ([`scores::classify`] of its status and late errors).
    pub fn class(&self) -> scores::Class {
        let late = self.late_e.map(|e| (!e.is_nan()).then_some(e));
        scores::classify(self.outcome.status.name(), &late)
    }

    /// The run reached its end and every |e_i| < [`scores::THRESHOLD`] for t ≥
    /// [`scores::LATE`] (its class is [`scores::Class::Tracks`]).
    pub fn tracks(&self) -> bool {
        self.class() == scores::Class::Tracks
    }

    /// max_i of [`Metrics::late_e`] (NaN if one is).
    pub fn late_error(&self) -> f64 {
        let nan = self.late_e.iter().any(|e| e.is_nan());
        let max = self.late_e.iter().copied().fold(0.0, f64::max);
        if nan { f64::NAN } else { max }
    }

    /// The communication point at which the run stopped early, or `None` if it reached
    /// its end.
    pub fn diverged_at(&self) -> Option<f64> {
        if self.outcome.is_ok() {
            None
        } else {
            self.outcome.time
        }
    }

    /// "completed", or the outcome.
    pub fn end(&self) -> String {
        if self.outcome.is_ok() {
            "completed".to_owned()
        } else {
            self.outcome.to_string()
        }
    }
}
