//! The engine's errors: what cannot be opened, wired or asked for. A failure *during* a
//! run is not an error but an [`crate::Outcome`].

use fmi_import::CallError;

/// An error of the engine's API.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A file could not be read or unpacked.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// Not a zip archive, or a damaged one.
    #[error("{path}: {source}")]
    Zip {
        /// The `.fmu` file.
        path: String,
        /// The error.
        source: zip::result::ZipError,
    },
    /// The model description cannot be read or is not FMI 2.0 Co-Simulation.
    #[error("{path}: {source}")]
    Description {
        /// The FMU.
        path: String,
        /// The error.
        source: crate::description::DescriptionError,
    },
    /// The shared object cannot be loaded, or the FMU refused to instantiate.
    #[error("{0}")]
    Load(String),
    /// An FMI call failed outside a run (in the step-by-step API).
    #[error("{member}: {source}{}", log_suffix(.log))]
    Call {
        /// The member whose call failed.
        member: String,
        /// The call and its status.
        source: CallError,
        /// The last messages the FMU logged.
        log: Vec<String>,
    },
    /// A step of the step-by-step API failed: how, as a run's outcome would say.
    #[error("{0}")]
    Failed(Box<crate::Outcome>),
    /// A name that is neither a member nor a variable of one.
    #[error("{0}")]
    Unknown(String),
    /// A request the system cannot carry out (an unknown variable, a wrong type, a call
    /// out of order).
    #[error("{0}")]
    Usage(String),
}

fn log_suffix(log: &[String]) -> String {
    log.last().map_or_else(String::new, |m| format!(": {m}"))
}

/// An [`EngineError::Unknown`] from anything printable.
pub(crate) fn unknown(message: impl Into<String>) -> EngineError {
    EngineError::Unknown(message.into())
}

/// A [`EngineError::Usage`] from anything printable.
pub(crate) fn usage(message: impl Into<String>) -> EngineError {
    EngineError::Usage(message.into())
}
