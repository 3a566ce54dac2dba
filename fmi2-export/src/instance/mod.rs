//! One FMU instance: the model, the layer's own state (state machine, time, experiment),
//! the logger, and the call wrapper every entry point goes through.
//!
//! Everything here is safe code; [`crate::abi`] turns C pointers into references and
//! slices and calls these methods.

pub(crate) mod cosim;
pub(crate) mod derivatives;
pub(crate) mod fmu_state;
pub(crate) mod lifecycle;
mod model_exchange;
pub(crate) mod values;

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use fmi_sys::fmi2;

pub(crate) use fmu_state::Snapshot;

use crate::access::VariableIndex;
use crate::error::{ErrorStatus, ModelError, ModelResult};
use crate::logging::{Category, Logger, Status};
use crate::model::{Context, Experiment, Interface, Model};
use crate::state_machine::{Call, Function, State, Version};

/// Marks a live [`Instance`] (best-effort detection of foreign or freed pointers).
const INSTANCE_TAG: u64 = u64::from_le_bytes(*b"fmi2inst");

/// The layer's part of an instance's state; restored with the model by `fmi2SetFMUstate`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LayerState {
    /// The interface the instance was created for.
    pub interface: Interface,
    /// The state-machine state.
    pub state: State,
    /// The current time (CS: the last communication point reached).
    pub time: f64,
    /// CS: the simulation was terminated by the model (`fmi2Terminated` status).
    pub terminated: bool,
    /// The last `fmi2SetupExperiment`.
    pub experiment: Experiment,
}

impl LayerState {
    /// Right after instantiation.
    pub fn new(interface: Interface) -> Self {
        Self {
            interface,
            state: State::Instantiated,
            time: 0.0,
            terminated: false,
            experiment: Experiment::default(),
        }
    }
}

/// Why a call failed: the status to return and the message to log.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Fault {
    pub status: Status,
    pub message: String,
}

impl Fault {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

impl From<String> for Fault {
    fn from(message: String) -> Self {
        Self::error(message)
    }
}

impl From<ModelError> for Fault {
    fn from(e: ModelError) -> Self {
        let status = match e.status {
            ErrorStatus::Discard => Status::Discard,
            // A warning that is an error: the hook had no value to return.
            ErrorStatus::Warning | ErrorStatus::Error => Status::Error,
        };
        Self {
            status,
            message: e.message,
        }
    }
}

/// The result of the body of a call.
pub(crate) type Outcome<T = ()> = Result<T, Fault>;

/// An FMU instance, owned by the importer through an `fmi2Component` pointer.
pub(crate) struct Instance<M: Model> {
    tag: u64,
    pub model: M,
    pub layer: LayerState,
    pub logger: Logger,
    /// The table's index, shared by all instances ([`crate::table::Table`]).
    pub vars: &'static VariableIndex,
    /// The FMI version of the functions that created the instance (the only ones it
    /// accepts).
    version: Version,
    /// The function being executed (for messages).
    current: Call,
    /// A warning was logged during the current call.
    warned: bool,
}

impl<M: Model> Instance<M> {
    pub fn new(model: M, interface: Interface, logger: Logger, version: Version) -> Self {
        Self {
            tag: INSTANCE_TAG,
            model,
            layer: LayerState::new(interface),
            logger,
            vars: &M::table().prepared().vars,
            version,
            current: Call::Fmi2(Function::FreeInstance),
            warned: false,
        }
    }

    /// Hand the instance to the importer.
    pub fn into_component(self: Box<Self>) -> fmi2::fmi2Component {
        Box::into_raw(self).cast()
    }

    /// The instance behind `c`, if it is non-NULL and looks like one of ours.
    ///
    /// # Safety
    /// `c` is NULL or was returned by `fmi2Instantiate` of this model and not freed, and
    /// no other call on it runs concurrently (the FMI 2.0 contract).
    pub unsafe fn from_component<'a>(c: fmi2::fmi2Component) -> Option<&'a mut Self> {
        // SAFETY: per the contract, a non-NULL `c` points to a live `Instance<M>`.
        let instance = unsafe { c.cast::<Self>().as_mut()? };
        (instance.tag == INSTANCE_TAG).then_some(instance)
    }

