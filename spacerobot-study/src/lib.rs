//! Study tools on the two FMUs: the paper's closed-loop scenario run on the plant and
//! controller FMUs themselves, loaded in this process by the co-simulation engine
//! (`cosim`) and scored by `spacerobot_scores` ([`study`]), and the closed loop linearised
//! at rest, a model-level analysis built from `flexrobot` and `flexrobot-control`
//! ([`linearisation`]). The binaries `flexrobot-robustness` (the robustness harness, its
//! draws from `cosim::sampling`) and `flexrobot-care` (the Riccati solver on the command
//! line) are built on them.
#![forbid(unsafe_code)]

pub mod linearisation;
pub mod study;
