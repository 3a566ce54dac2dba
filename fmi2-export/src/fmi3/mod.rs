//! The FMI 3.0 C ABI over the same [`Model`](crate::Model) and table as FMI 2.0: the
//! Reference-FMUs' arrangement of one model code behind `fmi2Functions.c` and
//! `fmi3Functions.c`, in Rust.
//!
//! [`export_fmu!`](crate::export_fmu) emits the FMI 3.0 functions beside the FMI 2.0 ones
//! in the same shared object, so the FMI 2.0 and FMI 3.0 FMUs of a model ship the same
//! binaries. The layer's work is the same for both versions (state machine, argument
//! checks, logging, FMU states); what FMI 3.0 changes is here:
//!
//! - [`state_machine`]: FMI 3.0's table of allowed calls;
//! - `values`: value references unique over all variables
//!   ([`model_description::ModelInfo::fmi3_vr`]), `time` as the independent variable,
//!   Enumerations through `fmi3GetInt64` / `fmi3SetInt64`, `nValues`;
//! - [`abi`]: the instantiation functions, `fmi3EnterInitializationMode` (which takes
//!   the experiment), `fmi3DoStep`'s output arguments, and an `fmi3Error` with a message
//!   for each optional capability that the XML declares false (clocks, Event Mode in
//!   Co-Simulation, early return, intermediate update, configuration mode, derivatives).

pub mod abi;
mod export;
pub mod state_machine;
pub(crate) mod values;
