//! What an [`Integrator::advance`](super::Integrator::advance) reports: its failures and its
//! work.

use core::ops::AddAssign;

/// A failed [`Integrator::advance`](super::Integrator::advance).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError<E> {
    /// The right-hand side returned an error.
    #[error("right-hand side failed: {0}")]
    Rhs(#[source] E),
    /// The controller needed a step smaller than the floor
    /// `max(h_min, 10·ε·|t|)`: the solution is (nearly) singular at `t`, or
    /// the tolerances cannot be met.
    #[error("step size {h:.3e} s underflowed at t = {t} s")]
    StepSizeUnderflow {
        /// Time reached, in seconds.
        t: f64,
        /// Step size that fell below the floor, in seconds.
        h: f64,
    },
    /// The maximum number of attempted steps was reached before `t1` (for
    /// RK4, the substep count exceeds it; the call then fails at `t0`).
    #[error("maximum number of steps exceeded at t = {t} s")]
    TooManySteps {
        /// Time reached, in seconds.
        t: f64,
    },
    /// A component of the state or of its derivative is NaN or infinite.
    #[error(
        "non-finite value (NaN or infinity) in component {index} of the state or its \
         derivative at t = {t} s"
    )]
    NonFinite {
        /// Time of the offending evaluation, in seconds.
        t: f64,
        /// Index of the first non-finite component.
        index: usize,
    },
    /// `t0` or `t1` is not finite, or `t1 < t0` (only forward integration
    /// is supported).
    #[error(
        "invalid integration span from t0 = {t0} s to t1 = {t1} s (both must be finite with \
         t1 >= t0)"
    )]
    InvalidSpan {
        /// Start time, in seconds.
        t0: f64,
        /// End time, in seconds.
        t1: f64,
    },
}

/// Work done by one [`Integrator::advance`](super::Integrator::advance) (or accumulated with `+=`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error too large or non-finite trial).
    pub rejected: u64,
    /// Evaluations of the right-hand side.
    pub evaluations: u64,
}

impl AddAssign for Stats {
    fn add_assign(&mut self, rhs: Self) {
        self.steps += rhs.steps;
        self.rejected += rhs.rejected;
        self.evaluations += rhs.evaluations;
    }
}
