//! Tests of the validation rules, the GUID and the XML writer (round trip through quick-xml).

use super::*;

use Causality::{CalculatedParameter, Input, Local, Output, Parameter};
use Variability::{Constant, Continuous, Discrete, Fixed, Tunable};

fn real(
    name: &'static str,
    vr: u32,
    c: Causality,
    v: Variability,
    i: Option<Initial>,
    start: Option<f64>,
) -> Variable {
    Variable {
        bounds: crate::Bounds::NONE,
        name,
        vr,
        causality: c,
        variability: v,
        initial: i,
        description: name,
        kind: Kind::Real {
            unit: Some("m"),
            start,
            derivative_of: None,
        },
    }
}

fn der(name: &'static str, vr: u32, of: u32) -> Variable {
    Variable {
        bounds: crate::Bounds::NONE,
        kind: Kind::Real {
            unit: Some("m/s"),
            start: None,
            derivative_of: Some(of),
        },
        ..real(name, vr, Local, Continuous, None, None)
    }
}

/// An Integer parameter with start value 4.
fn int(name: &'static str, vr: u32, v: Variability, description: &'static str) -> Variable {
    Variable {
        bounds: crate::Bounds::NONE,
        name,
        vr,
        causality: Parameter,
        variability: v,
        initial: None,
        description,
        kind: Kind::Integer { start: Some(4) },
    }
}

fn deps(vr: u32, on: &[u32]) -> Unknown {
    Unknown {
        vr,
        dependencies: Dependencies::On(on.to_vec()),
    }
}

static MODES: &[EnumerationType] = &[EnumerationType {
    name: "Method",
    items: &[
        ("Euler", 1, "explicit Euler"),
        ("RK4", 2, "classic Runge-Kutta"),
    ],
}];

/// A valid table: x' = v, v' = a(x, v, F, k), with an enumeration parameter and a
/// calculated parameter.
fn variables() -> Vec<Variable> {
    vec![
        real("x", 0, Output, Continuous, Some(Initial::Exact), Some(1.0)),
        real("v", 1, Output, Continuous, Some(Initial::Exact), Some(0.0)),
        der("der(x)", 2, 0),
        der("der(v)", 3, 1),
        real("k", 4, Parameter, Fixed, None, Some(4.0)),
        real("F", 5, Input, Continuous, None, Some(0.0)),
        real("omega", 6, CalculatedParameter, Fixed, None, None),
        Variable {
            bounds: crate::Bounds::NONE,
            kind: Kind::Enumeration {
                type_name: "Method",
                start: Some(2),
            },
            ..int("method", 0, Fixed, "integration method")
        },
        int("substeps", 1, Tunable, "RK4 substeps per step"),
        Variable {
            bounds: crate::Bounds::NONE,
            kind: Kind::Boolean { start: Some(false) },
            ..int("verbose", 0, Fixed, "log more")
        },
    ]
}

fn structure() -> ModelStructure {
    ModelStructure {
        outputs: vec![deps(0, &[0]), deps(1, &[1])],
        derivatives: vec![deps(2, &[1]), deps(3, &[0, 1, 5])],
        initial_unknowns: vec![deps(2, &[1]), deps(3, &[0, 1, 4, 5]), deps(6, &[4])],
    }
}

fn info_with(vars: Vec<Variable>, structure: ModelStructure) -> ModelInfo {
    ModelInfo {
        model_name: "Oscillator",
        model_identifier: "Oscillator",
        description: "test oscillator",
        author: "tests",
        version: "0.1",
        license: "MIT",
        model_exchange: true,
        directional_derivatives: false,
        n_states: 2,
        n_event_indicators: 0,
        variables: vars.leak(),
        enumerations: MODES,
        structure,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            tolerance: 1e-6,
            step_size: 1e-3,
        },
    }
}

fn valid() -> ModelInfo {
    info_with(variables(), structure())
}

/// `valid()` with variable `i` changed by `f`.
fn changed(i: usize, f: impl FnOnce(&mut Variable)) -> ModelInfo {
    let mut vars = variables();
    f(&mut vars[i]);
    info_with(vars, structure())
}

