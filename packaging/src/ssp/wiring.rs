//! What the system connects and parameterises, computed from the components' variable
//! tables: every output to the input of the same name, every parameter at its start value.

use super::*;

/// One FMU of the system.
#[derive(Clone, Copy, Debug)]
pub struct Component<'a> {
    /// The element name in the system (`plant`, `controller`).
    pub name: &'a str,
    /// The FMU's variable table.
    pub info: &'a ModelInfo,
}

impl Component<'_> {
    /// The FMU's path inside the archive: `resources/<modelIdentifier>.fmu`.
    pub fn source(&self) -> String {
        format!("resources/{}.fmu", self.info.model_identifier)
    }
}

/// One connection: output `name` of `from` feeds the input `name` of `to`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Connection {
    /// Element name of the component whose output it is.
    pub from: String,
    /// Element name of the component whose input it is.
    pub to: String,
    /// The variable name (the same on both sides).
    pub name: &'static str,
}

/// The wiring rule: every output of a component feeds the input of the same name of
/// every other component. Both must have the same base type and unit, and no input may
/// be fed twice; otherwise the error names the variable. Ordered by source component,
/// then by the source's variable table.
pub fn connections(components: &[Component]) -> Result<Vec<Connection>, String> {
    let mut fed: BTreeMap<(&str, &str), &str> = BTreeMap::new();
    let mut out = Vec::new();
    for from in components {
        for output in outputs(from.info) {
            for to in components.iter().filter(|c| c.name != from.name) {
                let Some(input) = to
                    .info
                    .variables
                    .iter()
                    .find(|v| v.name == output.name && v.causality == Causality::Input)
                else {
                    continue;
                };
                if output.kind.base_type() != input.kind.base_type() {
                    return Err(format!(
                        "{}.{} is {} but {}.{} is {}",
                        from.name,
                        output.name,
                        output.kind.base_type().name(),
                        to.name,
                        input.name,
                        input.kind.base_type().name()
                    ));
                }
                if output.unit() != input.unit() {
                    return Err(format!(
                        "{}.{} has unit {:?} but {}.{} has unit {:?}",
                        from.name,
                        output.name,
                        output.unit(),
                        to.name,
                        input.name,
                        input.unit()
                    ));
                }
                if let Some(other) = fed.insert((to.name, input.name), from.name) {
                    return Err(format!(
                        "{}.{} would be fed by both {other} and {}",
                        to.name, input.name, from.name
                    ));
                }
                out.push(Connection {
                    from: from.name.to_owned(),
                    to: to.name.to_owned(),
                    name: output.name,
                });
            }
        }
    }
    Ok(out)
}

fn outputs(info: &ModelInfo) -> impl Iterator<Item = &'static Variable> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
}

/// A parameter value of the `.ssv`.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `ssv:Real`, with the variable's unit.
    Real(f64, Option<&'static str>),
    /// `ssv:Integer` (Integer variables, and Enumerations by item value).
    Integer(i32),
    /// `ssv:Boolean`.
    Boolean(bool),
}

/// The parameters of a variable table (causality `parameter`) with their start values.
pub fn parameters(info: &ModelInfo) -> Vec<(&'static str, Value)> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| {
            let value = match v.kind {
                Kind::Real { unit, start, .. } => Value::Real(start?, unit),
                Kind::Integer { start } | Kind::Enumeration { start, .. } => Value::Integer(start?),
                Kind::Boolean { start } => Value::Boolean(start?),
            };
            Some((v.name, value))
        })
        .collect()
}
