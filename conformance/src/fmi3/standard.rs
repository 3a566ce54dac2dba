//! The FMI 3.0 calling sequences, transcribed for the tests from the standard (FMI 3.0.2:
//! section 2.3 "State Machine and Semantics" for the common states, 3.2 "State Machine
//! for Model Exchange", 4.2 "State Machine for Co-Simulation", and the "Allowed Function
//! Calls" and "allowed in" text of each function, e.g. 2.2.8 on Clocks), for an FMU with
//! `hasEventMode="false"`, no Clocks, no structural parameters, no intermediate update,
//! `providesPerElementDependencies` / `providesEvaluateDiscreteStates` false,
//! `maxOutputDerivativeOrder="0"`, and `providesDirectionalDerivatives` /
//! `providesAdjointDerivatives` as its description declares them (the rows are the same
//! either way). FMI 3.0 has no table of allowed calls like FMI 2.0's:
//! the tables below are built from the state descriptions, each function row from the
//! states whose "Allowed Function Calls" name it.
//!
//! Deliberately independent of `fmi2_export::fmi3::state_machine`: the conformance tests
//! compare the built FMU against this text, so a mistake in the layer's table shows.
//!
//! Cells: `x` allowed; `r` allowed, restricted to some variables (which ones may be set:
//! the FMU rejects others for an *argument* reason); `d` allowed, the values are for
//! debugging only; `.` not allowed. An allowed function the FMU does not provide (its
//! capability flag is false) still answers `fmi3Error`, but never for the sequence: see
//! `checks::not_provided`.
//!
//! How the text was read where it is not a table:
//! - Super state *FMU State Settable* (2.3.1) contains every state of an instance:
//!   `fmi3SetDebugLogging`, `fmi3Reset`, `fmi3FreeInstance` and the six FMU-state
//!   functions are allowed in all of them.
//! - Super state *Initialized* (2.3.4): `fmi3Terminate` and
//!   `fmi3GetNominalsOfContinuousStates` in Event, Continuous-Time and Step Mode.
//! - *Instantiated* (2.3.2): its table maps "Get variable start values" to
//!   `fmi3Get{VariableType}`, so the Get functions are allowed there (the allowed-calls
//!   list of 3.0.2 omits them; later drafts of the standard add them). Set: variables
//!   with `initial` exact or approx (`r`). `fmi3GetNumberOfContinuousStates` and
//!   `fmi3GetNumberOfEventIndicators` (Model Exchange only) are allowed here and in
//!   Event Mode, nowhere else.
//! - `fmi3GetNumberOfVariableDependencies` / `fmi3GetVariableDependencies` (2.2.9) are
//!   named in no state of 3.0.2; the text ("called before ... after
//!   `fmi3ExitInitializationMode`") restricts them to no state: allowed in all.
//! - `{VariableType}` excludes Clocks here: Clock functions follow the Clock table
//!   (2.2.8.2): `fmi3SetClock` / `fmi3GetClock` in Event Mode; `fmi3GetShift*` and
//!   `fmi3SetShift*` in Initialization Mode; `fmi3GetInterval*` and `fmi3SetInterval*`
//!   in Initialization and Event Mode. Without Event Mode (Co-Simulation with
//!   `hasEventMode="false"`) only Initialization Mode remains.
//! - Continuous-Time Mode (3.2.1) lets `fmi3Set{VariableType}` set only continuous inputs
//!   and states, which are Float32 / Float64: the other Set functions are not allowed.
//! - `fmi3SetTime` is in the allowed calls of Continuous-Time Mode only (not Event Mode,
//!   whose time is fixed on entry: t := (t_R, 0)).
//! - Co-Simulation without Event Mode: `fmi3EnterEventMode` "must not be called" (4.2.1),
//!   so neither Event Mode nor anything only it allows (`fmi3UpdateDiscreteStates`,
//!   `fmi3EvaluateDiscreteStates`, `fmi3EnterStepMode`, Clocks) is ever reachable.
//! - `fmi3EnterConfigurationMode` is allowed in Instantiated, Step Mode (CS) and Event
//!   Mode (ME); "must not be called if the FMU contains no structural parameters" is a
//!   capability (not provided), not a sequence rule. `fmi3ExitConfigurationMode` only in
//!   the configuration modes, which are never entered.
//! - A function of another interface (e.g. `fmi3DoStep` on a Model Exchange instance,
//!   `fmi3ActivateModelPartition` anywhere) is not allowed.
//!
//! States not in the standard, so decided here (and in the FMU):
//! - *Error*: FMI 3.0 has no Error state; after `fmi3Error` "the FMU enters state
//!   Terminated" (2.3.1). The column is Terminated's, with `d` for the values ("should
//!   only be used for debugging purposes", 2.3.8).
//! - *Step Discarded*: after `fmi3DoStep` returned `fmi3Discard` with
//!   `terminateSimulation = fmi3True`. The standard leaves the FMU "in the same state as
//!   before the call" (2.2.4, `fmi3Discard`), Step Mode, and lets an advanced importer
//!   retry; this FMU asked to stop, so here (as FMI 2.0's stepFailed) only what inspects,
//!   saves/restores or ends the run remains: Step Mode without `fmi3DoStep`,
//!   `fmi3Set{VariableType}` and `fmi3EnterConfigurationMode`.
//! - *Fatal*: no call at all (2.2.4, `fmi3Fatal`: "must not call any other function");
//!   `fmi3FreeInstance` has no status; the tests call it last in every state.
//! - `fmi3GetVersion` and `fmi3Instantiate*` take no instance ("start, end" column).

