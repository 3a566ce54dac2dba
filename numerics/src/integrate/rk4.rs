//! The classical fourth-order Runge–Kutta method with a fixed step (see the module docs
//! of [`super`]).

use nalgebra::SVector;

use super::{IntegrateError, Integrator, Stats, eval_checked, first_non_finite};

/// Relative slack in `ceil(span / h − RK4_SLACK)` for the RK4 substep count.
const RK4_SLACK: f64 = 1e-9;

impl<const N: usize> Integrator<N> {
    /// Fixed-step RK4 over `[t0, t1]`, `t1 > t0`, finite `y0` and `k1 = f(t0, y0)`,
    /// counting into `stats`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn advance_rk4<F, E>(
        &self,
        f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        k1: SVector<f64, N>,
        t1: f64,
        h: f64,
        stats: &mut Stats,
    ) -> Result<SVector<f64, N>, IntegrateError<E>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    {
        let span = t1 - t0;
        let ratio = (span / h - RK4_SLACK).ceil();
        // An infinite ratio (overflow of span / h) is also too many.
        if ratio.is_nan() || ratio > self.max_steps as f64 {
            return Err(IntegrateError::TooManySteps { t: t0 });
        }
        let n = (ratio as u64).max(1);
        let hs = span / n as f64;
        let mut y = *y0;
        let mut first = Some(k1);
        for k in 0..n {
            let t = t0 + k as f64 * hs;
            let t_end = if k + 1 == n {
                t1
            } else {
                t0 + (k + 1) as f64 * hs
            };
            let t_mid = (t + 0.5 * hs).min(t1);
            let mut eval = |ts: f64, ys: &SVector<f64, N>| match eval_checked(
                f,
                ts,
                ys,
                &mut stats.evaluations,
            ) {
                Err(e) => Err(IntegrateError::Rhs(e)),
                Ok(Err(index)) => Err(IntegrateError::NonFinite { t: ts, index }),
                Ok(Ok(k)) => Ok(k),
            };
            let half = 0.5 * hs;
            let k1 = match first.take() {
                Some(k1) => k1,
                None => eval(t, &y)?,
            };
            // Componentwise y + h k, written as vector operations (the same roundings as
            // y[i] + h * k[i]; they inline where a from_fn closure may not).
            let k2 = eval(t_mid, &(y + k1 * half))?;
            let k3 = eval(t_mid, &(y + k2 * half))?;
            let k4 = eval(t_end, &(y + k3 * hs))?;
            let sixth = hs / 6.0;
            y += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * sixth;
            if let Some(index) = first_non_finite(&y) {
                return Err(IntegrateError::NonFinite { t: t_end, index });
            }
            stats.steps += 1;
        }
        Ok(y)
    }
}
