//! Variable access from the table: value-reference lookup per base type, and which
//! variables `fmi2Set*` may change in which state (FMI 2.0 section 2.2.7, the footnotes
//! of the state-machine tables).

use std::collections::HashMap;

use model_description::{BaseType, Causality, Initial, ModelInfo, Variability, Variable};

use crate::model::Interface;
use crate::state_machine::State;

/// The table's variables by `(base type, value reference)`.
#[derive(Debug)]
pub(crate) struct VariableIndex {
    by_ref: HashMap<(BaseType, u32), &'static Variable>,
}

impl VariableIndex {
    pub(crate) fn new(info: &ModelInfo) -> Self {
        Self {
            by_ref: info
                .variables
                .iter()
                .map(|v| ((v.kind.base_type(), v.vr), v))
                .collect(),
        }
    }

    /// The variable of base type `base` with value reference `vr`, or a message naming
    /// the reference (and its real type, if it exists with another one).
    pub(crate) fn get(&self, base: BaseType, vr: u32) -> Result<&'static Variable, String> {
        if let Some(v) = self.by_ref.get(&(base, vr)) {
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
            self.by_ref
                .get(&(b, vr))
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
            "only inputs and variables with initial=\"exact\" or \"approx\" can be set before \
                initialisation",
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
mod tests;
