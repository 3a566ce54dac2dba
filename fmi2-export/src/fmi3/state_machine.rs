//! The FMI 3.0 calling-sequence state machines for the interfaces this layer provides:
//! Co-Simulation without Event Mode (FMI 3.0.2 section 4.2, `hasEventMode="false"`) and
//! Model Exchange (section 3.2), transcribed from the standard's state diagrams and the
//! "allowed in" clause of each function.
//!
//! The states are the FMI 2.0 ones of [`crate::state_machine::State`]: FMI 3.0's Step
//! Mode is `StepComplete`, and `StepFailed` is Step Mode after `fmi3DoStep` returned
//! `terminateSimulation = fmi3True` (only inspection, FMU states and `fmi3Terminate`
//! remain). Configuration, Reconfiguration, Clock Activation and Intermediate Update
//! Mode are never entered: there are no structural parameters, clocks or intermediate
//! updates, so the functions that lead there answer `fmi3Error`.
//!
//! `fmi_conformance::fmi3::standard` transcribes the same text independently; the
//! conformance matrix of the FMU crates checks this table against it, cell by cell.

use crate::model::Interface;
use crate::state_machine::{State, mask};

/// Every FMI 3.0 function that takes an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)] // each variant is the function of the same name, `fmi3` prefixed
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat32,
    GetFloat64,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetInt32,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetBoolean,
    GetString,
    GetBinary,
    GetClock,
    SetFloat32,
    SetFloat64,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetInt32,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetBoolean,
    SetString,
    SetBinary,
    SetClock,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    ActivateModelPartition,
}

impl Function {
    /// The C name, e.g. `fmi3DoStep`.
    pub fn name(self) -> String {
        format!("fmi3{self:?}")
    }
}

impl From<Function> for crate::state_machine::Call {
    fn from(f: Function) -> Self {
        Self::Fmi3(f)
    }
}

use State::{
    ContinuousTimeMode as Cont, Error as Err, EventMode as Event, InitializationMode as Init,
    Instantiated as Inst, StepComplete as Step, StepFailed as Stopped, Terminated as Term,
};

/// `(Co-Simulation states, Model Exchange states)` in which `f` may be called. `0` = not
/// in that interface (or only in a mode this layer never enters).
const fn allowed_states(f: Function) -> (u16, u16) {
    use Function as F;
    const ANY_CS: u16 = mask(&[Inst, Init, Step, Stopped, Term, Err]);
    const ANY_ME: u16 = mask(&[Inst, Init, Event, Cont, Term, Err]);
    // Partial derivatives and the model equations: from Initialization Mode on.
    const EVAL_CS: u16 = mask(&[Init, Step, Stopped, Term, Err]);
    const EVAL_ME: u16 = mask(&[Init, Event, Cont, Term, Err]);
    const SET_CS: u16 = mask(&[Inst, Init, Step]);
    const SET_ME: u16 = mask(&[Inst, Init, Event]);
    match f {
        F::SetDebugLogging
        | F::FreeInstance
        | F::Reset
        | F::GetFMUState
        | F::SetFMUState
        | F::FreeFMUState
        | F::SerializedFMUStateSize
        | F::SerializeFMUState
        | F::DeserializeFMUState
        | F::GetNumberOfVariableDependencies
        | F::GetVariableDependencies => (ANY_CS, ANY_ME),
        F::EnterInitializationMode => (mask(&[Inst]), mask(&[Inst])),
        F::ExitInitializationMode => (mask(&[Init]), mask(&[Init])),
        // CS enters Event Mode only with hasEventMode="true".
        F::EnterEventMode => (0, mask(&[Cont])),
        F::Terminate => (mask(&[Step, Stopped]), mask(&[Event, Cont])),
        // Instantiated too: "Get variable start values" (the table of section 2.3.2).
        F::GetFloat32
        | F::GetFloat64
        | F::GetInt8
        | F::GetUInt8
        | F::GetInt16
        | F::GetUInt16
        | F::GetInt32
        | F::GetUInt32
        | F::GetInt64
        | F::GetUInt64
        | F::GetBoolean
        | F::GetString
        | F::GetBinary => (ANY_CS, ANY_ME),
        F::GetDirectionalDerivative | F::GetAdjointDerivative => (EVAL_CS, EVAL_ME),
        // Continuous inputs may also be set in Continuous-Time Mode.
        F::SetFloat32 | F::SetFloat64 => (SET_CS, mask(&[Inst, Init, Event, Cont])),
        F::SetInt8
        | F::SetUInt8
        | F::SetInt16
        | F::SetUInt16
        | F::SetInt32
        | F::SetUInt32
        | F::SetInt64
        | F::SetUInt64
        | F::SetBoolean
        | F::SetString
        | F::SetBinary => (SET_CS, SET_ME),
        // Clocks (the table of Clock types, section 2.2.8.2): set and read in Event Mode,
        // their intervals in Initialization and Event Mode, their shifts in
        // Initialization Mode only. Co-Simulation without Event Mode keeps the latter.
        F::GetClock | F::SetClock => (0, mask(&[Event])),
        F::GetIntervalDecimal
        | F::GetIntervalFraction
        | F::SetIntervalDecimal
        | F::SetIntervalFraction => (mask(&[Init]), mask(&[Init, Event])),
        F::GetShiftDecimal | F::GetShiftFraction | F::SetShiftDecimal | F::SetShiftFraction => {
            (mask(&[Init]), mask(&[Init]))
        }
        F::EnterConfigurationMode => (mask(&[Inst, Step]), mask(&[Inst, Event])),
        // Only in Configuration or Reconfiguration Mode, never entered.
        F::ExitConfigurationMode => (0, 0),
        // Event Mode only (section 2.3.5), which CS without hasEventMode never enters.
        F::EvaluateDiscreteStates => (0, mask(&[Event])),
        // Model Exchange.
        F::UpdateDiscreteStates | F::EnterContinuousTimeMode => (0, mask(&[Event])),
        // Event Mode's time is fixed when it is entered: fmi3SetTime is a call of
        // Continuous-Time Mode only (section 3.2.1).
        F::CompletedIntegratorStep | F::SetContinuousStates | F::SetTime => (0, mask(&[Cont])),
        F::GetContinuousStateDerivatives
        | F::GetEventIndicators
        | F::GetContinuousStates
        | F::GetNominalsOfContinuousStates => (0, EVAL_ME),
        // Where a structural parameter may just have changed them (sections 2.3.2, 2.3.5).
        F::GetNumberOfEventIndicators | F::GetNumberOfContinuousStates => (0, mask(&[Inst, Event])),
        // Co-Simulation. Step Mode is entered from Event Mode only with hasEventMode.
        F::EnterStepMode => (0, 0),
        F::GetOutputDerivatives => (mask(&[Step, Stopped, Term, Err]), 0),
        F::DoStep => (mask(&[Step]), 0),
        // Scheduled Execution only.
        F::ActivateModelPartition => (0, 0),
    }
}

