//! Generic numerics on fixed-size and dynamic nalgebra types, with nothing of the robot:
//! ODE steppers for `y' = f(t, y)` ([`integrate`]: Dormand–Prince 5(4) and RK4, without
//! heap allocation per step), the continuous-time algebraic Riccati and Lyapunov solvers
//! and the LQR gain ([`care`]), and the finiteness test every model evaluation makes
//! ([`finite`]).
#![forbid(unsafe_code)]

pub mod care;
pub mod finite;
pub mod integrate;
