//! Variable access from the table: value-reference lookup per base type, and which
//! variables `fmi2Set*` may change in which state (FMI 2.0 section 2.2.7, the footnotes
//! of the state-machine tables).

use std::collections::HashMap;

use model_description::{BaseType, Causality, Initial, ModelInfo, Variability, Variable};

use crate::model::Interface;
use crate::state_machine::State;

/// The table's variables by `(base type, value reference)`. Every value of every
/// `fmi2Get*`/`fmi2Set*` call is looked up here, so value references below
/// [`DENSE_LIMIT`] (all of this workspace's) index a vector per base type directly; any
/// others are found in a map. Each entry also holds [`check_settable`]'s verdict for every
/// interface and state, so that a set checks one bit.
#[derive(Debug)]
pub(crate) struct VariableIndex {
    /// `dense[base][vr]`, for `vr < DENSE_LIMIT`.
    dense: [Vec<Option<Entry>>; 4],
    /// The variables with larger value references.
    sparse: HashMap<(BaseType, u32), Entry>,
}

/// Value references up to this bound are looked up by indexing (a table of at most this
/// many slots per base type).
pub(crate) const DENSE_LIMIT: u32 = 1 << 12;

/// A variable and the states in which `fmi2Set*` may change it: bit `state as u32` of
/// `settable[interface as usize]`.
#[derive(Clone, Copy, Debug)]
struct Entry {
    var: &'static Variable,
    settable: [u16; 2],
}

impl Entry {
    fn new(var: &'static Variable) -> Self {
        let settable = [Interface::CoSimulation, Interface::ModelExchange].map(|interface| {
            State::ALL
                .iter()
                .filter(|&&s| check_settable(var, interface, s).is_ok())
                .fold(0, |mask, &s| mask | 1 << s as u32)
        });
        Self { var, settable }
    }
}

impl VariableIndex {
    pub(crate) fn new(info: &ModelInfo) -> Self {
        Self::of(info.variables)
    }

    fn of(variables: &'static [Variable]) -> Self {
        let mut index = Self {
            dense: Default::default(),
            sparse: HashMap::new(),
        };
        for v in variables {
            let (base, entry) = (v.kind.base_type(), Entry::new(v));
            if v.vr < DENSE_LIMIT {
                let slots = &mut index.dense[base as usize];
                if slots.len() <= v.vr as usize {
                    slots.resize(v.vr as usize + 1, None);
                }
                slots[v.vr as usize] = Some(entry);
            } else {
                index.sparse.insert((base, v.vr), entry);
            }
        }
        index
    }

    fn entry(&self, base: BaseType, vr: u32) -> Option<Entry> {
        match self.dense[base as usize].get(vr as usize) {
            Some(slot) => *slot,
            None if vr < DENSE_LIMIT => None,
            None => self.sparse.get(&(base, vr)).copied(),
        }
    }

    fn find(&self, base: BaseType, vr: u32) -> Option<&'static Variable> {
        self.entry(base, vr).map(|e| e.var)
    }

    /// [`Self::get`] for `fmi2Set*` in `state` of `interface`: also the message of
    /// [`check_settable`] if the variable may not be set there.
    pub(crate) fn get_settable(
        &self,
        base: BaseType,
        vr: u32,
        interface: Interface,
        state: State,
    ) -> Result<&'static Variable, String> {
        match self.entry(base, vr) {
            Some(e) if e.settable[interface as usize] & 1 << state as u32 != 0 => Ok(e.var),
            Some(e) => check_settable(e.var, interface, state).map(|()| e.var),
            None => self.get(base, vr),
        }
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

    #[test]
    fn value_references_are_found_below_and_above_the_dense_limit() {
        let table: &'static [Variable] = Box::leak(Box::new([
            Variable {
                vr: 3,
                ..var(Input, Variability::Continuous, None)
            },
            Variable {
                vr: DENSE_LIMIT + 7,
                ..var(Output, Variability::Continuous, None)
            },
            Variable {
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
                    let expected = check_settable(v, interface, state).is_ok();
                    assert_eq!(found.is_ok(), expected, "{i} {interface:?} {state:?}");
                }
            }
        }
        let refused = index.get_settable(BaseType::Boolean, 3, CS, StepComplete);
        assert_eq!(
            refused,
            Err(check_settable(&table[2], CS, StepComplete).unwrap_err())
        );
        let err = index.get(BaseType::Integer, 3).unwrap_err();
        assert!(
            err.contains("unknown Integer value reference 3") && err.contains("is Real"),
            "{err}"
        );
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