/// Whether FMI 3.0 allows calling `f` on an instance of `interface` in `state`.
pub fn allowed(interface: Interface, state: State, f: Function) -> bool {
    let (cs, me) = allowed_states(f);
    let m = match interface {
        Interface::CoSimulation => cs,
        Interface::ModelExchange => me,
    };
    m & state.bit() != 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use Function as F;
    use Interface::{CoSimulation as CS, ModelExchange as ME};

    #[test]
    fn cosimulation_without_event_mode() {
        assert!(allowed(CS, Inst, F::EnterInitializationMode));
        assert!(!allowed(CS, Init, F::EnterInitializationMode));
        assert!(allowed(CS, Step, F::DoStep));
        for s in [Inst, Init, Stopped, Term, Err, State::Fatal] {
            assert!(!allowed(CS, s, F::DoStep), "{s:?}");
        }
        for s in State::ALL {
            assert!(!allowed(CS, s, F::EnterEventMode) && !allowed(CS, s, F::EnterStepMode));
            assert!(!allowed(CS, s, F::UpdateDiscreteStates), "{s:?}");
        }
        assert!(allowed(CS, Stopped, F::Terminate) && allowed(CS, Stopped, F::GetFloat64));
        assert!(!allowed(CS, Stopped, F::SetFloat64));
    }

    #[test]
    fn model_exchange() {
        assert!(allowed(ME, Event, F::UpdateDiscreteStates));
        assert!(!allowed(ME, Cont, F::UpdateDiscreteStates));
        assert!(allowed(ME, Cont, F::EnterEventMode) && !allowed(ME, Event, F::EnterEventMode));
        assert!(allowed(ME, Cont, F::SetFloat64) && !allowed(ME, Cont, F::SetInt64));
        assert!(allowed(ME, Cont, F::SetContinuousStates));
        assert!(!allowed(ME, Event, F::SetContinuousStates));
        assert!(!allowed(ME, Cont, F::DoStep));
    }

    #[test]
    fn fatal_allows_nothing_and_error_allows_inspection() {
        for f in [
            F::Reset,
            F::GetFloat64,
            F::SetFloat64,
            F::GetFMUState,
            F::DoStep,
        ] {
            assert!(!allowed(CS, State::Fatal, f) && !allowed(ME, State::Fatal, f));
        }
        for f in [F::GetFloat64, F::Reset, F::SetFMUState, F::FreeInstance] {
            assert!(allowed(CS, Err, f) && allowed(ME, Err, f), "{f:?}");
        }
        assert!(!allowed(CS, Err, F::DoStep) && !allowed(CS, Err, F::Terminate));
    }
}
