//! The FMI 2.0 calling-sequence state machines: which function may be called in which
//! state, for Co-Simulation (FMI 2.0.4 section 4.2.4) and Model Exchange (section
//! 3.2.3), transcribed from the standard's tables of allowed calls.
//!
//! The `StepInProgress` and `StepCanceled` states exist in the table but are never
//! entered here: `fmi2DoStep` is synchronous (`canRunAsynchronuously="false"`).

use crate::model::Interface;

/// The state of an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode,
    /// ME: event mode (after initialisation, `fmi2EnterEventMode`).
    EventMode,
    /// ME: continuous-time mode.
    ContinuousTimeMode,
    /// CS: ready for `fmi2DoStep`.
    StepComplete,
    /// CS: asynchronous step running (never entered).
    StepInProgress,
    /// CS: the last `fmi2DoStep` returned `fmi2Discard`.
    StepFailed,
    /// CS: step cancelled by `fmi2CancelStep` (never entered).
    StepCanceled,
    /// After `fmi2Terminate`.
    Terminated,
    /// After a call returned `fmi2Error`.
    Error,
    /// After a call returned `fmi2Fatal`: only `fmi2FreeInstance`.
    Fatal,
}

impl State {
    /// Every state, in declaration (and serialisation) order.
    pub const ALL: [State; 11] = [
        State::Instantiated,
        State::InitializationMode,
        State::EventMode,
        State::ContinuousTimeMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    pub(crate) const fn bit(self) -> u16 {
        1 << self as u8
    }

    /// The state's name in `version` (FMI 3.0 calls Step Complete "Step Mode").
    pub fn name(self, version: Version) -> String {
        match (version, self) {
            (Version::Fmi3, State::StepComplete) => "StepMode".into(),
            (Version::Fmi3, State::StepFailed) => "StepDiscarded".into(),
            (_, state) => format!("{state:?}"),
        }
    }

    /// Whether the state belongs to the state machine of `interface`.
    pub fn belongs_to(self, interface: Interface) -> bool {
        let states = if interface == Interface::CoSimulation {
            CS_STATES
        } else {
            ME_STATES
        };
        states & self.bit() != 0
    }
}

/// Every FMI 2.0 function that takes an instance, for the state machine and messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)] // each variant is the function of the same name, `fmi2` prefixed
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Function {
    /// The C name, e.g. `fmi2DoStep`.
    pub fn name(self) -> String {
        format!("fmi2{self:?}")
    }
}

/// The FMI version of an instance's interface: its functions are those of that version
/// only (an instance of `fmi3InstantiateCoSimulation` refuses `fmi2DoStep`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

/// A function of either version that takes an instance: what the layer checks a call
/// against and names in its messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// An FMI 2.0 function.
    Fmi2(Function),
    /// An FMI 3.0 function.
    Fmi3(crate::fmi3::state_machine::Function),
}

impl Call {
    /// The C name, e.g. `fmi2DoStep` or `fmi3DoStep`.
    pub fn name(self) -> String {
        match self {
            Self::Fmi2(f) => f.name(),
            Self::Fmi3(f) => f.name(),
        }
    }

    /// The version the function belongs to.
    pub fn version(self) -> Version {
        match self {
            Self::Fmi2(_) => Version::Fmi2,
            Self::Fmi3(_) => Version::Fmi3,
        }
    }

    /// Whether the standard of the function's version allows it on an instance of
    /// `interface` in `state`.
    #[inline]
    pub fn allowed(self, interface: Interface, state: State) -> bool {
        match self {
            Self::Fmi2(f) => allowed(interface, state, f),
            Self::Fmi3(f) => crate::fmi3::state_machine::allowed(interface, state, f),
        }
    }

    /// The name of `state` in the function's version (FMI 3.0 calls Step Complete
    /// "Step Mode").
    pub fn state_name(self, state: State) -> String {
        state.name(self.version())
    }
}

impl From<Function> for Call {
    fn from(f: Function) -> Self {
        Self::Fmi2(f)
    }
}

