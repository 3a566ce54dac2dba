//! The fully flexible base–link–joint planar space robot of Fu, Ai & Chen,
//! "Integrated Fixed Time Sliding Mode Control for Motion and Vibration of Space Robot
//! with Fully Flexible Base–Link–Joint", Appl. Sci. 2021, 11, 11685
//! (doi:10.3390/app112411685).
//!
//! Pure Rust, no FMI: parameters ([`params`]), coordinates ([`state`]), kinematics and
//! dynamics ([`kinematics`], [`dynamics`], evaluated by the code in [`generated`] with
//! [`trig`] and [`finite`]), ODE steppers ([`integrate`]), the slow/fast decomposition
//! ([`decomposition`]), the desired trajectory ([`trajectory`]), the sliding-mode laws
//! ([`sliding_mode`]), the Riccati solver ([`care`]) and the integrated controller built
//! from them ([`controller`]).
//! Fixed-size nalgebra types throughout: no heap allocation per evaluation or step.
#![forbid(unsafe_code)]

pub mod care;
pub mod choice;
pub mod controller;
pub mod decomposition;
pub mod dynamics;
pub mod finite;
pub mod generated;
pub mod integrate;
pub mod kinematics;
pub mod linearisation;
pub mod lqr_design;
pub mod params;
pub mod scenario;
pub mod sliding_mode;
pub mod state;
pub mod trajectory;
pub mod trig;
pub mod uncertainty;

pub use dynamics::{DynamicsError, Inputs, Robot};
pub use params::{ParamError, Params};
pub use state::State;
