//! How a run ended: at the stop time, or at the point where an FMU failed, a value was not
//! finite, a bound was crossed or the wall-clock limit passed, with the member, the FMI function, the variable the
//! message names, and the log lines of that member.

use fmi_import::{CallError, LogLine, status_name};
use std::time::Duration;

/// The kind of ending.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The stop time was reached.
    Ok,
    /// An FMI call returned `fmi2Discard` (for a plant: its domain was left).
    Discard,
    /// An FMI call returned `fmi2Error` (or the FMU lacks a function).
    Error,
    /// An FMI call returned `fmi2Fatal`.
    Fatal,
    /// An FMI call returned `fmi2Pending` (asynchronous steps are not used).
    Pending,
    /// An exchanged or recorded value was NaN or infinite.
    NonFinite,
    /// A recorded value left the bounds the caller set.
    Bound,
    /// The run took longer than [`crate::RunSpec::timeout`].
    Timeout,
}

impl Status {
    /// The name used in reports: "ok", "discard", "error", "fatal", "pending",
    /// "nonfinite", "bound", "timeout".
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Discard => "discard",
            Self::Error => "error",
            Self::Fatal => "fatal",
            Self::Pending => "pending",
            Self::NonFinite => "nonfinite",
            Self::Bound => "bound",
            Self::Timeout => "timeout",
        }
    }

    fn of_call(e: &CallError) -> Self {
        match status_name(e.status() as i32).as_str() {
            "discard" => Self::Discard,
            "fatal" => Self::Fatal,
            "pending" => Self::Pending,
            _ => Self::Error,
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The kind.
    pub status: Status,
    /// The communication point at which it happened (the start time before the steps).
    pub time: Option<f64>,
    /// The member whose call or value it was.
    pub member: Option<String>,
    /// The FMI function that failed.
    pub function: Option<&'static str>,
    /// The variable named by the message (the FMU's log, or the check).
    pub variable: Option<String>,
    /// What happened.
    pub message: String,
    /// The log lines of the failing member in this run.
    pub log: Vec<LogLine>,
}

impl Outcome {
    /// The stop time was reached.
    pub fn ok() -> Self {
        Self {
            status: Status::Ok,
            time: None,
            member: None,
            function: None,
            variable: None,
            message: String::new(),
            log: Vec::new(),
        }
    }

    /// Whether the stop time was reached.
    pub fn is_ok(&self) -> bool {
        self.status == Status::Ok
    }

    /// A failed FMI call of `member` at `time`: the message is the member's last log line
    /// that is not "ok" (else its last line, else the call), and the variable is the one
    /// of `names` that the message names first.
    pub(crate) fn of_call<'a>(
        e: &CallError,
        time: f64,
        member: &str,
        log: Vec<LogLine>,
        names: impl IntoIterator<Item = &'a str>,
    ) -> Self {
        let message = log
            .iter()
            .rev()
            .find(|l| l.status != 0)
            .or(log.last())
            .map_or_else(|| e.to_string(), |l| l.message.clone());
        Self {
            status: Status::of_call(e),
            time: Some(time),
            member: Some(member.to_owned()),
            function: Some(e.function()),
            variable: named_in(&message, names),
            message,
            log,
        }
    }

    /// A value of `member` that a check refused.
    /// The outcome of a run stopped at `time` by its wall-clock limit.
    pub(crate) fn timed_out(time: f64, limit: Duration) -> Self {
        Self {
            status: Status::Timeout,
            time: Some(time),
            member: None,
            function: None,
            variable: None,
            message: format!(
                "the run took longer than its limit of {:.3} s (wall clock)",
                limit.as_secs_f64()
            ),
            log: Vec::new(),
        }
    }

    pub(crate) fn of_check(
        status: Status,
        time: f64,
        member: &str,
        variable: &str,
        message: String,
    ) -> Self {
        Self {
            status,
            time: Some(time),
            member: Some(member.to_owned()),
            function: None,
            variable: Some(variable.to_owned()),
            message,
            log: Vec::new(),
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_ok() {
            return write!(f, "ok");
        }
        write!(f, "{}", self.status.name())?;
        if let Some(m) = &self.member {
            write!(f, " in {m}")?;
        }
        if let Some(t) = self.time {
            write!(f, " at t = {t:.4} s")?;
        }
        if let Some(v) = &self.variable {
            write!(f, " ({v})")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// The name among `names` that occurs first in `text` as a whole word (not inside a
/// longer name, nor inside `der(...)`); at equal positions the longest.
pub fn named_in<'a>(text: &str, names: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let mut best: Option<(usize, &str)> = None;
    for name in names {
        if name.is_empty() {
            continue;
        }
        for (at, _) in text.match_indices(name) {
            let before = text[..at].chars().next_back();
            let after = text[at + name.len()..].chars().next();
            let whole = !before.is_some_and(|c| word(c) || c == '(')
                && !after.is_some_and(|c| word(c) || c == ')');
            if whole {
                let better = best.is_none_or(|(b, n)| at < b || (at == b && name.len() > n.len()));
                if better {
                    best = Some((at, name));
                }
                break;
            }
        }
    }
    best.map(|(_, n)| n.to_owned())
}

#[cfg(test)]
mod tests {
    use super::named_in;

    #[test]
    fn the_first_whole_word_name_is_found() {
        let names = ["q0", "q0_dot", "q_b", "e0"];
        assert_eq!(
            named_in("q0_dot = nan at 3 s", names).as_deref(),
            Some("q0_dot")
        );
        assert_eq!(
            named_in("|q_b| > 0.5 (and q0)", names).as_deref(),
            Some("q_b")
        );
        assert_eq!(
            named_in("der(q0) left; e0 too", names).as_deref(),
            Some("e0")
        );
        assert_eq!(named_in("nothing here", names), None);
    }
}
