//! ODE steppers for a fixed-size state `y' = f(t, y)`, `y ∈ ℝᴺ`, without heap
//! allocation.
//!
//! The state is a stack-allocated [`SVector<f64, N>`](nalgebra::SVector) (the
//! flexible space robot uses `N = 20`) and the right-hand side is a fallible
//! closure `FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>`: an
//! error `E` raised by the model is handed back unchanged inside
//! [`IntegrateError::Rhs`]. No step allocates: stages are `SVector`s on the
//! stack (seven of them for Dormand–Prince, 7·N·8 bytes = 1.1 KiB for N = 20).
//!
//! # Methods
//!
//! * [`Method::DormandPrince45`] (the default): the explicit embedded
//!   Runge–Kutta pair of Dormand and Prince, order 5 with an order-4 error
//!   estimate, using the coefficients of Hairer, Nørsett & Wanner, *Solving
//!   Ordinary Differential Equations I*, 2nd ed., Springer 1993, Sec. II.5,
//!   Table 5.2. The order-5 solution is propagated (local extrapolation) and
//!   the last stage is reused as the first stage of the next step (FSAL).
//! * [`Method::Rk4`]: the classical fourth-order Runge–Kutta method with a
//!   fixed step, the method of Fu, Ai & Chen (2021), Sec. 5, who integrate the
//!   robot with `h = 0.01 s` ([`Method::PAPER_RK4`]).
//!
//! # Step-size control (Dormand–Prince)
//!
//! * Error norm: `err = sqrt(1/N · Σ (eᵢ / scᵢ)²)` with
//!   `scᵢ = atol + rtol · max(|y0ᵢ|, |y1ᵢ|)`; a step is accepted when
//!   `err ≤ 1` (Hairer et al., Sec. II.4, eq. (4.11)).
//! * Controller: the elementary (integral) controller
//!   `h_new = h · min(fac_max, max(0.2, 0.9 · err^(-1/5)))` with
//!   `fac_max = 5`, and `fac_max = 1` for the step right after a rejection
//!   (Hairer et al., Sec. II.4, eqs. (4.12)–(4.13)). The PI controller of
//!   Hairer's `DOPRI5` code is deliberately not used: the elementary one is
//!   simpler to reason about and needs no extra state across calls.
//! * Starting step: when no step size is carried over from a previous call,
//!   the algorithm of Hairer et al., Sec. II.4 ("Starting Step Size"), which
//!   costs one extra evaluation of `f` (an explicit Euler probe, never beyond
//!   `t1`).
//! * Landing on `t1`: a step that would reach within 1 % of `t1` is changed to
//!   end exactly at `t1` (as in `DOPRI5`), so the last step is shortened (or
//!   stretched by at most 1 %) and no tiny sliver step is left over. Every
//!   stage time is clamped to `t1`; `f` is never evaluated beyond `t1` and the
//!   last evaluation of a successful call is at exactly `t1`.
//! * Minimum step: the step-size floor at time `t` is
//!   `max(h_min, 10 · ε · |t|)` with `ε = f64::EPSILON`; the second term is
//!   the point below which `t + h` no longer advances `t` meaningfully (the
//!   same test as `DOPRI5`). The default `h_min` is the absolute
//!   [`DEFAULT_H_MIN`] = 1e-14 s, independent of the span, so that a short
//!   communication step does not lower the floor. A step forced below the
//!   floor by the controller ends the call with
//!   [`IntegrateError::StepSizeUnderflow`]; the final step landing on `t1`
//!   may be shorter than the floor (a call over a tiny span is legal).
//! * Non-finite values: a non-finite stage state or derivative inside a trial
//!   step (typically an overshoot into a region where the model is undefined)
//!   rejects the step and retries with a fifth of the step size. If the step
//!   size then underflows, the call fails with [`IntegrateError::NonFinite`]
//!   naming where the last non-finite value appeared. A non-finite `y0` or
//!   `f(t0, y0)` fails at once. A non-finite state is never returned as `Ok`.
//!   Note that a model that reports invalid states through its own error `E`
//!   instead aborts the call with [`IntegrateError::Rhs`]: the integrator
//!   cannot tell such an error from a genuine failure.
//!
//! # State carried across calls
//!
//! A co-simulation calls [`Integrator::advance`] once per communication step
//! (e.g. every 1 ms). To avoid restarting the step-size selection each time,
//! the integrator keeps the step size proposed by the controller after the
//! last accepted step ([`Integrator::carried_step`]) and starts the next call
//! with it. When the last step of a call was shortened to land on `t1`, the
//! proposal is computed from the shortened step but may grow back to the
//! untruncated step it replaced, so a short communication step does not
//! shrink the carried step. The carried step is the *only* state: the result
//! of `advance` is a deterministic function of its arguments, the
//! configuration and the carried step, which can be read and restored with
//! [`Integrator::carried_step`] / [`Integrator::set_carried_step`] (or by
//! cloning the integrator), e.g. for rollback in a co-simulation master.
//! A failed call leaves the carried step unchanged.
//!
//! The FSAL derivative is *not* carried across calls by the integrator:
//! [`Integrator::advance`] evaluates `f(t0, y0)` afresh, because the caller may
//! have changed the inputs of the model (or the state) between calls. This
//! costs one evaluation per call. A caller that knows that neither changed can
//! hand it back with [`Integrator::advance_fsal`], which returns the last stage
//! `f(t1, y(t1))` of one call for the next: the result is bit for bit the same,
//! one evaluation cheaper.
//!
//! # Fixed-step RK4 and communication steps
//!
//! [`Method::Rk4`] splits `[t0, t1]` into `n = ceil((t1 − t0)/h − 1e-9)`
//! (at least 1) equal substeps; the `1e-9` absorbs rounding in the ratio, so a
//! span of exactly `k·h` uses `k` steps of `h`. Hence the paper's fixed step
//! `h = 0.01 s` is reproduced exactly when the communication step is a
//! multiple of `h`; a shorter communication step (e.g. 1 ms) is integrated in
//! one RK4 step of that length, which is more accurate than, but not
//! identical to, the paper's integration. The carried step is not used by
//! RK4.