#[track_caller]
fn assert_problem(info: &ModelInfo, needle: &str) {
    let err = validate(info).expect_err("table should be rejected");
    assert!(
        err.problems.iter().any(|p| p.contains(needle)),
        "no problem containing {needle:?} in {:#?}",
        err.problems
    );
}

#[test]
fn the_fixture_is_valid() {
    validate(&valid()).unwrap();
}

#[test]
fn names_must_be_unique_and_structured() {
    assert_problem(
        &changed(1, |v| v.name = "x"),
        "variable name `x` is not unique",
    );
    assert_problem(&changed(1, |v| v.name = "2v"), "`2v` is not a legal name");
    assert_problem(
        &changed(1, |v| v.description = ""),
        "`v` has no description",
    );
    assert!(
        is_structured_name("der(q0_dot)")
            && is_structured_name("a.b[1,2].c")
            && is_structured_name("der(x,2)")
    );
    assert!(
        !is_structured_name("der(x") && !is_structured_name("a b") && !is_structured_name("x[]")
    );
}

#[test]
fn value_references_are_unique_per_base_type() {
    assert_problem(
        &changed(5, |v| v.vr = 4),
        "value reference 4 of `F` is also used by `k` (Real variables)",
    );
    // Enumerations share the Integer value references.
    let mut vars = variables();
    vars[8].vr = 0;
    assert_problem(
        &info_with(vars, structure()),
        "value reference 0 of `substeps` is also used by `method` (Integer",
    );
    // The same number in different base types is fine (the fixture has vr 0 thrice).
}

#[test]
fn start_values_required_and_forbidden() {
    let no_start = |v: &mut Variable| {
        v.kind = Kind::Real {
            unit: Some("m"),
            start: None,
            derivative_of: None,
        }
    };
    assert_problem(&changed(5, no_start), "`F` needs a start value");
    assert_problem(&changed(4, no_start), "`k` needs a start value");
    assert_problem(&changed(0, no_start), "`x` needs a start value");
    assert_problem(
        &changed(6, |v| {
            v.kind = Kind::Real {
                unit: None,
                start: Some(1.0),
                derivative_of: None,
            }
        }),
        "`omega` has initial=\"calculated\" and must not have a start",
    );
    assert_problem(
        &changed(2, |v| {
            v.kind = Kind::Real {
                unit: None,
                start: Some(1.0),
                derivative_of: Some(0),
            }
        }),
        "`der(x)` has initial=\"calculated\"",
    );
    assert_problem(
        &changed(4, |v| {
            v.kind = Kind::Real {
                unit: None,
                start: Some(f64::NAN),
                derivative_of: None,
            }
        }),
        "start value of `k` is not finite",
    );
    assert_problem(
        &changed(7, |v| {
            v.kind = Kind::Enumeration {
                type_name: "Method",
                start: Some(3),
            }
        }),
        "start value 3 of `method` is not an item",
    );
    assert_problem(
        &changed(7, |v| {
            v.kind = Kind::Enumeration {
                type_name: "Nope",
                start: Some(1),
            }
        }),
        "undeclared enumeration type `Nope`",
    );
}

#[test]
fn causality_variability_initial_combinations() {
    assert_problem(
        &changed(4, |v| v.variability = Continuous),
        "causality=\"parameter\" with variability=\"continuous\" is not allowed",
    );
    assert_problem(
        &changed(5, |v| v.variability = Fixed),
        "causality=\"input\" with variability=\"fixed\"",
    );
    assert_problem(
        &changed(5, |v| v.initial = Some(Initial::Exact)),
        "`F`: initial=\"exact\" is not allowed",
    );
    assert_problem(
        &changed(4, |v| v.initial = Some(Initial::Approx)),
        "`k`: initial=\"approx\" is not allowed",
    );
    assert_problem(
        &changed(6, |v| v.initial = Some(Initial::Exact)),
        "`omega`: initial=\"exact\" is not allowed",
    );
    assert_problem(
        &changed(6, |v| v.variability = Discrete),
        "causality=\"calculatedParameter\" with variability=\"discrete\"",
    );
    assert_problem(
        &changed(1, |v| v.variability = Fixed),
        "causality=\"output\" with variability=\"fixed\"",
    );
    assert_problem(
        &changed(8, |v| v.variability = Continuous),
        "`substeps` is not a Real and cannot have variability=\"continuous\"",
    );
    // A constant output with initial exact is allowed by the standard (case A).
    let mut vars = variables();
    vars.push(real("c", 7, Output, Constant, None, Some(3.0)));
    let mut st = structure();
    st.outputs.push(deps(7, &[]));
    validate(&info_with(vars, st)).unwrap();
}

