//! What the integration tests share: the two FMUs' built libraries in one engine system.

use spacerobot_study::study::{Fmus, Loop};

/// The plant and controller libraries next to the test executable, in a kept system.
pub fn engine() -> Loop {
    Loop::new(&Fmus::built()).unwrap_or_else(|e| {
        panic!("{e}: build them first with `cargo build --release --lib -p fmu-plant -p fmu-controller`")
    })
}