mod config;
mod dormand_prince;
mod error;
mod rk4;
#[cfg(test)]
mod tests;

pub use config::{ConfigError, Method, Tolerances};
pub use error::{IntegrateError, Stats};

pub(crate) use crate::finite::first_non_finite;
use nalgebra::SVector;

/// Default absolute minimum step size in seconds (see the module docs).
pub const DEFAULT_H_MIN: f64 = 1e-14;

/// Default maximum number of attempted steps per [`Integrator::advance`].
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000;

/// What [`Integrator::advance_fsal`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advanced<const N: usize> {
    /// y(t1).
    pub y: SVector<f64, N>,
    /// The work done.
    pub stats: Stats,
    /// f(t1, y(t1)), if the method computed it (Dormand–Prince's last stage).
    pub dy: Option<SVector<f64, N>>,
}

/// ODE integrator for a state of dimension `N`.
///
/// Holds the configuration (method, tolerances, `h_min`, `max_steps`) and the
/// step size carried across calls (see the module docs). `Clone` snapshots
/// the complete state.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrator<const N: usize> {
    method: Method,
    tolerances: Tolerances,
    h_min: f64,
    max_steps: u64,
    carried_h: Option<f64>,
}

impl<const N: usize> Default for Integrator<N> {
    /// Dormand–Prince 5(4), default tolerances, [`DEFAULT_H_MIN`],
    /// [`DEFAULT_MAX_STEPS`], no carried step.
    fn default() -> Self {
        Self {
            method: Method::default(),
            tolerances: Tolerances::default(),
            h_min: DEFAULT_H_MIN,
            max_steps: DEFAULT_MAX_STEPS,
            carried_h: None,
        }
    }
}

impl<const N: usize> Integrator<N> {
    /// An integrator with the given method and tolerances (the tolerances are
    /// ignored by RK4), [`DEFAULT_H_MIN`] and [`DEFAULT_MAX_STEPS`].
    ///
    /// Fails if `method` is `Rk4` with a step that is not finite and positive.
    pub fn new(method: Method, tolerances: Tolerances) -> Result<Self, ConfigError> {
        Ok(Self {
            method: method.validate()?,
            tolerances,
            ..Self::default()
        })
    }

    /// Sets the absolute minimum step size in seconds (finite, > 0).
    pub fn with_h_min(mut self, h_min: f64) -> Result<Self, ConfigError> {
        if !(h_min.is_finite() && h_min > 0.0) {
            return Err(ConfigError::InvalidHMin(h_min));
        }
        self.h_min = h_min;
        Ok(self)
    }

    /// Sets the maximum number of attempted (accepted + rejected) steps per
    /// call (≥ 1).
    pub fn with_max_steps(mut self, max_steps: u64) -> Result<Self, ConfigError> {
        if max_steps == 0 {
            return Err(ConfigError::ZeroMaxSteps);
        }
        self.max_steps = max_steps;
        Ok(self)
    }

