//! External inputs that the engine evaluates itself at every communication point:
//! disturbances and references as data (a constant, a sine, a time table), or a function
//! of time the caller provides. The value at t_k is held over [t_k, t_k + h) (zero-order
//! hold, as every input of a fixed-step master).

use crate::error::{EngineError, usage};

/// How a table is read between its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// The value of the last point at or before t.
    Hold,
    /// Linear between the two points around t.
    Linear,
}

/// A function of time the caller evaluates: writes one value per input into the slice.
pub type Custom = Box<dyn FnMut(f64, &mut [f64]) -> Result<(), String> + Send>;

/// The values of a group of inputs as a function of time.
pub enum Signal {
    /// The same values at every point.
    Constant(Vec<f64>),
    /// `offset + amplitude · sin(omega · t + phase)`, per input.
    Sine {
        /// Per input.
        amplitude: Vec<f64>,
        /// Angular frequency \[rad/s\], per input.
        omega: Vec<f64>,
        /// Phase \[rad\], per input.
        phase: Vec<f64>,
        /// Per input.
        offset: Vec<f64>,
    },
    /// A table: increasing times and one row of values per time; before the first time its
    /// first row, after the last its last.
    Table {
        /// The times, increasing.
        time: Vec<f64>,
        /// One row per time, one value per input.
        values: Vec<Vec<f64>>,
        /// Between the times.
        interpolation: Interpolation,
    },
    /// The caller's function.
    Custom(Custom),
}

impl std::fmt::Debug for Signal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Constant(v) => write!(f, "Constant({v:?})"),
            Self::Sine { amplitude, .. } => write!(f, "Sine(amplitude {amplitude:?})"),
            Self::Table { time, .. } => write!(f, "Table({} points)", time.len()),
            Self::Custom(_) => write!(f, "Custom"),
        }
    }
}

impl Signal {
    /// A sine of unit frequency and no phase or offset: `amplitude · sin(t)`.
    pub fn sine(amplitude: Vec<f64>) -> Self {
        let n = amplitude.len();
        Self::Sine {
            amplitude,
            omega: vec![1.0; n],
            phase: vec![0.0; n],
            offset: vec![0.0; n],
        }
    }

    /// Checks that the signal gives `n` values and that its data are finite and ordered.
    pub fn check(&self, n: usize) -> Result<(), EngineError> {
        let finite = |v: &[f64], what: &str| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(usage(format!("signal: {what} must be finite")))
            }
        };
        let width = |m: usize, what: &str| {
            if m == n {
                Ok(())
            } else {
                Err(usage(format!(
                    "signal: {what} has {m} values for {n} inputs"
                )))
            }
        };
        match self {
            Self::Constant(v) => {
                width(v.len(), "the constant")?;
                finite(v, "the constant")
            }
            Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                for (v, what) in [
                    (amplitude, "amplitude"),
                    (omega, "omega"),
                    (phase, "phase"),
                    (offset, "offset"),
                ] {
                    width(v.len(), what)?;
                    finite(v, what)?;
                }
                Ok(())
            }
            Self::Table { time, values, .. } => {
                if time.is_empty() || time.len() != values.len() {
                    return Err(usage(format!(
                        "signal: a table needs one row per time ({} times, {} rows)",
                        time.len(),
                        values.len()
                    )));
                }
                finite(time, "the table's times")?;
                if time.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(usage("signal: the table's times must increase"));
                }
                for row in values {
                    width(row.len(), "a table row")?;
                    finite(row, "the table's values")?;
                }
                Ok(())
            }
            Self::Custom(_) => Ok(()),
        }
    }

    /// The values at `t` into `out` (one per input).
    pub fn eval(&mut self, t: f64, out: &mut [f64]) -> Result<(), String> {
        match self {
            Self::Constant(v) => out.copy_from_slice(v),
            Self::Sine {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = offset[i] + amplitude[i] * (omega[i] * t + phase[i]).sin();
                }
            }
            Self::Table {
                time,
                values,
                interpolation,
            } => table(time, values, *interpolation, t, out),
            Self::Custom(f) => f(t, out)?,
        }
        Ok(())
    }
}

fn table(time: &[f64], values: &[Vec<f64>], how: Interpolation, t: f64, out: &mut [f64]) {
    // The last point at or before t (0 before the first).
    let k = time.partition_point(|&ti| ti <= t).saturating_sub(1);
    let next = k + 1;
    if how == Interpolation::Hold || next >= time.len() || t <= time[0] {
        out.copy_from_slice(&values[k]);
        return;
    }
    let w = (t - time[k]) / (time[next] - time[k]);
    for (i, o) in out.iter_mut().enumerate() {
        *o = values[k][i] + w * (values[next][i] - values[k][i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(s: &mut Signal, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; 1];
        s.eval(t, &mut out).unwrap();
        out
    }

    #[test]
    fn a_table_holds_or_interpolates_and_is_constant_outside_its_times() {
        let table = |interpolation| Signal::Table {
            time: vec![0.0, 1.0, 3.0],
            values: vec![vec![0.0], vec![10.0], vec![30.0]],
            interpolation,
        };
        let mut hold = table(Interpolation::Hold);
        let mut linear = table(Interpolation::Linear);
        assert_eq!(at(&mut hold, 0.5), [0.0]);
        assert_eq!(at(&mut hold, 1.0), [10.0]);
        assert_eq!(at(&mut linear, 0.5), [5.0]);
        assert_eq!(at(&mut linear, 2.0), [20.0]);
        assert_eq!(at(&mut linear, -1.0), [0.0]);
        assert_eq!(at(&mut linear, 9.0), [30.0]);
    }

    #[test]
    fn a_sine_is_amplitude_times_sin_t_exactly() {
        let mut s = Signal::sine(vec![5.0]);
        assert_eq!(at(&mut s, 0.7), [5.0 * 0.7f64.sin()]);
    }

    #[test]
    fn bad_data_are_refused_with_a_reason() {
        let e = Signal::Constant(vec![1.0, f64::NAN]).check(2).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        let e = Signal::Constant(vec![1.0]).check(3).unwrap_err();
        assert!(e.to_string().contains("1 values for 3 inputs"), "{e}");
        let e = Signal::Table {
            time: vec![0.0, 0.0],
            values: vec![vec![0.0], vec![1.0]],
            interpolation: Interpolation::Hold,
        }
        .check(1)
        .unwrap_err();
        assert!(e.to_string().contains("increase"), "{e}");
    }
}