#[test]
fn units_must_be_known() {
    assert_problem(
        &changed(0, |v| {
            v.kind = Kind::Real {
                unit: Some("furlong"),
                start: Some(1.0),
                derivative_of: None,
            }
        }),
        "unit `furlong` of `x`",
    );
}

#[test]
fn derivative_references() {
    assert_problem(
        &changed(2, |v| {
            v.kind = Kind::Real {
                unit: None,
                start: None,
                derivative_of: Some(42),
            }
        }),
        "`der(x)` is the derivative of Real vr 42, which does not exist",
    );
    assert_problem(
        &changed(2, |v| {
            v.kind = Kind::Real {
                unit: None,
                start: None,
                derivative_of: Some(4),
            }
        }),
        "is the derivative of `k`, which is not continuous",
    );
}

#[test]
fn model_structure_outputs() {
    let mut st = structure();
    st.outputs.pop();
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/Outputs is missing `v`",
    );
    let mut st = structure();
    st.outputs.push(deps(4, &[]));
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/Outputs must not list `k`",
    );
    let mut st = structure();
    st.outputs.push(deps(0, &[0]));
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/Outputs lists `x` twice",
    );
    let mut st = structure();
    st.outputs[0] = deps(99, &[]);
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/Outputs references Real vr 99",
    );
    let mut st = structure();
    st.outputs[0] = deps(0, &[4]);
    assert_problem(
        &info_with(variables(), st),
        "Outputs: `x` depends on `k`, which is not an input or a state",
    );
    assert_problem(
        &changed(9, |v| v.causality = Output),
        "output `verbose` is not a Real",
    );
}

#[test]
fn model_structure_derivatives_and_states() {
    let mut st = structure();
    st.derivatives.pop();
    assert_problem(
        &info_with(variables(), st.clone()),
        "ModelStructure/Derivatives is missing `der(v)`",
    );
    assert_problem(
        &info_with(variables(), st),
        "n_states = 2 but ModelStructure/Derivatives has 1 entries",
    );
    let mut st = structure();
    st.derivatives.push(deps(5, &[]));
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/Derivatives must not list `F`",
    );
    // A state that is the derivative of another state (v of x, initial exact): the
    // standard leaves it out of InitialUnknowns, fmusim expects it there, so it is refused.
    let mut vars = variables();
    vars[1].kind = Kind::Real {
        unit: Some("m/s"),
        start: Some(0.0),
        derivative_of: Some(0),
    };
    vars.remove(2);
    let st = ModelStructure {
        outputs: vec![deps(0, &[0]), deps(1, &[1])],
        derivatives: vec![deps(1, &[1]), deps(3, &[0, 1, 5])],
        initial_unknowns: vec![deps(3, &[0, 1, 4, 5]), deps(6, &[4])],
    };
    assert_problem(
        &info_with(vars, st),
        "derivative `v` of `x` has initial=\"exact\" (e.g. a state that is the derivative of \
            another): declare a variable `der(x)` with initial=\"calculated\" instead",
    );
    // Co-Simulation only: n_states is not checked.
    let mut info = valid();
    info.model_exchange = false;
    info.n_states = 0;
    validate(&info).unwrap();
}

#[test]
fn model_structure_initial_unknowns() {
    let mut st = structure();
    st.initial_unknowns.pop();
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/InitialUnknowns is missing `omega`",
    );
    let mut st = structure();
    st.initial_unknowns.push(deps(0, &[]));
    assert_problem(
        &info_with(variables(), st),
        "ModelStructure/InitialUnknowns must not list `x`",
    );
    let mut st = structure();
    st.initial_unknowns[2] = deps(6, &[2]);
    assert_problem(
        &info_with(variables(), st),
        "InitialUnknowns: `omega` depends on `der(x)`, which is not an input or a variable with \
            initial=\"exact\"",
    );
    // An output with initial calculated must be an initial unknown.
    let mut vars = variables();
    vars[1].initial = None;
    vars[1].kind = Kind::Real {
        unit: Some("m/s"),
        start: None,
        derivative_of: None,
    };
    assert_problem(
        &info_with(vars, structure()),
        "ModelStructure/InitialUnknowns is missing `v`",
    );
}

