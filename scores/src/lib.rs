//! The scores of a closed-loop run, defined once: the Rust robustness harness
//! (`spacerobot-study`) and, through the extension `spacerobot._engine`, the Python
//! package's `spacerobot.scoring` (reproduce, sweep, tune and the tests) use these.
//!
//! - the tracking error e_i = q_i − q_d,i (the controller's outputs e0, e1, e2);
//! - the convergence time of an error: the first time after which |e_i| stays below
//!   [`THRESHOLD`] to the end of the run (the paper's Sec. 5: "the error is 0.0199 rad
//!   at …"), and the system's: the latest coordinate's;
//! - tracking: every |e_i| below [`THRESHOLD`] for t ≥ [`LATE`] (the paper's IFSM system
//!   convergence time);
//! - peaks: max |x| over the run, or over t ≥ [`STEADY`] (after the initial transient).
//!
//! A NaN sample makes a peak NaN (so a run that produced one does not track).
#![forbid(unsafe_code)]

/// The paper's tracking level: "the error is 0.0199 rad" (Sec. 5) \[rad\].
pub const THRESHOLD: f64 = 0.0199;
/// The paper's IFSM system convergence time: "tracks" means every |e_i| < [`THRESHOLD`]
/// after it \[s\].
pub const LATE: f64 = 5.6;
/// The paper's ISM system convergence bound ("< 6 s"): ISM tracks after it \[s\].
pub const ISM_LATE: f64 = 6.0;
/// "After the initial transient": the 0.5 rad initial error is gone, the joint errors
/// are below 0.02 rad \[s\].
pub const STEADY: f64 = 2.0;

/// max |x_k| over the samples with t_k ≥ `after` (all with `None`); NaN if there is none
/// or if one of them is NaN.
pub fn peak(t: &[f64], x: &[f64], after: Option<f64>) -> f64 {
    let mut found = false;
    let mut m = 0.0f64;
    for (&tk, &xk) in t.iter().zip(x) {
        if after.is_some_and(|a| tk < a) {
            continue;
        }
        found = true;
        if xk.is_nan() {
            return f64::NAN;
        }
        m = m.max(xk.abs());
    }
    if found { m } else { f64::NAN }
}

/// The first time after which |e| stays below `threshold` to the end (t_0 if it always
/// is); `None` if the last sample is not below it.
pub fn convergence_time(t: &[f64], e: &[f64], threshold: f64) -> Option<f64> {
    match e.iter().rposition(|x| x.abs() >= threshold) {
        None => t.first().copied(),
        Some(last) if last + 1 == e.len() => None,
        Some(last) => Some(t[last + 1]),
    }
}

/// Whether every late error is below `threshold` (a missing or NaN one is not).
pub fn tracks(late_errors: &[Option<f64>], threshold: f64) -> bool {
    late_errors.iter().all(|e| e.is_some_and(|x| x < threshold))
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];

    #[test]
    fn a_peak_is_over_its_window_and_nan_when_a_sample_is() {
        let x = [5.0, -3.0, 0.5, -0.25, 0.125];
        assert_eq!(peak(&T, &x, None), 5.0);
        assert_eq!(peak(&T, &x, Some(1.0)), 3.0);
        assert!(peak(&T, &x, Some(9.0)).is_nan());
        assert!(peak(&T, &[0.0, f64::NAN, 0.0, 0.0, 0.0], None).is_nan());
    }

    #[test]
    fn convergence_is_the_first_time_the_error_stays_below_the_level() {
        assert_eq!(
            convergence_time(&T, &[0.5, 0.1, 0.01, 0.0, 0.0], 0.02),
            Some(2.0)
        );
        assert_eq!(convergence_time(&T, &[0.0; 5], 0.02), Some(0.0));
        assert_eq!(convergence_time(&T, &[0.0, 0.0, 0.0, 0.0, 0.5], 0.02), None);
    }

    #[test]
    fn tracking_needs_every_late_error_below_the_level() {
        assert!(tracks(&[Some(0.01), Some(0.0)], THRESHOLD));
        assert!(!tracks(&[Some(0.01), Some(0.02)], THRESHOLD));
        assert!(!tracks(&[Some(0.01), None], THRESHOLD));
        assert!(!tracks(&[Some(f64::NAN)], THRESHOLD));
    }
}
