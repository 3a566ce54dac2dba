//! The adaptive Dormand–Prince 5(4) pair with FSAL and its step-size control (see the
//! module docs of [`super`]).

use nalgebra::SVector;

use super::{IntegrateError, Integrator, Stats, Tolerances, eval_checked};

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Smallest factor by which the controller changes the step size.
const FAC_MIN: f64 = 0.2;
/// Largest factor by which the controller changes the step size.
const FAC_MAX: f64 = 5.0;
/// A step reaching within this factor of `t1` is made to land on `t1`.
const LANDING_STRETCH: f64 = 1.01;

impl<const N: usize> Integrator<N> {
    /// Step-size floor at time `t`.
    fn step_floor(&self, t: f64) -> f64 {
        self.h_min.max(10.0 * f64::EPSILON * t.abs())
    }

    /// Dormand–Prince integration over `[t0, t1]`, `t1 > t0`, finite `y0` and
    /// `k1 = f(t0, y0)`, counting into `stats`. Returns the solution, its derivative
    /// (the last stage) and the step to carry. Inlined into its one caller, so that the
    /// state vectors are not copied across a call (a change elsewhere in an FMU crate
    /// could otherwise tip LLVM's choice: docs/PERFORMANCE.md).
    #[inline(always)]
    pub(super) fn advance_dp<F, E>(
        &self,
        f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        mut k1: SVector<f64, N>,
        t1: f64,
        stats: &mut Stats,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>, f64), IntegrateError<E>>
    where
        F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    {
        let mut h = match self.carried_h {
            Some(h) => h,
            None => initial_step(f, t0, y0, &k1, t1, &self.tolerances, &mut stats.evaluations)
                .map_err(IntegrateError::Rhs)?,
        };
        h = h.max(self.step_floor(t0));

        let mut t = t0;
        let mut y = *y0;
        let mut just_rejected = false;
        // Where the last rejected trial hit a non-finite value, if it did.
        let mut last_non_finite: Option<(f64, usize)> = None;
        loop {
            if stats.steps + stats.rejected >= self.max_steps {
                return Err(IntegrateError::TooManySteps { t });
            }
            let remaining = t1 - t;
            let last = h * LANDING_STRETCH >= remaining;
            if !last && h < self.step_floor(t) {
                return Err(match last_non_finite {
                    Some((t, index)) => IntegrateError::NonFinite { t, index },
                    None => IntegrateError::StepSizeUnderflow { t, h },
                });
            }
            let (h_step, t_end) = if last { (remaining, t1) } else { (h, t + h) };
            let trial = dp_trial(
                f,
                t,
                &y,
                &k1,
                h_step,
                t_end,
                &self.tolerances,
                &mut stats.evaluations,
            )
            .map_err(IntegrateError::Rhs)?;
            match trial {
                Trial::NonFinite { t: t_bad, index } => {
                    stats.rejected += 1;
                    last_non_finite = Some((t_bad, index));
                    just_rejected = true;
                    h = h_step * FAC_MIN;
                }
                Trial::Finite { y: y_new, k7, err } if err <= 1.0 => {
                    stats.steps += 1;
                    let raw = controller_factor(err);
                    if last {
                        // The truncated last step may propose to grow back to
                        // the untruncated step `h` it replaced.
                        let upper = if just_rejected {
                            h_step
                        } else {
                            (FAC_MAX * h_step).max(h)
                        };
                        let h_next = (h_step * raw).clamp(FAC_MIN * h_step, upper);
                        return Ok((y_new, k7, h_next));
                    }
                    let fac_max = if just_rejected { 1.0 } else { FAC_MAX };
                    h = h_step * raw.clamp(FAC_MIN, fac_max);
                    t = t_end;
                    y = y_new;
                    k1 = k7;
                    just_rejected = false;
                    last_non_finite = None;
                }
                Trial::Finite { err, .. } => {
                    stats.rejected += 1;
                    last_non_finite = None;
                    just_rejected = true;
                    // `err` is > 1 or NaN (defensive: all stages were
                    // finite); a NaN factor shrinks by the most.
                    let fac = controller_factor(err);
                    let fac = if fac.is_nan() {
                        FAC_MIN
                    } else {
                        fac.clamp(FAC_MIN, 1.0)
                    };
                    h = h_step * fac;
                }
            }
        }
    }
}

/// `0.9 · err^(-1/5)`, `+∞` for `err == 0`, NaN for NaN.
fn controller_factor(err: f64) -> f64 {
    if err == 0.0 {
        f64::INFINITY
    } else {
        SAFETY * err.powf(-0.2)
    }
}

