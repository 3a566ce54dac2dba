//! Co-Simulation: `fmi2DoStep` and the status inquiries.

use fmi_sys::fmi2;

use super::{Fault, Instance, Outcome};
use crate::error::ErrorStatus;
use crate::model::Model;
use crate::state_machine::State;

/// Relative tolerance of time comparisons: `|a - b| <= TIME_RTOL * max(1, |b|)`.
///
/// 1e-9 accepts a master's accumulated rounding (`t += h` over 10⁷ steps stays below it)
/// and still rejects any real skip or repeat of a communication point.
pub const TIME_RTOL: f64 = 1e-9;

fn tolerance(t: f64) -> f64 {
    TIME_RTOL * t.abs().max(1.0)
}

impl<M: Model> Instance<M> {
    /// `fmi2DoStep`. The master's `t` (if within [`TIME_RTOL`] of the FMU's time) is the
    /// step's start, so the FMU's clock follows the master's exactly.
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Fault::error(format!(
                "communicationStepSize {h} must be positive and finite"
            )));
        }
        let now = self.layer.time;
        if !t.is_finite() || (t - now).abs() > tolerance(now) {
            return Err(Fault::error(format!(
                "currentCommunicationPoint {t} is not the FMU's current time {now} (tolerance \
                    {:e})",
                tolerance(now)
            )));
        }
        if let Some(stop) = self.layer.experiment.stop_time
            && t + h > stop + tolerance(stop)
        {
            return Err(Fault::error(format!(
                "a step from {t} by {h} ends at {}, after stopTime {stop}",
                t + h
            )));
        }
        match self.with_context(|m, ctx| m.do_step(ctx, t, h)) {
            Ok(()) => {}
            Err(e) if e.status == ErrorStatus::Warning => self.warn(&e.message),
            Err(e) if e.status == ErrorStatus::Discard => {
                self.layer.terminated = true;
                self.enter(State::StepFailed);
                return Err(Fault::discard(format!(
                    "step from {t} by {h} discarded, simulation terminated: {}",
                    e.message
                )));
            }
            Err(e) => return Err(e.into()),
        }
        self.layer.time = t + h;
        Ok(())
    }

    /// `fmi2GetStatus`: no asynchronous steps, so no status to report.
    pub fn get_status(&self, kind: fmi2::fmi2StatusKind) -> Outcome<fmi2::fmi2Status> {
        Err(self.no_status(kind, "fmi2Status"))
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn get_real_status(&self, kind: fmi2::fmi2StatusKind) -> Outcome<f64> {
        match kind {
            fmi2::fmi2StatusKind_fmi2LastSuccessfulTime => Ok(self.layer.time),
            _ => Err(self.no_status(kind, "Real")),
        }
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`.
    pub fn get_boolean_status(&self, kind: fmi2::fmi2StatusKind) -> Outcome<fmi2::fmi2Boolean> {
        match kind {
            fmi2::fmi2StatusKind_fmi2Terminated => Ok(self.layer.terminated.into()),
            _ => Err(self.no_status(kind, "Boolean")),
        }
    }

    /// A status kind this FMU cannot report (`fmi2Discard`, as the standard specifies).
    pub fn no_status(&self, kind: fmi2::fmi2StatusKind, of: &str) -> Fault {
        let name = match kind {
            fmi2::fmi2StatusKind_fmi2DoStepStatus => "fmi2DoStepStatus",
            fmi2::fmi2StatusKind_fmi2PendingStatus => "fmi2PendingStatus",
            fmi2::fmi2StatusKind_fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
            fmi2::fmi2StatusKind_fmi2Terminated => "fmi2Terminated",
            _ => "an unknown status kind",
        };
        Fault::discard(format!(
            "no {of} status for {name} ({kind}): fmi2DoStep is synchronous"
        ))
    }

    /// A function this FMU declares it does not provide (capability flag false).
    pub fn unsupported(&self, capability: &str) -> Outcome {
        Err(Fault::error(format!("not supported ({capability})")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_tolerance_is_relative_above_one() {
        assert_eq!(tolerance(0.0), 1e-9);
        assert_eq!(tolerance(-0.5), 1e-9);
        assert!((tolerance(1000.0) - 1e-6).abs() < 1e-20);
        let mut t = 0.0;
        for _ in 0..10_000 {
            t += 1e-3;
        }
        assert!(
            (t - 10.0f64).abs() <= tolerance(10.0),
            "accumulated rounding is accepted"
        );
    }
}