    /// Take back ownership of `c` (for `fmi2FreeInstance`).
    ///
    /// # Safety
    /// As [`Self::from_component`]; `c` is not used afterwards.
    pub unsafe fn from_component_owned(c: fmi2::fmi2Component) -> Option<Box<Self>> {
        // SAFETY: see `from_component`.
        let instance = unsafe { Self::from_component(c)? };
        instance.tag = 0;
        // SAFETY: `c` came from `Box::into_raw` in `into_component`.
        Some(unsafe { Box::from_raw(instance) })
    }

    /// Run the body of `f`: check the call against the state machine, catch panics,
    /// log and map faults to a status, and move to the Error (Fatal) state after an
    /// `fmi2Error` (`fmi2Fatal`).
    pub fn run(&mut self, f: impl Into<Call>, body: impl FnOnce(&mut Self) -> Outcome) -> Status {
        let f = f.into();
        self.current = f;
        self.warned = false;
        let result = catch_unwind(AssertUnwindSafe(|| {
            if f.version() != self.version {
                return Err(Fault::error(format!(
                    "this instance was created by the {:?} interface; it accepts only its \
                        functions",
                    self.version
                )));
            }
            let state = self.layer.state;
            if !f.allowed(self.layer.interface, state) {
                return Err(Fault::error(format!(
                    "illegal call sequence (state {})",
                    f.state_name(state)
                )));
            }
            #[cfg(feature = "fault-injection")]
            self.inject_fault(f);
            body(self)
        }));
        match result {
            Ok(Ok(())) if self.warned => Status::Warning,
            Ok(Ok(())) => Status::Ok,
            Ok(Err(fault)) => self.fail(fault),
            Err(payload) => self.fail(Fault {
                status: Status::Fatal,
                message: panic_message(payload.as_ref()),
            }),
        }
    }

    fn fail(&mut self, fault: Fault) -> Status {
        self.log(fault.status, &fault.message);
        match fault.status {
            Status::Fatal => self.layer.state = State::Fatal,
            Status::Error if self.layer.state != State::Fatal => self.layer.state = State::Error,
            _ => {}
        }
        fault.status
    }

    /// Calls `f` on the model with the context of the current call: the layer's time,
    /// experiment and logger (what every hook and computed variable is given).
    #[inline]
    pub fn with_context<R>(&mut self, f: impl FnOnce(&mut M, &Context) -> R) -> R {
        let ctx = Context::new(
            self.layer.time,
            &self.layer.experiment,
            &self.logger,
            self.current,
        );
        f(&mut self.model, &ctx)
    }

    /// Log `message` for the current call, prefixed with the function name.
    pub fn log(&self, status: Status, message: &str) {
        let category = status.category();
        self.logger.log(
            status,
            category,
            &format!("{}: {message}", self.current.name()),
        );
    }

    /// Log a `logEvents` message (only if enabled).
    pub fn event(&self, message: &str) {
        if self.logger.settings.passes(Status::Ok, Category::Events) {
            self.log(Status::Ok, message);
        }
    }

    /// Log a warning; the call returns `fmi2Warning` unless it fails.
    pub fn warn(&mut self, message: &str) {
        self.warned = true;
        self.log(Status::Warning, message);
    }

    /// The result of a hook without a value: a warning is logged and the call goes on.
    pub fn hook(&mut self, result: ModelResult) -> Outcome {
        match result {
            Err(e) if e.status == ErrorStatus::Warning => {
                self.warn(&e.message);
                Ok(())
            }
            r => r.map_err(Fault::from),
        }
    }

    /// Feature `fault-injection`: panic if the instance name asks for it in `f`.
    #[cfg(feature = "fault-injection")]
    fn inject_fault(&self, f: Call) {
        let name = self.logger.instance_name().to_string_lossy();
        let asked = name.strip_prefix(crate::FAULT_INJECTION_PREFIX);
        if asked.and_then(|rest| rest.split('/').next()) == Some(f.name().as_str()) {
            panic!("fault injected into {}", f.name());
        }
    }

    /// The interface of the instance.
    pub fn interface(&self) -> Interface {
        self.layer.interface
    }
}

/// The text of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    let text = payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(non-string payload)");
    format!("internal error (panic): {text}")
}
