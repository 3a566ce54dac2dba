//! The integrated fixed-time sliding-mode controller (IFSM) of Fu, Ai & Chen (Appl. Sci.
//! 2021, Sec. 3–4) and its comparison laws (Sec. 5), built on the controller's own
//! *nominal* [`flexrobot::Robot`].
//!
//! Pure Rust, no FMI: the slow/fast decomposition ([`decomposition`]), the desired
//! trajectory ([`trajectory`]), the sliding-mode laws ([`sliding_mode`]), the gains and
//! why a design fails ([`gains`]), the two LQR designs ([`lqr_design`], by the Riccati
//! solver of `numerics::care`) and the controller built from them ([`controller`]).
#![forbid(unsafe_code)]

pub mod controller;
pub mod decomposition;
pub mod gains;
pub mod hold;
pub mod lqr_design;
pub mod sliding_mode;
pub mod trajectory;
