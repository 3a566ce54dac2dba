//! The one safe trait a model crate implements; [`crate::export_fmu!`] turns it into the
//! complete FMI 2.0 C ABI.
//!
//! The generic layer does everything that is the same for every FMU: the state machine,
//! NULL and value-reference checks against the variable table (unknown references,
//! wrong base type, setting an output / calculatedParameter / fixed parameter after
//! initialisation), logging, `catch_unwind`, FMU-state snapshots and their serialised
//! form. A hook is only called with a value reference that exists in the table with the
//! right base type, and only in a state where the standard allows it.

use model_description::ModelInfo;

pub use crate::error::{ErrorStatus, ModelError, ModelResult};
use crate::logging::{Category, Logger, Status};
use crate::serial::{Reader, Writer};
use crate::state_machine::Call;
use crate::table::Table;

/// Parameters of `fmi2SetupExperiment`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Experiment {
    /// `tolerance` when `toleranceDefined`.
    pub tolerance: Option<f64>,
    /// `startTime`.
    pub start_time: f64,
    /// `stopTime` when `stopTimeDefined`.
    pub stop_time: Option<f64>,
}

impl Experiment {
    /// No tolerance, start at 0, no stop time (the experiment before any is set up).
    pub const NONE: Self = Self {
        tolerance: None,
        start_time: 0.0,
        stop_time: None,
    };
}

/// What the layer owns and hands to the model's hooks and computed variables: the
/// instance's time, its experiment and its logger. A model keeps no copy of them (no
/// clock, no tolerance of its own): the layer saves and restores them with the FMU state.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    time: f64,
    experiment: &'a Experiment,
    logger: Option<(&'a Logger, Call)>,
}

impl<'a> Context<'a> {
    /// The context of an instance during the call `call`.
    #[inline]
    pub(crate) fn new(
        time: f64,
        experiment: &'a Experiment,
        logger: &'a Logger,
        call: Call,
    ) -> Self {
        Self {
            time,
            experiment,
            logger: Some((logger, call)),
        }
    }

    /// A context outside any instance (model-level tests and analyses): this time and
    /// experiment, and a logger that drops every message.
    pub fn detached(time: f64, experiment: &'a Experiment) -> Self {
        Self {
            time,
            experiment,
            logger: None,
        }
    }

    /// The instance's current time: in Co-Simulation the last communication point
    /// reached (a step starts here), in Model Exchange the last `SetTime`; the start time
    /// before the first.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The experiment (`fmi2SetupExperiment` / `fmi3EnterInitializationMode`).
    pub fn experiment(&self) -> &Experiment {
        self.experiment
    }

    /// Logs `message` under `logEvents`, if the importer enabled it (prefixed with the
    /// function being executed, as the layer's own messages).
    pub fn log_event(&self, message: &str) {
        if let Some((logger, call)) = self.logger
            && logger.settings.passes(Status::Ok, Category::Events)
        {
            logger.log(
                Status::Ok,
                Category::Events,
                &format!("{}: {message}", call.name()),
            );
        }
    }
}

impl std::fmt::Debug for Context<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("time", &self.time)
            .field("experiment", &self.experiment)
            .finish_non_exhaustive()
    }
}

/// The interface (CS or ME) an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    /// Co-Simulation.
    CoSimulation,
    /// Model Exchange.
    ModelExchange,
}

