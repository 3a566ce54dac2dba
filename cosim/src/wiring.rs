//! The connections of a system: every output of one member feeds the input of the same
//! name (and of a type exchanged by the same FMI call) of every other member. An input
//! nothing feeds is reported, and a unit that differs on the two sides is a warning.

use crate::description::{Causality, Description, Variable};

/// One connection: member `from`'s output variable index → member `to`'s input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Wire {
    /// The index of the sending member.
    pub from: usize,
    /// The index of the output among the sender's variables.
    pub output: usize,
    /// The index of the receiving member.
    pub to: usize,
    /// The index of the input among the receiver's variables.
    pub input: usize,
    /// The name on both sides.
    pub name: String,
}

/// The wires between the members, and what did not connect.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Wiring {
    /// Every connection, by sender in member order, then in the sender's variable order.
    pub wires: Vec<Wire>,
    /// Per member, the names of its inputs that no output feeds.
    pub unwired: Vec<Vec<String>>,
    /// Messages about names that match but do not connect (type), or connect with
    /// different units.
    pub warnings: Vec<String>,
}

impl Wiring {
    /// Wires the members (named `names`, described by `descriptions`) by equal names.
    pub fn by_name(names: &[&str], descriptions: &[&Description]) -> Self {
        let mut wiring = Self::default();
        for (from, d) in descriptions.iter().enumerate() {
            for (output, o) in d.variables.iter().enumerate() {
                if o.causality != Causality::Output {
                    continue;
                }
                for (to, r) in descriptions.iter().enumerate() {
                    if to == from {
                        continue;
                    }
                    if let Some(input) = input_named(r, &o.name) {
                        wiring.connect(names, (from, output, o), (to, input, &r.variables[input]));
                    }
                }
            }
        }
        let fed = |to: usize, name: &str| wiring.wires.iter().any(|w| w.to == to && w.name == name);
        wiring.unwired = descriptions
            .iter()
            .enumerate()
            .map(|(m, d)| {
                d.with_causality(Causality::Input)
                    .filter(|v| !fed(m, &v.name))
                    .map(|v| v.name.clone())
                    .collect()
            })
            .collect();
        wiring
    }

    fn connect(
        &mut self,
        names: &[&str],
        (from, output, o): (usize, usize, &Variable),
        (to, input, i): (usize, usize, &Variable),
    ) {
        if !o.kind.same_call(&i.kind) {
            self.warnings.push(format!(
                "{}: type {} -> {} (not wired)",
                o.name,
                o.kind.name(),
                i.kind.name()
            ));
            return;
        }
        if let (Some(uo), Some(ui)) = (&o.unit, &i.unit)
            && uo != ui
        {
            self.warnings.push(format!(
                "{}: unit {uo} ({}) -> {ui} ({})",
                o.name, names[from], names[to]
            ));
        }
        self.wires.push(Wire {
            from,
            output,
            to,
            input,
            name: o.name.clone(),
        });
    }
}

impl Wiring {
    /// The value references of the Real wires from member `from` to member `to`: the
    /// outputs of `from` and, in the same order, the inputs of `to` they feed.
    pub fn real_value_references(
        &self,
        descriptions: &[&Description],
        from: usize,
        to: usize,
    ) -> (Vec<u32>, Vec<u32>) {
        self.wires
            .iter()
            .filter(|w| w.from == from && w.to == to)
            .filter(|w| {
                descriptions[from].variables[w.output].kind == crate::description::Type::Real
            })
            .map(|w| {
                (
                    descriptions[from].variables[w.output].vr,
                    descriptions[to].variables[w.input].vr,
                )
            })
            .unzip()
    }
}

fn input_named(d: &Description, name: &str) -> Option<usize> {
    d.variables
        .iter()
        .position(|v| v.causality == Causality::Input && v.name == name)
}