/// A state of the tables (columns).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// "start, end": no instance.
    StartEnd,
    /// "Instantiated".
    Instantiated,
    /// "Initialization Mode".
    InitializationMode,
    /// ME "Event Mode".
    EventMode,
    /// ME "Continuous-Time Mode".
    ContinuousTimeMode,
    /// CS "Step Mode".
    StepMode,
    /// CS Step Mode after `fmi3DoStep` returned `fmi3Discard` with `terminateSimulation`.
    StepDiscarded,
    /// "Terminated".
    Terminated,
    /// Terminated after an `fmi3Error`.
    Error,
    /// After `fmi3Fatal`.
    Fatal,
}

use State::*;

/// Columns of the Co-Simulation table.
const CS_COLUMNS: [State; 8] = [
    StartEnd,
    Instantiated,
    InitializationMode,
    StepMode,
    StepDiscarded,
    Terminated,
    Error,
    Fatal,
];

/// Co-Simulation (section 4.2 and the common states of 2.3), `hasEventMode="false"`.
const CS_TABLE: &str = "
fmi3GetVersion                      x x x x x x x .
fmi3SetDebugLogging                 . x x x x x x .
fmi3InstantiateModelExchange        x . . . . . . .
fmi3InstantiateCoSimulation         x . . . . . . .
fmi3InstantiateScheduledExecution   x . . . . . . .
fmi3FreeInstance                    . x x x x x x .
fmi3EnterInitializationMode         . x . . . . . .
fmi3ExitInitializationMode          . . x . . . . .
fmi3EnterEventMode                  . . . . . . . .
fmi3Terminate                       . . . x x . . .
fmi3Reset                           . x x x x x x .
fmi3GetFloat32                      . x x x x x d .
fmi3GetFloat64                      . x x x x x d .
fmi3GetInt8                         . x x x x x d .
fmi3GetUInt8                        . x x x x x d .
fmi3GetInt16                        . x x x x x d .
fmi3GetUInt16                       . x x x x x d .
fmi3GetInt32                        . x x x x x d .
fmi3GetUInt32                       . x x x x x d .
fmi3GetInt64                        . x x x x x d .
fmi3GetUInt64                       . x x x x x d .
fmi3GetBoolean                      . x x x x x d .
fmi3GetString                       . x x x x x d .
fmi3GetBinary                       . x x x x x d .
fmi3GetClock                        . . . . . . . .
fmi3SetFloat32                      . r r r . . . .
fmi3SetFloat64                      . r r r . . . .
fmi3SetInt8                         . r r r . . . .
fmi3SetUInt8                        . r r r . . . .
fmi3SetInt16                        . r r r . . . .
fmi3SetUInt16                       . r r r . . . .
fmi3SetInt32                        . r r r . . . .
fmi3SetUInt32                       . r r r . . . .
fmi3SetInt64                        . r r r . . . .
fmi3SetUInt64                       . r r r . . . .
fmi3SetBoolean                      . r r r . . . .
fmi3SetString                       . r r r . . . .
fmi3SetBinary                       . r r r . . . .
fmi3SetClock                        . . . . . . . .
fmi3GetNumberOfVariableDependencies . x x x x x x .
fmi3GetVariableDependencies         . x x x x x x .
fmi3GetFMUState                     . x x x x x x .
fmi3SetFMUState                     . x x x x x x .
fmi3FreeFMUState                    . x x x x x x .
fmi3SerializedFMUStateSize          . x x x x x x .
fmi3SerializeFMUState               . x x x x x x .
fmi3DeserializeFMUState             . x x x x x x .
fmi3GetDirectionalDerivative        . . x x x x d .
fmi3GetAdjointDerivative            . . x x x x d .
fmi3EnterConfigurationMode          . x . x . . . .
fmi3ExitConfigurationMode           . . . . . . . .
fmi3GetIntervalDecimal              . . x . . . . .
fmi3GetIntervalFraction             . . x . . . . .
fmi3GetShiftDecimal                 . . x . . . . .
fmi3GetShiftFraction                . . x . . . . .
fmi3SetIntervalDecimal              . . x . . . . .
fmi3SetIntervalFraction             . . x . . . . .
fmi3SetShiftDecimal                 . . x . . . . .
fmi3SetShiftFraction                . . x . . . . .
fmi3EvaluateDiscreteStates          . . . . . . . .
fmi3UpdateDiscreteStates            . . . . . . . .
fmi3EnterContinuousTimeMode         . . . . . . . .
fmi3CompletedIntegratorStep         . . . . . . . .
fmi3SetTime                         . . . . . . . .
fmi3SetContinuousStates             . . . . . . . .
fmi3GetContinuousStateDerivatives   . . . . . . . .
fmi3GetEventIndicators              . . . . . . . .
fmi3GetContinuousStates             . . . . . . . .
fmi3GetNominalsOfContinuousStates   . . . . . . . .
fmi3GetNumberOfEventIndicators      . . . . . . . .
fmi3GetNumberOfContinuousStates     . . . . . . . .
fmi3EnterStepMode                   . . . . . . . .
fmi3GetOutputDerivatives            . . . x x x d .
fmi3DoStep                          . . . x . . . .
fmi3ActivateModelPartition          . . . . . . . .
";