    /// The integration method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The error tolerances.
    pub fn tolerances(&self) -> Tolerances {
        self.tolerances
    }

    /// The absolute minimum step size in seconds.
    pub fn h_min(&self) -> f64 {
        self.h_min
    }

    /// The maximum number of attempted steps per call.
    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }

    /// The step size the next Dormand–Prince call starts with, or `None` if
    /// it will select a starting step itself.
    pub fn carried_step(&self) -> Option<f64> {
        self.carried_h
    }

    /// Restores (or clears, with `None`) the carried step size, e.g. from a
    /// snapshot taken with [`Self::carried_step`]. `Some(h)` must be finite
    /// and positive.
    pub fn set_carried_step(&mut self, h: Option<f64>) -> Result<(), ConfigError> {
        if let Some(h) = h
            && !(h.is_finite() && h > 0.0)
        {
            return Err(ConfigError::InvalidCarriedStep(h));
        }
        self.carried_h = h;
        Ok(())
    }

    /// Integrates `y' = f(t, y)` from `(t0, y0)` exactly to `t1 ≥ t0` and
    /// returns `y(t1)` with the work done.
    ///
    /// `f` is evaluated only at times in `[t0, t1]`. On success (with
    /// Dormand–Prince) the carried step is updated; on failure the integrator
    /// is unchanged. `t1 == t0` returns `y0` without evaluating `f`.
    pub fn advance<F, E>(
        &mut self,
        f: F,
        t0: f64,
        y0: &SVector<f64, N>,
        t1: f64,
    ) -> Result<(SVector<f64, N>, Stats), IntegrateError<E>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    {
        self.advance_fsal(f, t0, y0, None, t1)
            .map(|a| (a.y, a.stats))
    }

    /// [`Self::advance`] with the derivative at the start supplied by the caller: `dy0`,
    /// if given, must be what `f(t0, y0)` returns, bit for bit (typically the `dy1` of the
    /// previous call, when neither the state nor `f` changed since: "first same as
    /// last"); it replaces that evaluation, so the result is the same as without it. Also
    /// returns `dy1 = f(t1, y(t1))` when the method computed it (Dormand–Prince: its
    /// last stage; RK4: `None`).
    pub fn advance_fsal<F, E>(
        &mut self,
        mut f: F,
        t0: f64,
        y0: &SVector<f64, N>,
        dy0: Option<&SVector<f64, N>>,
        t1: f64,
    ) -> Result<Advanced<N>, IntegrateError<E>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    {
        if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
            return Err(IntegrateError::InvalidSpan { t0, t1 });
        }
        if let Some(index) = first_non_finite(y0) {
            return Err(IntegrateError::NonFinite { t: t0, index });
        }
        if t1 == t0 {
            return Ok(Advanced {
                y: *y0,
                stats: Stats::default(),
                dy: dy0.copied(),
            });
        }
        let mut stats = Stats::default();
        let k1 = match dy0 {
            Some(dy0) => first_non_finite(dy0).map_or(Ok(*dy0), Err),
            None => {
                eval_checked(&mut f, t0, y0, &mut stats.evaluations).map_err(IntegrateError::Rhs)?
            }
        }
        .map_err(|index| IntegrateError::NonFinite { t: t0, index })?;
        match self.method {
            Method::DormandPrince45 => {
                let (y, dy, h_next) = self.advance_dp(&mut f, t0, y0, k1, t1, &mut stats)?;
                self.carried_h = Some(h_next);
                Ok(Advanced {
                    y,
                    stats,
                    dy: Some(dy),
                })
            }
            Method::Rk4 { h } => self
                .advance_rk4(&mut f, t0, y0, k1, t1, h, &mut stats)
                .map(|y| Advanced { y, stats, dy: None }),
        }
    }
}

/// Evaluates `f(t, y)` unless `y` is non-finite; the inner `Err` is the index
/// of the first non-finite component of `y` or of the derivative.
pub(super) fn eval_checked<const N: usize, F, E>(
    f: &mut F,
    t: f64,
    y: &SVector<f64, N>,
    evaluations: &mut u64,
) -> Result<Result<SVector<f64, N>, usize>, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    if let Some(index) = first_non_finite(y) {
        return Ok(Err(index));
    }
    *evaluations += 1;
    let k = f(t, y)?;
    Ok(match first_non_finite(&k) {
        Some(index) => Err(index),
        None => Ok(k),
    })
}
