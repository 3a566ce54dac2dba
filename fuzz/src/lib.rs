//! The fuzz harness shared by the targets `plant` and `controller`: decode the input
//! (with `arbitrary`) into a sequence of FMI 2.0 calls with random arguments and run it
//! against one FMU. The FMI 3.0 targets `plant3` and `controller3` are [`fmi3`]'s, built
//! from the same blocks.
//!
//! The calls go to `fmi2_export::abi::<f>::<M>`, the very functions the `#[no_mangle]`
//! `fmi2*` symbols of the FMU forward to (`export_fmu!` emits
//! `extern "C" fn fmi2X(..) { abi::x::<Model>(..) }`). Calling them by path instead of
//! by symbol keeps the two FMU crates, which export the same symbol names, out of each
//! other's way, and gives coverage of the layer and the model code. Each target must
//! reference only its own FMU crate: cargo-fuzz builds with `-Ccodegen-units=1`, so
//! touching anything of the other crate would pull its object, and its `fmi2*`
//! symbols, into the link (duplicate symbols).
//!
//! The harness keeps the FMI contract that is the importer's (live instance pointers
//! or NULL, arrays of the stated length, FMU states that came from this FMU and are not
//! freed, NUL-terminated strings) and varies everything else. Invariants: no crash, no
//! abort, no panic escaping (libfuzzer-sys aborts on one), every `fmi2GetReal` that
//! returns fmi2OK/fmi2Warning gives finite values, every returned string is readable,
//! and (under ASan/LSan) no memory error or leak. With `FMU_FUZZ_STRICT=1` an
//! `fmi2Fatal` (a panic caught inside the FMU) is a failure too; `FMU_FUZZ_TRACE=1`
//! prints every call and its status (to see how deep a corpus gets).

#![allow(clippy::missing_safety_doc)]

pub mod fmi3;
mod harness;
mod ops;

pub use harness::{Parameters, run, run_with};
pub use ops::*;

const MAX_OPS: usize = 96;
const MAX_INSTANCES: usize = 4;
const MAX_STATES: usize = 8;
const MAX_BLOBS: usize = 4;
const MAX_LEN: usize = 48;