#[test]
fn identity_and_default_experiment() {
    let mut info = valid();
    info.model_identifier = "my-model";
    assert_problem(&info, "modelIdentifier `my-model` is not a C identifier");
    let mut info = valid();
    info.default_experiment.step_size = 0.0;
    assert_problem(&info, "DefaultExperiment needs");
    let err = validate(&info).unwrap_err().to_string();
    assert!(
        err.starts_with("invalid variable table of Oscillator: DefaultExperiment"),
        "{err}"
    );
}

#[test]
fn guid_is_deterministic_and_tracks_the_interface() {
    let g = guid(&valid());
    assert_eq!(g, guid(&valid()));
    assert_eq!(g.len(), 38);
    let b = g.as_bytes();
    assert!(b[0] == b'{' && b[37] == b'}' && [9, 14, 19, 24].iter().all(|&i| b[i] == b'-'));
    assert_ne!(
        g,
        guid(&changed(4, |v| v.kind = Kind::Real {
            unit: Some("m"),
            start: Some(4.5),
            derivative_of: None
        }))
    );
    assert_ne!(g, guid(&changed(4, |v| v.vr = 40)));
    assert_ne!(g, guid(&changed(4, |v| v.variability = Tunable)));
    let mut info = valid();
    info.version = "0.2";
    assert_ne!(g, guid(&info));
    let mut info = valid();
    info.directional_derivatives = true;
    assert_ne!(
        g,
        guid(&info),
        "the derivative capability is part of the interface"
    );
}

#[test]
fn xml_round_trip() {
    let info = valid();
    let xml = model_description_xml(&info).unwrap();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
    let parsed: schema::FmiModelDescription = quick_xml::de::from_str(&xml).unwrap();
    assert_eq!(parsed, model_description(&info).unwrap());

    // Spot checks of what the standard and importers look at.
    assert_eq!(parsed.fmiVersion, "2.0");
    assert_eq!(parsed.guid, guid(&info));
    let cs = parsed.CoSimulation.as_ref().unwrap();
    assert_eq!(cs.canHandleVariableCommunicationStepSize, Some(true));
    assert!(
        cs.canGetAndSetFMUstate && cs.canSerializeFMUstate && cs.canNotUseMemoryManagementFunctions
    );
    let me = parsed.ModelExchange.as_ref().unwrap();
    assert_eq!(
        (
            me.canHandleVariableCommunicationStepSize,
            me.completedIntegratorStepNotNeeded
        ),
        (None, Some(true))
    );
    let units: Vec<&str> = parsed
        .UnitDefinitions
        .as_ref()
        .unwrap()
        .Unit
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert_eq!(units, ["m", "m/s"]);
    let cats: Vec<&str> = parsed
        .LogCategories
        .as_ref()
        .unwrap()
        .Category
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(
        cats,
        LOG_CATEGORIES.iter().map(|c| c.name).collect::<Vec<_>>()
    );
    let vars = &parsed.ModelVariables.ScalarVariable;
    let schema::TypeElement::Real(der_v) = &vars[3].kind else {
        panic!("der(v) is a Real")
    };
    assert_eq!(der_v.derivative, Some(2), "1-based index of v");
    let st = &parsed.ModelStructure;
    let d = &st.Derivatives.as_ref().unwrap().Unknown[1];
    assert_eq!((d.index, d.dependencies.as_deref()), (4, Some("1 2 6")));
    let iu: Vec<usize> = st
        .InitialUnknowns
        .as_ref()
        .unwrap()
        .Unknown
        .iter()
        .map(|u| u.index)
        .collect();
    assert_eq!(iu, [3, 4, 7]);
    assert!(
        xml.contains("<Enumeration declaredType=\"Method\" start=\"2\"/>"),
        "{xml}"
    );
    assert!(
        xml.contains("<Unit name=\"m/s\">\n      <BaseUnit m=\"1\" s=\"-1\"/>"),
        "{xml}"
    );
}

