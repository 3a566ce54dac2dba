//! Tests of [`super`]: the FMI 2.0 calling-sequence tables.

use super::*;
use Function as F;
use Interface::{CoSimulation as CS, ModelExchange as ME};

#[test]
fn cosimulation_rows() {
    assert!(allowed(CS, Inst, F::SetupExperiment) && !allowed(CS, Init, F::SetupExperiment));
    assert!(allowed(CS, Complete, F::DoStep));
    for s in [Inst, Init, Failed, Term, Err, State::Fatal] {
        assert!(!allowed(CS, s, F::DoStep), "{s:?}");
    }
    assert!(allowed(CS, Failed, F::GetBooleanStatus) && !allowed(CS, Err, F::GetBooleanStatus));
    assert!(allowed(CS, Init, F::GetReal) && !allowed(CS, Inst, F::GetReal));
    assert!(allowed(CS, Complete, F::SetReal) && !allowed(CS, Failed, F::SetReal));
    assert!(
        allowed(CS, Err, F::Reset)
            && allowed(CS, Err, F::SetFMUstate)
            && !allowed(CS, Err, F::Terminate)
    );
    assert!(!allowed(CS, Complete, F::CancelStep));
}

#[test]
fn model_exchange_rows() {
    assert!(allowed(ME, Event, F::NewDiscreteStates) && !allowed(ME, Cont, F::NewDiscreteStates));
    assert!(
        allowed(ME, Cont, F::SetContinuousStates) && !allowed(ME, Event, F::SetContinuousStates)
    );
    assert!(allowed(ME, Cont, F::SetReal) && !allowed(ME, Cont, F::SetInteger));
    assert!(
        allowed(ME, Inst, F::GetNominalsOfContinuousStates)
            && !allowed(ME, Init, F::GetNominalsOfContinuousStates)
    );
    assert!(allowed(ME, Init, F::GetContinuousStates) && !allowed(ME, Init, F::GetDerivatives));
    assert!(allowed(ME, Event, F::Terminate) && !allowed(ME, Init, F::Terminate));
}

#[test]
fn interfaces_do_not_mix() {
    for s in State::ALL {
        assert!(!allowed(ME, s, F::DoStep) && !allowed(ME, s, F::GetBooleanStatus));
        assert!(
            !allowed(CS, s, F::SetTime)
                && !allowed(CS, s, F::GetEventIndicators)
                && !allowed(CS, s, F::GetDerivatives)
        );
    }
    assert!(Complete.belongs_to(CS) && !Complete.belongs_to(ME));
    assert!(Event.belongs_to(ME) && !Event.belongs_to(CS));
    assert!(State::Fatal.belongs_to(CS) && Inst.belongs_to(ME));
}

#[test]
fn fatal_allows_nothing_and_error_allows_inspection() {
    let all = [
        F::SetDebugLogging,
        F::Reset,
        F::GetReal,
        F::SetReal,
        F::GetFMUstate,
        F::SetFMUstate,
        F::DoStep,
        F::GetStatus,
        F::EnterEventMode,
        F::GetDerivatives,
    ];
    for f in all {
        assert!(
            !allowed(CS, State::Fatal, f) && !allowed(ME, State::Fatal, f),
            "{f:?}"
        );
    }
    for f in [
        F::GetReal,
        F::GetInteger,
        F::SetDebugLogging,
        F::Reset,
        F::GetFMUstate,
        F::SetFMUstate,
    ] {
        assert!(allowed(CS, Err, f) && allowed(ME, Err, f), "{f:?}");
    }
    for f in [
        F::SetReal,
        F::ExitInitializationMode,
        F::DoStep,
        F::NewDiscreteStates,
    ] {
        assert!(!allowed(CS, Err, f) && !allowed(ME, Err, f), "{f:?}");
    }
}

#[test]
fn names() {
    assert_eq!(F::DoStep.name(), "fmi2DoStep");
    assert_eq!(F::DeSerializeFMUstate.name(), "fmi2DeSerializeFMUstate");
    assert_eq!(
        F::GetNominalsOfContinuousStates.name(),
        "fmi2GetNominalsOfContinuousStates"
    );
}
