//! The FMI 2.0 C ABI, written once.
//!
//! A model crate implements the safe [`Model`] trait, declares its variable table once
//! ([`model_description::ModelInfo`]), and invokes [`export_fmu!`]; this crate supplies
//! every `fmi2*` function of the Common, Co-Simulation and Model Exchange interfaces. It
//! is the only crate of the workspace with `unsafe` and `extern "C"`.
//!
//! # An FMU crate
//!
//! `Cargo.toml`:
//!
//! ```toml
//! [lib]
//! crate-type = ["cdylib", "rlib"]
//!
//! [dependencies]
//! fmi2-export.workspace = true
//! model-description.workspace = true
//! ```
//!
//! `src/lib.rs`:
//!
//! ```ignore
//! pub struct MyModel { /* ... */ }
//! impl fmi2_export::Model for MyModel { /* ... */ }
//! fmi2_export::export_fmu!(MyModel);
//! ```
//!
//! `build.rs` (the shared object then exports the `fmi2*` functions and nothing else):
//!
//! ```ignore
//! fn main() {
//!     let arg = std::env::var("DEP_FMI2_EXPORT_CDYLIB_LINK_ARG").unwrap_or_default();
//!     if !arg.is_empty() {
//!         println!("cargo::rustc-cdylib-link-arg={arg}");
//!     }
//! }
//! ```
//!
//! The release profile must keep `panic = "unwind"`: panics are caught at the boundary
//! and reported as `fmi2Fatal`; with `panic = "abort"` they would end the importer's
//! process. `examples/oscillator/` is a complete FMU (ME + CS) to copy from.
//!
//! # What the layer does, so models do not
//!
//! - **State machine** ([`state_machine`]): every call is checked against the standard's
//!   table of allowed calls for the instance's interface; a forbidden one is `fmi2Error`
//!   with the log line `fmi2X: illegal call sequence (state S)`. A call that returns
//!   `fmi2Error` moves the instance to the Error state (then only inspection,
//!   `fmi2Reset`, `fmi2SetFMUstate`, `fmi2FreeInstance`); `fmi2Fatal` (a panic) leaves only
//!   `fmi2FreeInstance`.
//! - **Arguments**: NULL instance → `fmi2Error` (nothing to log to); NULL arrays with a
//!   non-zero length, unknown value references or wrong base types, non-finite Reals,
//!   variables that may not be set in the current state (from the table: causality,
//!   variability, `initial`), enumeration values that are not items, array lengths that
//!   are not `n_states` / `n_event_indicators`, step sizes ≤ 0, communication points that
//!   are not the FMU's time ([`TIME_RTOL`]), steps past `stopTime` → `fmi2Error` and a log
//!   line naming the variable or argument. A hook is only called with valid arguments.
//! - **Instantiation**: the GUID must be [`model_description::guid`] of the table (else
//!   NULL): the binary and `modelDescription.xml` cannot come from different tables. The
//!   table is [`model_description::validate`]d. `fmuResourceLocation` is decoded
//!   ([`uri::resource_path`]). A missing logger means NULL. No globals: any number of
//!   instances, from any thread (one call per instance at a time, as FMI requires).
//! - **Logging** ([`logging`]) through the importer's logger and environment.
//! - **FMU states**: snapshots are clones; serialised states are checksummed and carry
//!   the model identifier, GUID and a format version; models only write their own bytes
//!   with [`serial`].
//!
//! # Exported symbols
//!
//! `fmi-sys` (feature `fmi2`) defines `#[no_mangle] extern "C" fn callback_log` for its
//! own C logging helper, and rustc would export it from every cdylib linking `fmi-sys`.
//! The build script of this crate publishes (as `DEP_FMI2_EXPORT_CDYLIB_LINK_ARG`) the
//! linker argument `-Wl,--version-script=<this crate>/fmi2-exports.map`, a version script
//! that keeps `fmi2*` global and makes `callback_log` local. rust-lld, rustc's default
//! linker on `x86_64-unknown-linux-gnu`, merges it with rustc's own script (an explicit
//! name beats rustc's `global` entry for it), with or without LTO. GNU ld refuses two
//! version scripts; for other linkers the argument is `-Wl,--exclude-libs=ALL`, which
//! works except under LTO. `tests/abi.rs` checks the example's dynamic symbol table.

#![deny(missing_docs)]

pub mod abi;
mod access;
pub mod choice;
pub mod fmi3;
#[doc(hidden)]
pub use fmi3::abi as abi3;
mod error;
mod export;
mod instance;
pub mod logging;
mod model;
pub mod serial;
pub mod state_machine;
pub mod table;
pub mod uri;

pub use fmi_sys;

pub use instance::cosim::TIME_RTOL;

/// Feature `fault-injection` (test builds only): an instance named this prefix followed
/// by an FMI function name and optionally `/` and anything
/// (`fault-injection:panic-in:fmi2DoStep/3`) panics inside every call of that function,
/// in the unwind region where the model's hooks run.
#[cfg(feature = "fault-injection")]
pub const FAULT_INJECTION_PREFIX: &str = "fault-injection:panic-in:";
pub use model::*;