/// Root-mean-square of `v_i / sc_i`.
fn rms_scaled<const N: usize>(v: impl Fn(usize) -> f64, sc: impl Fn(usize) -> f64) -> f64 {
    if N == 0 {
        return 0.0;
    }
    let sum: f64 = (0..N)
        .map(|i| {
            let r = v(i) / sc(i);
            r * r
        })
        .sum();
    (sum / N as f64).sqrt()
}

/// Starting step size of Hairer, Nørsett & Wanner, *Solving ODEs I*,
/// Sec. II.4 ("Starting Step Size"), for an order-5 method (exponent 1/5 as
/// in `DOPRI5`), additionally limited so that the Euler probe does not go
/// beyond `t1`. Costs one evaluation of `f`.
fn initial_step<const N: usize, F, E>(
    f: &mut F,
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    t1: f64,
    tol: &Tolerances,
    evaluations: &mut u64,
) -> Result<f64, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    let span = t1 - t0;
    let sc = |i: usize| tol.atol() + tol.rtol() * y0[i].abs();
    let d0 = rms_scaled::<N>(|i| y0[i], sc);
    let d1 = rms_scaled::<N>(|i| f0[i], sc);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(span);
    let t_probe = if h0 >= span { t1 } else { (t0 + h0).min(t1) };
    let y1 = SVector::<f64, N>::from_fn(|i, _| y0[i] + h0 * f0[i]);
    let f1 = match eval_checked(f, t_probe, &y1, evaluations)? {
        Ok(f1) => f1,
        // The probe overshot into a non-finite region: start with `h0` and
        // let the controller shrink it.
        Err(_) => return Ok(h0),
    };
    let d2 = rms_scaled::<N>(|i| f1[i] - f0[i], sc) / h0;
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dmax).powf(0.2)
    };
    Ok((100.0 * h0).min(h1))
}

/// Outcome of one Dormand–Prince trial step.
pub(super) enum Trial<const N: usize> {
    /// All stages finite: proposed solution, its derivative (FSAL) and the
    /// scaled error norm.
    Finite {
        y: SVector<f64, N>,
        k7: SVector<f64, N>,
        err: f64,
    },
    /// A stage state or derivative was non-finite at time `t`.
    NonFinite { t: f64, index: usize },
}

// Dormand–Prince 5(4) coefficients: Hairer, Nørsett & Wanner, Solving ODEs I,
// Table 5.2. C7 = 1 (FSAL stage at t + h).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (= row 7 of A; b2 = b7 = 0).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error weights b − b̂ (b̂ the fourth-order weights; e2 = 0).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// One Dormand–Prince step of size `h` from `(t, y)` with `k1 = f(t, y)`,
/// ending at `t_end` (`t + h`, or exactly `t1` for the landing step). Stage
/// times are clamped to `t_end`. Stops at the first non-finite stage.
#[allow(clippy::too_many_arguments)]
pub(super) fn dp_trial<const N: usize, F, E>(
    f: &mut F,
    t: f64,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
    t_end: f64,
    tol: &Tolerances,
    evaluations: &mut u64,
) -> Result<Trial<N>, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    macro_rules! stage {
        ($ts:expr, $ys:expr) => {{
            let ts: f64 = $ts;
            match eval_checked(f, ts, &$ys, evaluations)? {
                Ok(k) => k,
                Err(index) => return Ok(Trial::NonFinite { t: ts, index }),
            }
        }};
    }
    let at = |c: f64| (t + c * h).min(t_end);
    let k2 = stage!(at(C2), SVector::from_fn(|i, _| y[i] + h * (A21 * k1[i])));
    let k3 = stage!(
        at(C3),
        SVector::from_fn(|i, _| y[i] + h * (A31 * k1[i] + A32 * k2[i]))
    );
    let k4 = stage!(
        at(C4),
        SVector::from_fn(|i, _| y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]))
    );
    let k5 = stage!(
        at(C5),
        SVector::from_fn(|i, _| {
            y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
        })
    );
    let k6 = stage!(
        t_end,
        SVector::from_fn(|i, _| {
            y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i])
        })
    );
    let y_new = SVector::<f64, N>::from_fn(|i, _| {
        y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i])
    });
    let k7 = stage!(t_end, y_new);
    let err = rms_scaled::<N>(
        |i| h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]),
        |i| tol.atol() + tol.rtol() * y[i].abs().max(y_new[i].abs()),
    );
    Ok(Trial::Finite { y: y_new, k7, err })
}
