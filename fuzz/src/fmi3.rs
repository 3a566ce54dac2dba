//! The FMI 3.0 fuzz harness, for the targets `plant3` and `controller3`: decode the
//! input into a sequence of `fmi3*` calls with random arguments and run it against one
//! FMU.
//!
//! The calls go to `fmi2_export::abi3::<f>::<M>`, the functions the `#[no_mangle]`
//! `fmi3*` symbols forward to; the reasons, and the rule that a target references only
//! its own FMU crate, are those of the FMI 2.0 harness (crate docs). The building
//! blocks are shared with it: the argument types of [`crate::ops`], the palette of
//! parameter values ([`crate::Parameters`]), the FMU-state bookkeeping, the GUIDs (FMI
//! 3.0's instantiation token is the same string), the log sink and panic hook, the
//! limits.
//!
//! Invariants, as for FMI 2.0: no crash, no abort, no panic escaping, no ASan/LSan
//! report; every status in range; every `fmi3GetFloat64` that returns fmi3OK/fmi3Warning
//! gives finite values; every `fmi3Boolean` the FMU writes is 0 or 1 (any other byte is
//! no `bool`), `fmi3DoStep` reports no early return and no event (neither was allowed);
//! the numbers of states and event indicators are the model description's; the log
//! messages are readable. `FMU_FUZZ_STRICT=1` makes fmi3Fatal a failure,
//! `FMU_FUZZ_TRACE=1` prints every call, its status and the FMU's log messages.

mod harness;
mod ops;

pub use harness::{run, run_with};
pub use ops::*;