#[test]
fn xml_writer_rejects_invalid_tables() {
    let info = changed(0, |v| {
        v.kind = Kind::Real {
            unit: Some("furlong"),
            start: Some(1.0),
            derivative_of: None,
        }
    });
    let err = model_description_xml(&info).unwrap_err();
    assert!(err.to_string().contains("unit `furlong` of `x`"));
}

#[test]
fn no_model_exchange_element_for_cs_only() {
    let mut info = valid();
    info.model_exchange = false;
    let xml = model_description_xml(&info).unwrap();
    assert!(!xml.contains("<ModelExchange") && xml.contains("<CoSimulation"));
}

#[test]
fn directional_derivative_flags_follow_the_table() {
    for provided in [false, true] {
        let mut info = valid();
        info.directional_derivatives = provided;
        let fmi2 = model_description(&info).unwrap();
        let interfaces2 = [fmi2.ModelExchange.unwrap(), fmi2.CoSimulation.unwrap()];
        for i in &interfaces2 {
            assert_eq!(i.providesDirectionalDerivative, provided);
        }
        let fmi3 = model_description3(&info).unwrap();
        for i in [fmi3.ModelExchange.unwrap(), fmi3.CoSimulation] {
            assert_eq!(
                (
                    i.providesDirectionalDerivatives,
                    i.providesAdjointDerivatives
                ),
                (provided, provided)
            );
        }
        let attribute = format!("providesDirectionalDerivative=\"{provided}\"");
        assert_eq!(
            model_description_xml(&info)
                .unwrap()
                .matches(&attribute)
                .count(),
            2,
            "both interface elements"
        );
        let xml3 = model_description3_xml(&info).unwrap();
        for name in [
            "providesDirectionalDerivatives",
            "providesAdjointDerivatives",
        ] {
            let attribute = format!("{name}=\"{provided}\"");
            assert_eq!(xml3.matches(&attribute).count(), 2, "{name}: {xml3}");
        }
    }
}

#[test]
fn bounds_say_what_is_wrong() {
    let positive = Bounds {
        min: Some(Bounds::POSITIVE),
        ..Bounds::NONE
    };
    assert_eq!(positive.violation(1e-300), None);
    assert_eq!(positive.violation(0.0).as_deref(), Some("must be > 0"));
    let unit = Bounds {
        min: Some(0.0),
        max: Some(1.0),
        ..Bounds::NONE
    };
    assert_eq!(unit.violation(1.5).as_deref(), Some("must be <= 1.0"));
    assert_eq!(unit.violation(-0.5).as_deref(), Some("must be >= 0.0"));
    assert_eq!(unit.text(), "in [0.0, 1.0]");
    let odd = Bounds {
        min: Some(1.0),
        odd: true,
        ..Bounds::NONE
    };
    assert_eq!(odd.violation(7.0), None);
    assert_eq!(odd.violation(8.0).as_deref(), Some("must be odd"));
    assert_eq!(odd.violation(-1.0).as_deref(), Some("must be >= 1.0"));
    assert_eq!(
        (odd.text(), positive.text()),
        ("odd, >= 1.0".into(), "> 0".into())
    );
}

#[test]
fn bounds_are_checked_against_the_start_and_written_as_min_max() {
    let k_positive = |v: &mut Variable| {
        v.bounds = Bounds {
            min: Some(5.0),
            ..Bounds::NONE
        }
    };
    assert_problem(
        &changed(4, k_positive),
        "start value 4 of `k` is out of bounds: it must be >= 5.0",
    );
    let odd_real = |v: &mut Variable| {
        v.bounds = Bounds {
            odd: true,
            ..Bounds::NONE
        }
    };
    assert_problem(&changed(4, odd_real), "oddness for Integers");
    let bounded = changed(4, |v| {
        v.bounds = Bounds {
            min: Some(1.0),
            max: Some(10.0),
            ..Bounds::NONE
        }
    });
    let xml2 = model_description_xml(&bounded).unwrap();
    let xml3 = model_description3_xml(&bounded).unwrap();
    for xml in [&xml2, &xml3] {
        assert!(xml.contains(r#"min="1" max="10""#), "{xml}");
    }
    assert_ne!(
        guid(&bounded),
        guid(&valid()),
        "the bounds are part of the interface"
    );
}
