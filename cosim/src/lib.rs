//! A native co-simulation engine for FMI 2.0 Co-Simulation FMUs, ours or anyone's.
//!
//! - [`Fmu::open`] unpacks a `.fmu`, reads its model description ([`description`]) and
//!   loads this platform's binary through the C ABI (`fmi_import`, the one
//!   crate with `unsafe`), with the URI of its resources;
//! - a [`System`] wires the members' outputs to the inputs of the same name
//!   ([`wiring`]), sets start values by name for every type ([`value`]), evaluates
//!   external signals ([`signal`]), couples the members Gauss–Seidel (either member
//!   first) or Jacobi, records chosen variables with decimation, and turns a failure
//!   into an [`Outcome`] ([`outcome`]);
//! - step by step ([`System::init`], [`System::step`], [`System::get`],
//!   [`System::set`], FMU states) or as a whole run ([`System::run`]).
//!
//! Python uses it through the extension `spacerobot._engine` (`python/engine`).
#![forbid(unsafe_code)]

pub mod archive;
pub mod description;
pub mod error;
pub mod outcome;
mod plan;
pub mod sampling;
pub mod signal;
pub mod system;
pub mod value;
pub mod wiring;

pub use archive::Fmu;
pub use description::Description;
pub use error::EngineError;
/// A log line of an FMU (re-exported from the importer).
pub use fmi_import::LogLine;
pub use outcome::{Outcome, Status};
pub use signal::{Interpolation, Signal};
pub use system::{
    Connectors, Coupling, Experiment, RunResult, RunSpec, SavedState, System, TIMEOUT_CHECK,
};
pub use value::Value;
