//! Study tools on the plant (`flexrobot`) and the controller (`flexrobot-control`) in
//! pure Rust, without the FMUs: the paper's closed-loop scenario as a replica of what the
//! two FMUs do ([`scenario`]), seeded draws of the controller's nominal model
//! ([`uncertainty`]), and the closed loop linearised at rest ([`linearisation`]). The
//! binaries `flexrobot-robustness` (the robustness harness) and `flexrobot-care` (the
//! Riccati solver on the command line) are built on them.
#![forbid(unsafe_code)]

pub mod linearisation;
pub mod scenario;
pub mod uncertainty;
