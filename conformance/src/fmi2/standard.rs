//! The FMI 2.0 calling-sequence tables, transcribed for the tests from the standard
//! (FMI 2.0.4, section 3.2.3 "State Machine of Calling Sequence" for Model Exchange and
//! section 4.2.4 "State Machine of Calling Sequence from Master to Slave" for
//! Co-Simulation), cross-read against the Modelica Association's Reference-FMUs
//! (`src/fmi2Functions.c`, the `MASK_fmi2*` definitions).
//!
//! Deliberately independent of `fmi2_export::state_machine`: the conformance tests
//! compare the built FMU against this text, so a mistake in the layer's table shows.
//!
//! Cells: `x` allowed; `r` allowed, restricted to some variables by a footnote (which
//! ones may be set or read: the FMU rejects others for an *argument* reason); `d`
//! allowed, but the values are for debugging only; `.` not allowed.
//!
//! Not in the tables, so decided here (and in the FMU):
//! - A function of the other interface (e.g. `fmi2DoStep` on a Model Exchange instance)
//!   is not in that interface's table: treated as not allowed (`fmi2Error`).
//! - `fatal`: the standard allows no call at all. `fmi2FreeInstance` has no status to
//!   return; the FMU frees the instance (otherwise it would leak) and the tests do the
//!   same as the last call in every state.
//! - `fmi2GetTypesPlatform`, `fmi2GetVersion` and `fmi2Instantiate` take no instance:
//!   they work whatever state other instances are in ("start, end" is per instance).

/// A state of the tables (columns).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// "start, end": no instance.
    StartEnd,
    /// "instantiated".
    Instantiated,
    /// "Initialization Mode".
    InitializationMode,
    /// ME "Event Mode".
    EventMode,
    /// ME "Continuous-Time Mode".
    ContinuousTimeMode,
    /// CS "stepComplete".
    StepComplete,
    /// CS "stepInProgress" (asynchronous `fmi2DoStep` only).
    StepInProgress,
    /// CS "stepFailed" (after `fmi2DoStep` returned `fmi2Discard`).
    StepFailed,
    /// CS "stepCanceled" (after `fmi2CancelStep`).
    StepCanceled,
    /// "terminated".
    Terminated,
    /// "error".
    Error,
    /// "fatal".
    Fatal,
}

use State::*;

/// Columns of the Model Exchange table, in the standard's order.
const ME_COLUMNS: [State; 8] = [
    StartEnd,
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
];

/// Model Exchange, section 3.2.3.
const ME_TABLE: &str = "
fmi2GetTypesPlatform              x x x x x x x .
fmi2GetVersion                    x x x x x x x .
fmi2SetDebugLogging               . x x x x x x .
fmi2Instantiate                   x . . . . . . .
fmi2FreeInstance                  . x x x x x x .
fmi2SetupExperiment               . x . . . . . .
fmi2EnterInitializationMode       . x . . . . . .
fmi2ExitInitializationMode        . . x . . . . .
fmi2Terminate                     . . . x x . . .
fmi2Reset                         . x x x x x x .
fmi2GetReal                       . . r x x x d .
fmi2GetInteger                    . . r x x x d .
fmi2GetBoolean                    . . r x x x d .
fmi2GetString                     . . r x x x d .
fmi2SetReal                       . r r r r . . .
fmi2SetInteger                    . r r r . . . .
fmi2SetBoolean                    . r r r . . . .
fmi2SetString                     . r r r . . . .
fmi2GetFMUstate                   . x x x x x d .
fmi2SetFMUstate                   . x x x x x x .
fmi2FreeFMUstate                  . x x x x x x .
fmi2SerializedFMUstateSize        . x x x x x x .
fmi2SerializeFMUstate             . x x x x x x .
fmi2DeSerializeFMUstate           . x x x x x x .
fmi2GetDirectionalDerivative      . . x x x x d .
fmi2EnterEventMode                . . . x x . . .
fmi2NewDiscreteStates             . . . x . . . .
fmi2EnterContinuousTimeMode       . . . x . . . .
fmi2CompletedIntegratorStep       . . . . x . . .
fmi2SetTime                       . . . x x . . .
fmi2SetContinuousStates           . . . . x . . .
fmi2GetEventIndicators            . . x x x x d .
fmi2GetContinuousStates           . . x x x x d .
fmi2GetDerivatives                . . . x x x d .
fmi2GetNominalsOfContinuousStates . x . x x x d .
";

