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
//! - peaks: max |x| over the run, or over t ≥ [`STEADY`] (after the initial transient);
//! - the outcome [`Class`] of a study's run ([`classify`]): tracks, off track, diverged,
//!   FMU error or timeout, and the [`wilson`] interval of a share of runs.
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

/// How a study's run ended: the classes every report counts (the sweep's table and
/// plot, the tuner's robustness, docs/RESULTS.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Class {
    /// It ran to the stop time and [`tracks`] (every |e_i| < [`THRESHOLD`] for t ≥ [`LATE`]).
    Tracks,
    /// It ran to the stop time but did not track.
    OffTrack,
    /// It left the plant's domain: an FMU discarded a step (for the plant: its state left
    /// the domain the model holds in), a value became non-finite, or a bound the study set
    /// was crossed.
    Diverged,
    /// An FMU answered `fmi2Error` or `fmi2Fatal` (or the run could not be made).
    FmuError,
    /// The run took longer than the study's wall-clock limit.
    Timeout,
}

impl Class {
    /// Every class, in the order reports list them.
    pub const ALL: [Class; 5] = [
        Class::Tracks,
        Class::OffTrack,
        Class::Diverged,
        Class::FmuError,
        Class::Timeout,
    ];

    /// The name in tables and CSV files: `tracks`, `off_track`, `diverged`, `fmu_error`,
    /// `timeout`.
    pub fn name(self) -> &'static str {
        match self {
            Class::Tracks => "tracks",
            Class::OffTrack => "off_track",
            Class::Diverged => "diverged",
            Class::FmuError => "fmu_error",
            Class::Timeout => "timeout",
        }
    }

    /// The label in text and plots: "tracks", "off track", "diverged", "FMU error",
    /// "timeout".
    pub fn label(self) -> &'static str {
        match self {
            Class::Tracks => "tracks",
            Class::OffTrack => "off track",
            Class::Diverged => "diverged",
            Class::FmuError => "FMU error",
            Class::Timeout => "timeout",
        }
    }
}

/// The class of a run from its status (the engine's `Status::name`, or the Python
/// reports' "exception" for a run that could not be made) and its late errors (max
/// |e_i| over t ≥ [`LATE`], `None` where the run has none):
///
/// | status | class |
/// |---|---|
/// | `ok` | [`Class::Tracks`] if [`tracks`], else [`Class::OffTrack`] |
/// | `discard`, `nonfinite`, `bound` | [`Class::Diverged`] |
/// | `timeout` | [`Class::Timeout`] |
/// | anything else (`error`, `fatal`, `pending`, `exception`, …) | [`Class::FmuError`] |
pub fn classify(status: &str, late_errors: &[Option<f64>]) -> Class {
    match status {
        "ok" if tracks(late_errors, THRESHOLD) => Class::Tracks,
        "ok" => Class::OffTrack,
        "discard" | "nonfinite" | "bound" => Class::Diverged,
        "timeout" => Class::Timeout,
        _ => Class::FmuError,
    }
}

/// z of the two-sided 95 % interval of a normal distribution.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval (lo, hi) of a share of `k` in `n` (E. B. Wilson, JASA 22,
/// 1927), for a two-sided level given by `z` ([`Z95`]): unlike the normal approximation
/// it stays inside [0, 1] and is not empty at k = 0 or k = n. `None` for n = 0 or k > n.
pub fn wilson(k: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 || k > n {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At k = 0 and k = n the bound is 0 or 1 exactly (the formula rounds to it).
    let lo = if k == 0.0 { 0.0 } else { centre - half };
    let hi = if k == n { 1.0 } else { centre + half };
    Some((lo, hi))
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

    #[test]
    fn every_status_has_one_class() {
        let on = [Some(0.01); 3];
        assert_eq!(classify("ok", &on), Class::Tracks);
        assert_eq!(
            classify("ok", &[Some(0.01), Some(0.5), Some(0.0)]),
            Class::OffTrack
        );
        assert_eq!(classify("ok", &[None; 3]), Class::OffTrack);
        for s in ["discard", "nonfinite", "bound"] {
            assert_eq!(classify(s, &on), Class::Diverged, "{s}");
        }
        for s in ["error", "fatal", "pending", "exception"] {
            assert_eq!(classify(s, &on), Class::FmuError, "{s}");
        }
        assert_eq!(classify("timeout", &on), Class::Timeout);
        let names: std::collections::HashSet<_> = Class::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names.len(), Class::ALL.len());
    }

    #[test]
    fn the_wilson_interval_holds_the_share_and_stays_in_the_unit_interval() {
        // 75 of 80: issue 20's example, 86 %-97 % (scipy's binomtest agrees, tests/test_study_report.py).
        let (lo, hi) = wilson(75, 80, Z95).unwrap();
        assert!(
            (lo - 0.8619).abs() < 1e-4 && (hi - 0.9730).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert_eq!(wilson(80, 80, Z95).unwrap().1, 1.0);
        assert!(wilson(80, 80, Z95).unwrap().0 > 0.95);
        assert_eq!(wilson(0, 80, Z95).unwrap().0, 0.0);
        assert_eq!(wilson(0, 0, Z95), None);
        assert_eq!(wilson(3, 2, Z95), None);
    }
}
