//! The fully flexible base–link–joint planar space robot of Fu, Ai & Chen,
//! "Integrated Fixed Time Sliding Mode Control for Motion and Vibration of Space Robot
//! with Fully Flexible Base–Link–Joint", Appl. Sci. 2021, 11, 11685
//! (doi:10.3390/app112411685): the physics.
//!
//! Pure Rust, no control and no FMI: parameters ([`params`]), coordinates ([`state`]),
//! kinematics and dynamics ([`kinematics`], [`dynamics`], evaluated by the code in
//! [`generated`] with [`trig`]) and their exact linearisation ([`tangent`]). The ODE steppers and the Riccati solver are in the crate
//! `numerics`, the controller in `flexrobot-control`.
//! Fixed-size nalgebra types throughout: no heap allocation per evaluation.
#![forbid(unsafe_code)]

pub mod dynamics;
pub mod generated;
pub mod kinematics;
pub mod modes;
pub mod params;
pub mod state;
pub mod tangent;
pub mod trig;

pub use dynamics::{DynamicsError, Inputs, Robot};
pub use params::{ParamError, Params};
pub use state::State;
