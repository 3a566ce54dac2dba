//! Variable access from the table: value-reference lookup per base type, and which
//! variables `fmi2Set*` may change in which state (FMI 2.0 section 2.2.7, the footnotes
//! of the state-machine tables).

use model_description::{BaseType, Causality, Initial, ModelInfo, Variability, Variable};

use crate::model::Interface;
use crate::state_machine::State;

/// The table's variables sorted by `(base type, value reference)`, looked up by binary
/// search on one integer key (every `fmi2Get*`/`fmi2Set*` value goes through it: a few
/// integer comparisons instead of hashing).
#[derive(Debug)]
pub(crate) struct VariableIndex {
    keys: Vec<u64>,
    variables: Vec<&'static Variable>,
}

/// `(base type, vr)` as one integer, ordered like the pair.
fn key(base: BaseType, vr: u32) -> u64 {
    (base as u64) << 32 | u64::from(vr)
}

impl VariableIndex {
    pub(crate) fn new(info: &ModelInfo) -> Self {
        let mut by_key: Vec<_> = info
            .variables
            .iter()
            .map(|v| (key(v.kind.base_type(), v.vr), v))
            .collect();
        by_key.sort_by_key(|(k, _)| *k);
        let (keys, variables) = by_key.into_iter().unzip();
        Self { keys, variables }
    }

    fn find(&self, base: BaseType, vr: u32) -> Option<&'static Variable> {
        self.keys
            .binary_search(&key(base, vr))
            .ok()
            .map(|i| self.variables[i])
    }

    /// The variable of base type `base` with value reference `vr`, or a message naming
    /// the reference (and its real type, if it exists with another one).
    pub(crate) fn get(&self, base: BaseType, vr: u32) -> Result<&'static Variable, String> {
        if let Some(v) = self.find(base, vr) {
            return Ok(v);
        }
        let others: Vec<String> = [
            BaseType::Real,
            BaseType::Integer,
            BaseType::Boolean,
            BaseType::String,
        ]
        .into_iter()
        .filter_map(|b| {
            self.find(b, vr)
                .map(|v| format!("`{}` is {}", v.name, b.name()))
        })
        .collect();
        let hint = if others.is_empty() {
            String::new()
        } else {
            format!(" ({})", others.join(", "))
        };
        Err(format!(
            "unknown {} value reference {vr}{hint}",
            base.name()
        ))
    }
}

/// Whether `fmi2Set*` may change `var` in `state`; the error says why not.
///
/// - before `fmi2EnterInitializationMode`: variables with `initial` exact or approx, and inputs;
/// - in Initialization Mode: variables with `initial` exact, and inputs;
/// - after initialisation (Step Complete, Event Mode): inputs and tunable parameters;
/// - in Continuous-Time Mode: continuous inputs.
///
/// Constants, calculated parameters with `initial="calculated"` and outputs or locals
/// with `initial="calculated"` are never settable.
pub(crate) fn check_settable(
    var: &Variable,
    interface: Interface,
    state: State,
) -> Result<(), String> {
    let input = var.causality == Causality::Input;
    let initial = var.effective_initial();
    let tunable_parameter =
        var.causality == Causality::Parameter && var.variability == Variability::Tunable;
    let (ok, rule) = match state {
        _ if var.variability == Variability::Constant => (false, "constants are never settable"),
        State::Instantiated => (
            input || matches!(initial, Some(Initial::Exact | Initial::Approx)),
            "only inputs and variables with initial=\"exact\" or \"approx\" can be set before initialisation",
        ),
        State::InitializationMode => (
            input || initial == Some(Initial::Exact),
            "only inputs and variables with initial=\"exact\" can be set in Initialization Mode",
        ),
        State::ContinuousTimeMode => (
            input && var.variability == Variability::Continuous,
            "only continuous inputs can be set in Continuous-Time Mode",
        ),
        _ => (
            input || tunable_parameter,
            if interface == Interface::CoSimulation {
                "only inputs and tunable parameters can be set after fmi2ExitInitializationMode"
            } else {
                "only inputs and tunable parameters can be set in Event Mode"
            },
        ),
    };
    if ok {
        return Ok(());
    }
    let initial = initial.map_or(String::new(), |i| format!(", initial {}", i.as_str()));
    Err(format!(
        "cannot set `{}` ({} {}{initial}) in state {state:?}: {rule}",
        var.name,
        var.variability.as_str(),
        var.causality.as_str(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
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
            name: "x",
            vr: 1,
            causality,
            variability,
            initial,
            description: "x",
            kind,
        }
    }

    #[track_caller]
    fn settable(v: &Variable, interface: Interface, state: State) -> bool {
        check_settable(v, interface, state).is_ok()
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
        let msg = check_settable(&fixed, CS, StepComplete).unwrap_err();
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
        assert!(
            !settable(&state_output, CS, StepComplete) && !settable(&state_output, ME, EventMode)
        );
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
}