use State::{
    ContinuousTimeMode as Cont, Error as Err, EventMode as Event, InitializationMode as Init,
    Instantiated as Inst, StepCanceled as Canceled, StepComplete as Complete, StepFailed as Failed,
    StepInProgress as InProgress, Terminated as Term,
};

/// The states of each machine (`Fatal` belongs to both but allows nothing).
pub(crate) const CS_STATES: u16 = mask(&[
    Inst,
    Init,
    Complete,
    InProgress,
    Failed,
    Canceled,
    Term,
    Err,
    State::Fatal,
]);
pub(crate) const ME_STATES: u16 = mask(&[Inst, Init, Event, Cont, Term, Err, State::Fatal]);

/// The bit set of `states`.
pub(crate) const fn mask(states: &[State]) -> u16 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= states[i].bit();
        i += 1;
    }
    m
}

/// `(Co-Simulation states, Model Exchange states)` in which `f` may be called: the
/// columns of the standard's tables. `0` = not part of that interface.
const fn allowed_states(f: Function) -> (u16, u16) {
    use Function as F;
    // Rows shared by several functions.
    const ANY_CS: u16 = mask(&[
        Inst, Init, Complete, InProgress, Failed, Canceled, Term, Err,
    ]);
    const ANY_ME: u16 = mask(&[Inst, Init, Event, Cont, Term, Err]);
    const FREE_CS: u16 = mask(&[Inst, Init, Complete, Failed, Canceled, Term, Err]);
    const GET_CS: u16 = mask(&[Init, Complete, Failed, Canceled, Term, Err]);
    const GET_ME: u16 = mask(&[Init, Event, Cont, Term, Err]);
    const STATUS_CS: u16 = mask(&[Complete, InProgress, Failed, Term]);
    match f {
        F::SetDebugLogging => (ANY_CS, ANY_ME),
        F::FreeInstance
        | F::Reset
        | F::GetFMUstate
        | F::SetFMUstate
        | F::FreeFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => (FREE_CS, ANY_ME),
        F::SetupExperiment | F::EnterInitializationMode => (mask(&[Inst]), mask(&[Inst])),
        F::ExitInitializationMode => (mask(&[Init]), mask(&[Init])),
        F::Terminate => (mask(&[Complete, Failed]), mask(&[Event, Cont])),
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString | F::GetDirectionalDerivative => {
            (GET_CS, GET_ME)
        }
        F::SetReal => (
            mask(&[Inst, Init, Complete]),
            mask(&[Inst, Init, Event, Cont]),
        ),
        F::SetInteger | F::SetBoolean | F::SetString => {
            (mask(&[Inst, Init, Complete]), mask(&[Inst, Init, Event]))
        }
        // Model Exchange only.
        F::EnterEventMode | F::SetTime => (0, mask(&[Event, Cont])),
        F::NewDiscreteStates | F::EnterContinuousTimeMode => (0, mask(&[Event])),
        F::CompletedIntegratorStep | F::SetContinuousStates => (0, mask(&[Cont])),
        F::GetEventIndicators | F::GetContinuousStates => (0, GET_ME),
        F::GetDerivatives => (0, mask(&[Event, Cont, Term, Err])),
        F::GetNominalsOfContinuousStates => (0, mask(&[Inst, Event, Cont, Term, Err])),
        // Co-Simulation only.
        F::SetRealInputDerivatives => (mask(&[Inst, Init, Complete]), 0),
        F::GetRealOutputDerivatives => (mask(&[Complete, Failed, Canceled, Term, Err]), 0),
        F::DoStep => (mask(&[Complete]), 0),
        F::CancelStep => (mask(&[InProgress]), 0),
        F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => (STATUS_CS, 0),
    }
}

/// Whether the standard allows calling `f` on an instance of `interface` in `state`.
pub fn allowed(interface: Interface, state: State, f: Function) -> bool {
    let (cs, me) = allowed_states(f);
    let m = if interface == Interface::CoSimulation {
        cs
    } else {
        me
    };
    m & state.bit() != 0
}

#[cfg(test)]
mod tests;