/// A model behind an FMU. `Clone` is the FMU-state snapshot (`fmi2GetFMUstate`).
pub trait Model: Clone + Default + Send + 'static {
    /// The variables, declared once (see [`crate::table`]): value references, the
    /// `modelDescription.xml`, `fmi2Get*`/`fmi2Set*` dispatch and the variable part of
    /// the FMU state all follow from it.
    fn table() -> &'static Table<Self>;

    /// The identity and interface (also used by packaging for the XML).
    fn info() -> &'static ModelInfo {
        Self::table().info()
    }

    /// A new instance with every variable at its start value (by default
    /// `Self::default()`). `resource_dir` is the decoded file-system path of the FMU's
    /// `resources/` folder, if any.
    fn instantiate(
        _interface: Interface,
        _resource_dir: Option<&std::path::Path>,
    ) -> ModelResult<Self> {
        Ok(Self::default())
    }

    /// `fmi2Reset`: back to the state right after instantiation (by default
    /// `Self::default()`).
    fn reset(&mut self) {
        *self = Self::default();
    }

    /// `fmi2EnterInitializationMode` / `fmi3EnterInitializationMode` (the experiment is
    /// set: `ctx.experiment()`).
    fn enter_initialization(&mut self, _ctx: &Context) -> ModelResult {
        Ok(())
    }

    /// `fmi*ExitInitializationMode`: validate what the variables' bounds cannot (naming
    /// the variable), compute calculated parameters and initial values.
    fn exit_initialization(&mut self, ctx: &Context) -> ModelResult;

    /// Called after `fmi2Set*` changed variables (e.g. to drop a value computed from
    /// the old ones).
    fn changed(&mut self) {}

    /// Co-Simulation: advance by `h` (> 0 and finite, already checked) from the
    /// communication point `t` the importer gave, inputs held; `t` is within
    /// [`crate::TIME_RTOL`] of the FMU's time `ctx.time()`, and the FMU's time is `t + h`
    /// after the step.
    fn do_step(&mut self, ctx: &Context, t: f64, h: f64) -> ModelResult;

    /// Model Exchange: the independent variable was set (to `ctx.time()`).
    fn set_time(&mut self, _ctx: &Context) -> ModelResult {
        Ok(())
    }
    /// Model Exchange: copy the continuous states into `x` (`x.len()` = `info().n_states`).
    fn get_continuous_states(&mut self, _x: &mut [f64]) -> ModelResult {
        Err(ModelError::error(
            "this model has no Model Exchange interface",
        ))
    }
    /// Model Exchange: set the continuous states (length and finiteness checked by the layer).
    fn set_continuous_states(&mut self, _x: &[f64]) -> ModelResult {
        Err(ModelError::error(
            "this model has no Model Exchange interface",
        ))
    }
    /// Model Exchange: state derivatives at `ctx.time()` into `dx` (`dx.len()` =
    /// `info().n_states`).
    fn get_derivatives(&mut self, _ctx: &Context, _dx: &mut [f64]) -> ModelResult {
        Err(ModelError::error(
            "this model has no Model Exchange interface",
        ))
    }
    /// Model Exchange: event indicators (`z.len()` = `info().n_event_indicators`).
    fn get_event_indicators(&mut self, _ctx: &Context, _z: &mut [f64]) -> ModelResult {
        Ok(())
    }

    /// Exact directional derivative (`fmi2GetDirectionalDerivative`,
    /// `fmi3GetDirectionalDerivative`; the layer builds `fmi3GetAdjointDerivative` from it):
    /// `out[i]` = Σ_j ∂unknowns\[i\]/∂knowns\[j\] · `seed[j]` at the current state and inputs.
    /// `unknowns` and `knowns` are value references of Real variables in the table's
    /// numbering (the layer has checked that they exist, and that `seed` is finite, with
    /// `seed.len()` = `knowns.len()`, `out.len()` = `unknowns.len()`). The model names any
    /// reference it cannot differentiate by or differentiate. Called only when the table's
    /// identity declares `directional_derivatives`, never with `unknowns` or `knowns`
    /// empty, in every state the standard allows the functions in (Initialization Mode
    /// included); for `fmi3GetAdjointDerivative` once per known, with that one known and
    /// the seed 1. A non-finite `out` value is refused by the layer, naming it.
    fn directional_derivative(
        &mut self,
        _ctx: &Context,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> ModelResult {
        Err(ModelError::error(
            "this model provides no directional derivatives",
        ))
    }

    /// Writes the model's state beyond its stored variables (which [`Table::save`]
    /// writes), e.g. an integrator's carried step size, for `fmi2SerializeFMUstate`.
    fn save_internal(&self, _w: &mut Writer) {}

    /// Reads what [`Model::save_internal`] wrote into a model whose variables are
    /// already restored (`ctx`: the restored instance's time and experiment); must
    /// reject (not panic on) anything else.
    fn load_internal(&mut self, _ctx: &Context, _r: &mut Reader) -> ModelResult {
        Ok(())
    }

    /// Append the model's complete state to `out` (for `fmi2SerializeFMUstate`): the
    /// stored variables, then [`Model::save_internal`]. The layer adds the format
    /// header (version, model identity, GUID) and a checksum.
    fn serialize(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new(out);
        Self::table().save(self, &mut w);
        self.save_internal(&mut w);
    }

    /// Rebuild a model from bytes written by [`Model::serialize`] of the same model, in
    /// the restored instance's context; rejects (never panics on) anything else.
    fn deserialize(ctx: &Context, bytes: &[u8]) -> ModelResult<Self> {
        let mut r = Reader::new(bytes);
        let mut m = Self::default();
        Self::table().load(&mut m, &mut r)?;
        m.load_internal(ctx, &mut r)?;
        r.finish()?;
        Ok(m)
    }
}