/// Columns of the Model Exchange table.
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

/// Model Exchange (section 3.2 and the common states of 2.3).
const ME_TABLE: &str = "
fmi3GetVersion                      x x x x x x x .
fmi3SetDebugLogging                 . x x x x x x .
fmi3InstantiateModelExchange        x . . . . . . .
fmi3InstantiateCoSimulation         x . . . . . . .
fmi3InstantiateScheduledExecution   x . . . . . . .
fmi3FreeInstance                    . x x x x x x .
fmi3EnterInitializationMode         . x . . . . . .
fmi3ExitInitializationMode          . . x . . . . .
fmi3EnterEventMode                  . . . . x . . .
fmi3Terminate                       . . . x x . . .
fmi3Reset                           . x x x x x x .
fmi3GetFloat32                      . x x x x x d .
fmi3GetFloat64                      . x x x x x d .
fmi3GetInt8                         . x x x x x d .
fmi3GetUInt8                        . x x x x x d .
fmi3GetInt16                        . x x x x x d .
fmi3GetUInt16                       . x x x x x d .
fmi3GetInt32                        . x x x x x d .
fmi3GetUInt32                       . x x x x x d .
fmi3GetInt64                        . x x x x x d .
fmi3GetUInt64                       . x x x x x d .
fmi3GetBoolean                      . x x x x x d .
fmi3GetString                       . x x x x x d .
fmi3GetBinary                       . x x x x x d .
fmi3GetClock                        . . . x . . . .
fmi3SetFloat32                      . r r r r . . .
fmi3SetFloat64                      . r r r r . . .
fmi3SetInt8                         . r r r . . . .
fmi3SetUInt8                        . r r r . . . .
fmi3SetInt16                        . r r r . . . .
fmi3SetUInt16                       . r r r . . . .
fmi3SetInt32                        . r r r . . . .
fmi3SetUInt32                       . r r r . . . .
fmi3SetInt64                        . r r r . . . .
fmi3SetUInt64                       . r r r . . . .
fmi3SetBoolean                      . r r r . . . .
fmi3SetString                       . r r r . . . .
fmi3SetBinary                       . r r r . . . .
fmi3SetClock                        . . . x . . . .
fmi3GetNumberOfVariableDependencies . x x x x x x .
fmi3GetVariableDependencies         . x x x x x x .
fmi3GetFMUState                     . x x x x x x .
fmi3SetFMUState                     . x x x x x x .
fmi3FreeFMUState                    . x x x x x x .
fmi3SerializedFMUStateSize          . x x x x x x .
fmi3SerializeFMUState               . x x x x x x .
fmi3DeserializeFMUState             . x x x x x x .
fmi3GetDirectionalDerivative        . . x x x x d .
fmi3GetAdjointDerivative            . . x x x x d .
fmi3EnterConfigurationMode          . x . x . . . .
fmi3ExitConfigurationMode           . . . . . . . .
fmi3GetIntervalDecimal              . . x x . . . .
fmi3GetIntervalFraction             . . x x . . . .
fmi3GetShiftDecimal                 . . x . . . . .
fmi3GetShiftFraction                . . x . . . . .
fmi3SetIntervalDecimal              . . x x . . . .
fmi3SetIntervalFraction             . . x x . . . .
fmi3SetShiftDecimal                 . . x . . . . .
fmi3SetShiftFraction                . . x . . . . .
fmi3EvaluateDiscreteStates          . . . x . . . .
fmi3UpdateDiscreteStates            . . . x . . . .
fmi3EnterContinuousTimeMode         . . . x . . . .
fmi3CompletedIntegratorStep         . . . . x . . .
fmi3SetTime                         . . . . x . . .
fmi3SetContinuousStates             . . . . x . . .
fmi3GetContinuousStateDerivatives   . . x x x x d .
fmi3GetEventIndicators              . . x x x x d .
fmi3GetContinuousStates             . . x x x x d .
fmi3GetNominalsOfContinuousStates   . . x x x x d .
fmi3GetNumberOfEventIndicators      . x . x . . . .
fmi3GetNumberOfContinuousStates     . x . x . . . .
fmi3EnterStepMode                   . . . . . . . .
fmi3GetOutputDerivatives            . . . . . . . .
fmi3DoStep                          . . . . . . . .
fmi3ActivateModelPartition          . . . . . . . .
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

/// Whether the standard allows `function` in `state` (panics for a function or state
/// the table lacks: the tables must name all 75 functions).
pub fn allowed(me: bool, state: State, function: &str) -> bool {
    match cell(me, state, function) {
        Some(c) => matches!(c, 'x' | 'r' | 'd'),
        None => panic!("no cell for {function} in {state:?} (me = {me})"),
    }
}

/// The functions of one table (for counting).
pub fn functions(me: bool) -> Vec<&'static str> {
    let table = if me { ME_TABLE } else { CS_TABLE };
    table
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect()
}