/// Columns of the Co-Simulation table, in the standard's order.
const CS_COLUMNS: [State; 10] = [
    StartEnd,
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
];

/// Co-Simulation, section 4.2.4.
const CS_TABLE: &str = "
fmi2GetTypesPlatform              x x x x x x x x x .
fmi2GetVersion                    x x x x x x x x x .
fmi2SetDebugLogging               . x x x x x x x x .
fmi2Instantiate                   x . . . . . . . . .
fmi2FreeInstance                  . x x x . x x x x .
fmi2SetupExperiment               . x . . . . . . . .
fmi2EnterInitializationMode       . x . . . . . . . .
fmi2ExitInitializationMode        . . x . . . . . . .
fmi2Terminate                     . . . x . x . . . .
fmi2Reset                         . x x x . x x x x .
fmi2GetReal                       . . r x . d d x d .
fmi2GetInteger                    . . r x . d d x d .
fmi2GetBoolean                    . . r x . d d x d .
fmi2GetString                     . . r x . d d x d .
fmi2SetReal                       . r r r . . . . . .
fmi2SetInteger                    . r r r . . . . . .
fmi2SetBoolean                    . r r r . . . . . .
fmi2SetString                     . r r r . . . . . .
fmi2GetFMUstate                   . x x x . x x x d .
fmi2SetFMUstate                   . x x x . x x x x .
fmi2FreeFMUstate                  . x x x . x x x x .
fmi2SerializedFMUstateSize        . x x x . x x x x .
fmi2SerializeFMUstate             . x x x . x x x x .
fmi2DeSerializeFMUstate           . x x x . x x x x .
fmi2GetDirectionalDerivative      . . x x . d d x d .
fmi2SetRealInputDerivatives       . x x x . . . . . .
fmi2GetRealOutputDerivatives      . . . x . d x x d .
fmi2DoStep                        . . . x . . . . . .
fmi2CancelStep                    . . . . x . . . . .
fmi2GetStatus                     . . . x x x . x . .
fmi2GetRealStatus                 . . . x x x . x . .
fmi2GetIntegerStatus              . . . x x x . x . .
fmi2GetBooleanStatus              . . . x x x . x . .
fmi2GetStringStatus               . . . x x x . x . .
";

/// The cell of `function` in `state` for a Model Exchange (`me`) or Co-Simulation
/// instance; `None` if the function or state is not part of that table.
pub fn cell(me: bool, state: State, function: &str) -> Option<char> {
    let (table, columns): (&str, &[State]) = if me {
        (ME_TABLE, &ME_COLUMNS)
    } else {
        (CS_TABLE, &CS_COLUMNS)
    };
    let column = columns.iter().position(|&s| s == state)?;
    let row = table.lines().find_map(|line| {
        let mut words = line.split_whitespace();
        (words.next() == Some(function)).then(|| words.collect::<Vec<_>>())
    })?;
    assert_eq!(row.len(), columns.len(), "table row {function}");
    row[column].chars().next()
}

/// Whether the standard allows `function` in `state`.
pub fn allowed(me: bool, state: State, function: &str) -> bool {
    matches!(cell(me, state, function), Some('x' | 'r' | 'd'))
}

/// The functions of one table (for counting).
pub fn functions(me: bool) -> Vec<&'static str> {
    let table = if me { ME_TABLE } else { CS_TABLE };
    table
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect()
}
