//! Tests of [`super`]: settability and value-reference lookup.

use super::*;
use crate::state_machine::Version;
use Causality::*;
use Interface::{CoSimulation as CS, ModelExchange as ME};
use State::*;
use model_description::Kind;

fn var(causality: Causality, variability: Variability, initial: Option<Initial>) -> Variable {
    let kind = Kind::Real {
        unit: None,
        start: Some(0.0),
        derivative_of: None,
    };
    Variable {
        bounds: model_description::Bounds::NONE,
        name: "x",
        vr: 1,
        causality,
        variability,
        initial,
        description: "x",
        kind,
    }
}

#[test]
fn value_references_are_found_below_and_above_the_dense_limit() {
    let table: &'static [Variable] = Box::leak(Box::new([
        Variable {
            bounds: model_description::Bounds::NONE,
            vr: 3,
            ..var(Input, Variability::Continuous, None)
        },
        Variable {
            bounds: model_description::Bounds::NONE,
            vr: DENSE_LIMIT + 7,
            ..var(Output, Variability::Continuous, None)
        },
        Variable {
            bounds: model_description::Bounds::NONE,
            vr: 3,
            kind: Kind::Boolean { start: Some(false) },
            ..var(Parameter, Variability::Fixed, Some(Initial::Exact))
        },
    ]));
    let index = VariableIndex::of(table);
    assert_eq!(index.find(BaseType::Real, 3), Some(&table[0]));
    assert_eq!(index.find(BaseType::Real, DENSE_LIMIT + 7), Some(&table[1]));
    assert_eq!(index.find(BaseType::Boolean, 3), Some(&table[2]));
    for (base, vr) in [
        (BaseType::Real, 2),
        (BaseType::Real, 4),
        (BaseType::Integer, 3),
    ] {
        assert_eq!(index.find(base, vr), None, "{base:?} {vr}");
    }
    assert_eq!(index.find(BaseType::Real, DENSE_LIMIT + 6), None);
    for interface in [CS, ME] {
        for state in State::ALL {
            for (i, v) in table.iter().enumerate() {
                let found = index.get_settable(v.kind.base_type(), v.vr, interface, state);
                let expected = check_settable(v, interface, state, Version::Fmi2).is_ok();
                assert_eq!(found.is_ok(), expected, "{i} {interface:?} {state:?}");
            }
        }
    }
    let refused = index.get_settable(BaseType::Boolean, 3, CS, StepComplete);
    assert_eq!(
        refused,
        Err(check_settable(&table[2], CS, StepComplete, Version::Fmi2).unwrap_err())
    );
    let err = index.get(BaseType::Integer, 3).unwrap_err();
    assert!(
        err.contains("unknown Integer value reference 3") && err.contains("is Real"),
        "{err}"
    );
}

#[track_caller]
fn settable(v: &Variable, interface: Interface, state: State) -> bool {
    check_settable(v, interface, state, Version::Fmi2).is_ok()
}

#[test]
fn inputs_are_settable_in_every_state_that_allows_set() {
    let input = var(Input, Variability::Continuous, None);
    for s in [Instantiated, InitializationMode, StepComplete] {
        assert!(settable(&input, CS, s), "{s:?}");
    }
    for s in [
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
    ] {
        assert!(settable(&input, ME, s), "{s:?}");
    }
    assert!(!settable(
        &var(Input, Variability::Discrete, None),
        ME,
        ContinuousTimeMode
    ));
}

#[test]
fn parameters() {
    let fixed = var(Parameter, Variability::Fixed, None);
    let tunable = var(Parameter, Variability::Tunable, None);
    for s in [Instantiated, InitializationMode] {
        assert!(settable(&fixed, CS, s) && settable(&tunable, CS, s));
    }
    assert!(!settable(&fixed, CS, StepComplete) && settable(&tunable, CS, StepComplete));
    assert!(!settable(&fixed, ME, EventMode) && settable(&tunable, ME, EventMode));
    assert!(!settable(&tunable, ME, ContinuousTimeMode));
    let msg = check_settable(&fixed, CS, StepComplete, Version::Fmi2).unwrap_err();
    assert!(
        msg.contains("cannot set `x` (fixed parameter, initial exact) in state StepComplete"),
        "{msg}"
    );
}

#[test]
fn outputs_locals_calculated() {
    let state_output = var(Output, Variability::Continuous, Some(Initial::Exact));
    assert!(
        settable(&state_output, CS, Instantiated)
            && settable(&state_output, CS, InitializationMode)
    );
    assert!(!settable(&state_output, CS, StepComplete) && !settable(&state_output, ME, EventMode));
    let approx = var(Output, Variability::Continuous, Some(Initial::Approx));
    assert!(settable(&approx, CS, Instantiated) && !settable(&approx, CS, InitializationMode));
    for v in [
        var(Output, Variability::Continuous, None),
        var(Local, Variability::Continuous, None),
        var(CalculatedParameter, Variability::Fixed, None),
        var(Output, Variability::Constant, None),
    ] {
        for s in [Instantiated, InitializationMode, StepComplete] {
            assert!(!settable(&v, CS, s), "{v:?} in {s:?}");
        }
    }
}

#[test]
fn lookup_names_the_reference() {
    static VARS: [Variable; 1] = [Variable {
        bounds: model_description::Bounds::NONE,
        name: "k",
        vr: 7,
        causality: Parameter,
        variability: Variability::Fixed,
        initial: None,
        description: "k",
        kind: Kind::Real {
            unit: None,
            start: Some(1.0),
            derivative_of: None,
        },
    }];
    let info = ModelInfo {
        model_name: "M",
        model_identifier: "M",
        description: "",
        author: "",
        version: "",
        license: "",
        model_exchange: false,
        directional_derivatives: false,
        n_states: 0,
        n_event_indicators: 0,
        variables: &VARS,
        enumerations: &[],
        structure: Default::default(),
        default_experiment: model_description::DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: 1e-6,
            step_size: 0.1,
        },
    };
    let index = VariableIndex::new(&info);
    assert_eq!(index.get(BaseType::Real, 7).unwrap().name, "k");
    assert_eq!(
        index.get(BaseType::Real, 8).unwrap_err(),
        "unknown Real value reference 8"
    );
    assert_eq!(
        index.get(BaseType::Integer, 7).unwrap_err(),
        "unknown Integer value reference 7 (`k` is Real)"
    );
}
