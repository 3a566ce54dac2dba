//! What a model hook reports when it fails: [`ModelError`] (a status and a message) and
//! [`ModelResult`]. Its own module, below [`crate::model`], [`crate::serial`] and
//! [`crate::table`], which all use it (it depends on none of them).

/// An error a model hook reports; the layer logs `message` and returns `status`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// The FMI status to return.
    pub status: ErrorStatus,
    /// What was wrong, naming the variable or parameter.
    pub message: String,
}

/// The non-OK statuses a hook may ask for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorStatus {
    /// `fmi2Warning`: the call succeeded; the message is logged. (From a hook that
    /// returns a value, e.g. `get_real`, a warning leaves no value and is reported as
    /// `fmi2Error`.)
    Warning,
    /// `fmi2Discard`: the step/value was rejected; for `do_step` the simulation is
    /// terminated (`fmi2GetBooleanStatus(fmi2Terminated)` answers true).
    Discard,
    /// `fmi2Error`: the instance enters the Error state (only reset/free/get-status after).
    Error,
}

impl ModelError {
    /// An `fmi2Error` with this message.
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: ErrorStatus::Error,
            message: message.into(),
        }
    }
    /// The `fmi2Error` for a value reference the model does not have as a `base_type`
    /// (the layer checks references against the table, so a model reaches this only if
    /// its table and its dispatch disagree).
    pub fn no_variable(base_type: &str, vr: u32) -> Self {
        Self::error(format!("no {base_type} variable with value reference {vr}"))
    }
    /// The `fmi2Error` for a value reference the model's setter does not accept (the layer
    /// checks settability against the table first, so this too means a disagreement).
    pub fn not_settable(base_type: &str, vr: u32) -> Self {
        Self::error(format!(
            "the {base_type} with value reference {vr} cannot be set"
        ))
    }
    /// An `fmi2Discard` with this message.
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            status: ErrorStatus::Discard,
            message: message.into(),
        }
    }
}

/// Result of a model hook.
pub type ModelResult<T = ()> = Result<T, ModelError>;
