//! Instantiation, experiment setup, initialisation, termination, reset, debug logging.

use std::ffi::CStr;

use super::{Fault, Instance, LayerState, Outcome};
use crate::logging::{Category, Logger, Status};
use crate::model::{Experiment, Interface, Model};
use crate::state_machine::{State, Version};
use crate::uri::resource_path;

/// The arguments of `fmi2Instantiate` / `fmi3Instantiate*` other than the callbacks, as
/// safe values.
#[derive(Clone, Debug)]
pub(crate) struct InstantiateArgs<'a> {
    pub instance_name: Option<&'a CStr>,
    /// The interface asked for, or why the request names none.
    pub interface: Result<Interface, String>,
    /// `fmuGUID` / `instantiationToken`.
    pub guid: Option<&'a CStr>,
    pub resources: Resources<'a>,
    pub visible: bool,
    pub version: Version,
}

/// Where the FMU's `resources/` folder is, as the importer said it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Resources<'a> {
    /// Not given (NULL).
    None,
    /// FMI 2.0's `fmuResourceLocation`, a URI.
    Uri(&'a CStr),
    /// FMI 3.0's `resourcePath`, a file-system path.
    Path(&'a CStr),
}

/// `fmi2Instantiate` / `fmi3Instantiate*`: check the request against the model and
/// create the instance; `None` (after logging why, where possible) if it cannot be
/// created. `logger` is the importer's, already bound to the instance name.
pub(crate) fn instantiate<M: Model>(
    logger: Logger,
    args: InstantiateArgs,
) -> Option<Box<Instance<M>>> {
    let function = match args.version {
        Version::Fmi2 => "fmi2Instantiate",
        Version::Fmi3 => "fmi3Instantiate",
    };
    let log = |status: Status, message: &str| {
        logger.log(status, status.category(), &format!("{function}: {message}"))
    };
    let error = |message: &str| {
        log(Status::Error, message);
        None
    };
    match args.instance_name.map(CStr::to_string_lossy).as_deref() {
        None => return error("instanceName is NULL"),
        Some("") => return error("instanceName is empty"),
        Some(_) => {}
    }
    let info = M::info();
    let prepared = M::table().prepared();
    if let Err(e) = &prepared.valid {
        return error(e);
    }
    let expected = &prepared.guid;
    let given = args.guid.map(CStr::to_string_lossy);
    if given.as_deref() != Some(expected.as_str()) {
        let given = given.as_deref().unwrap_or("NULL");
        let (what, noun) = match args.version {
            Version::Fmi2 => ("fmuGUID", "GUID"),
            Version::Fmi3 => ("instantiationToken", "instantiation token"),
        };
        return error(&format!(
            "{what} {given} does not match the {noun} {expected} of this {} binary \
                (modelDescription.xml from another build?)",
            info.model_identifier
        ));
    }
    let interface = match args.interface {
        Ok(Interface::ModelExchange) if !info.model_exchange => {
            return error("this FMU does not support Model Exchange");
        }
        Ok(interface) => interface,
        Err(e) => return error(&e),
    };
    let resources = match args.resources {
        Resources::None => None,
        Resources::Path(path) => Some(std::path::PathBuf::from(&*path.to_string_lossy())),
        Resources::Uri(uri) => {
            let uri = uri.to_string_lossy();
            let path = resource_path(&uri);
            if path.is_none() {
                log(
                    Status::Warning,
                    &format!(
                        "fmuResourceLocation `{uri}` is not a local file URI; continuing without \
                            resources"
                    ),
                );
            }
            path
        }
    };
    if args.visible && logger.settings.passes(Status::Ok, Category::Events) {
        log(Status::Ok, "visible=true ignored (no user interface)");
    }
    let model = match M::instantiate(interface, resources.as_deref()) {
        Ok(model) => model,
        Err(e) => return error(&format!("model could not be instantiated: {}", e.message)),
    };
    if logger.settings.passes(Status::Ok, Category::Events) {
        let id = info.model_identifier;
        log(
            Status::Ok,
            &format!("instantiated {id} for {interface:?}, resources {resources:?}"),
        );
    }
    Some(Box::new(Instance::new(
        model,
        interface,
        logger,
        args.version,
    )))
}

impl<M: Model> Instance<M> {
    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Outcome {
        self.logger
            .settings
            .set(on, categories)
            .map_err(Fault::error)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, experiment: Experiment) -> Outcome {
        let Experiment {
            tolerance,
            start_time,
            stop_time,
        } = experiment;
        if !start_time.is_finite() {
            return Err(Fault::error(format!(
                "startTime {start_time} is not finite"
            )));
        }
        if let Some(stop) = stop_time.filter(|&s| !(s.is_finite() && s >= start_time)) {
            return Err(Fault::error(format!(
                "stopTime {stop} is not a finite time >= startTime {start_time}"
            )));
        }
        if let Some(tol) = tolerance.filter(|&t| !(t.is_finite() && t > 0.0)) {
            return Err(Fault::error(format!(
                "tolerance {tol} is not a positive number"
            )));
        }
        self.layer.experiment = experiment;
        self.layer.time = start_time;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Outcome {
        let r = self.with_context(|m, ctx| m.enter_initialization(ctx));
        self.hook(r)?;
        self.enter(State::InitializationMode);
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: Step Complete (CS) or Event Mode (ME).
    pub fn exit_initialization(&mut self) -> Outcome {
        let r = self.with_context(|m, ctx| m.exit_initialization(ctx));
        self.hook(r)?;
        self.enter(match self.interface() {
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        });
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Outcome {
        self.enter(State::Terminated);
        Ok(())
    }

    /// `fmi2Reset`: the model's reset hook, and the layer as after instantiation.
    pub fn reset(&mut self) -> Outcome {
        self.model.reset();
        self.layer = LayerState::new(self.interface());
        self.event("reset to Instantiated");
        Ok(())
    }

    /// Move to `state`, logging the transition.
    pub fn enter(&mut self, state: State) {
        self.event(&format!("{:?} -> {state:?}", self.layer.state));
        self.layer.state = state;
    }
}
