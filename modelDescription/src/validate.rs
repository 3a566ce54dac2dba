//! [`validate`]: the FMI 2.0 rules a variable table can break, checked before any XML is
//! written and when an FMU is instantiated.

use std::collections::{BTreeSet, HashMap, HashSet};

use crate::rules::{BaseType, initial_rule};
use crate::{
    Bounds, Causality, Dependencies, Initial, Kind, ModelInfo, Unknown, Variability, Variable,
    units,
};

/// Everything wrong with a [`ModelInfo`], one sentence per problem, each naming the
/// variable (or element) concerned.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("invalid variable table of {model}: {}", .problems.join("; "))]
pub struct DescriptionError {
    /// The model identifier of the table.
    pub model: String,
    /// The problems found.
    pub problems: Vec<String>,
}

/// Check `info` against the FMI 2.0 rules: unique names and value references (per base
/// type), the causality/variability/initial table, required and forbidden start values,
/// known units, derivative references, enumeration types, `<ModelStructure>`
/// completeness (Outputs, Derivatives, InitialUnknowns and their dependencies), the
/// number of states (Model Exchange) and the default experiment.
pub fn validate(info: &ModelInfo) -> Result<(), DescriptionError> {
    let mut v = Validator {
        info,
        problems: Vec::new(),
    };
    v.identity();
    v.enumerations();
    v.variables();
    v.structure();
    v.default_experiment();
    if v.problems.is_empty() {
        Ok(())
    } else {
        Err(DescriptionError {
            model: info.model_identifier.to_owned(),
            problems: v.problems,
        })
    }
}

struct Validator<'a> {
    info: &'a ModelInfo,
    problems: Vec<String>,
}

impl Validator<'_> {
    fn problem(&mut self, p: String) {
        self.problems.push(p);
    }

    fn identity(&mut self) {
        let id = self.info.model_identifier;
        let c_identifier = id
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !c_identifier {
            self.problem(format!("modelIdentifier `{id}` is not a C identifier"));
        }
        if self.info.model_name.is_empty() {
            self.problem("modelName is empty".into());
        }
    }

    fn enumerations(&mut self) {
        let mut names = HashSet::new();
        for e in self.info.enumerations {
            if !names.insert(e.name) {
                self.problem(format!("enumeration type `{}` is declared twice", e.name));
            }
            if e.items.is_empty() {
                self.problem(format!("enumeration type `{}` has no items", e.name));
            }
            for (i, (name, value, _)) in e.items.iter().enumerate() {
                if e.items[..i].iter().any(|(n, v, _)| n == name || v == value) {
                    self.problem(format!(
                        "enumeration type `{}`: item `{name}` = {value} repeats a name or value",
                        e.name
                    ));
                }
            }
        }
    }

    fn variables(&mut self) {
        let mut names = HashSet::new();
        let mut vrs = HashMap::new();
        for var in self.info.variables {
            if !names.insert(var.name) {
                self.problem(format!("variable name `{}` is not unique", var.name));
            }
            if let Some(other) = vrs.insert((var.kind.base_type(), var.vr), var.name) {
                self.problem(format!(
                    "value reference {} of `{}` is also used by `{other}` ({} variables)",
                    var.vr,
                    var.name,
                    var.kind.base_type().name()
                ));
            }
            self.variable(var);
        }
    }

    fn variable(&mut self, var: &Variable) {
        let n = var.name;
        if !is_structured_name(n) {
            self.problem(format!(
                "`{n}` is not a legal name for variableNamingConvention=\"structured\""
            ));
        }
        if var.description.is_empty() {
            self.problem(format!("variable `{n}` has no description"));
        }
        self.combination(var);
        self.start(var);
        self.bounds(var);
        if var.variability == Variability::Continuous && var.kind.base_type() != BaseType::Real {
            self.problem(format!(
                "`{n}` is not a Real and cannot have variability=\"continuous\""
            ));
        }
        if let Some(unit) = var.unit()
            && units::base_units(unit).is_none()
        {
            self.problem(format!(
                "unit `{unit}` of `{n}` is not in model_description::units::UNITS"
            ));
        }
        if let Some(state) = var.derivative_of() {
            match self.info.real(state) {
                None => self.problem(format!(
                    "`{n}` is the derivative of Real vr {state}, which does not exist"
                )),
                Some(s) if s.variability != Variability::Continuous => self.problem(format!(
                    "`{n}` is the derivative of `{}`, which is not continuous",
                    s.name
                )),
                Some(_) if var.variability != Variability::Continuous => self.problem(format!(
                    "derivative `{n}` must have variability=\"continuous\""
                )),
                // FMI 2.0 section 2.2.8 lists state derivatives under InitialUnknowns only
                // when their initial is approx or calculated, and fmusim (the standard's
                // reference simulator) expects every one of <Derivatives> there: only a
                // derivative that is not initial="exact" satisfies both readings.
                Some(s) if var.effective_initial() == Some(Initial::Exact) => {
                    self.problem(format!(
                        "derivative `{n}` of `{}` has initial=\"exact\" (e.g. a state that is \
                            the derivative of another): declare a variable `der({})` with \
                            initial=\"calculated\" instead",
                        s.name, s.name
                    ))
                }
                Some(_) => {}
            }
        }
        if let Kind::Enumeration { type_name, start } = var.kind {
            match self.info.enumerations.iter().find(|e| e.name == type_name) {
                None => self.problem(format!(
                    "`{n}` has the undeclared enumeration type `{type_name}`"
                )),
                Some(e) => {
                    if let Some(s) = start.filter(|s| !e.items.iter().any(|(_, v, _)| v == s)) {
                        self.problem(format!(
                            "start value {s} of `{n}` is not an item of `{type_name}`"
                        ));
                    }
                }
            }
        }
    }

    fn combination(&mut self, var: &Variable) {
        let (n, c, v) = (var.name, var.causality.as_str(), var.variability.as_str());
        match initial_rule(var.causality, var.variability) {
            None => self.problem(format!(
                "`{n}`: causality=\"{c}\" with variability=\"{v}\" is \
                not allowed"
            )),
            Some(rule) => match var.initial {
                Some(i) if !rule.allowed.contains(&i) => self.problem(format!(
                    "`{n}`: initial=\"{}\" is not allowed with causality=\"{c}\" and \
                        variability=\"{v}\"",
                    i.as_str()
                )),
                _ => {}
            },
        }
    }

    fn start(&mut self, var: &Variable) {
        let n = var.name;
        let has = var.kind.has_start();
        if var.start_required() && !has {
            self.problem(format!(
                "`{n}` needs a start value (input, parameter or initial exact/approx)"
            ));
        }
        if var.effective_initial() == Some(Initial::Calculated) && has {
            self.problem(format!(
                "`{n}` has initial=\"calculated\" and must not have a start value"
            ));
        }
        if let Kind::Real { start: Some(s), .. } = var.kind
            && !s.is_finite()
        {
            self.problem(format!("start value of `{n}` is not finite"));
        }
    }

    /// Bounds only on Reals and Integers (oddness on Integers), min <= max, and a start
    /// value within them.
    fn bounds(&mut self, var: &Variable) {
        let (n, b) = (var.name, var.bounds);
        if b == Bounds::NONE {
            return;
        }
        let start = match var.kind {
            Kind::Real { start, .. } if !b.odd => start,
            Kind::Integer { start } => start.map(f64::from),
            _ => {
                return self.problem(format!(
                    "`{n}`: bounds ({}) are for Reals and Integers, oddness for Integers",
                    b.text()
                ));
            }
        };
        if let (Some(min), Some(max)) = (b.min, b.max)
            && min > max
        {
            self.problem(format!("`{n}`: min {min} > max {max}"));
        }
        if let Some(why) = start.and_then(|s| b.violation(s).map(|w| (s, w))) {
            self.problem(format!(
                "start value {} of `{n}` is out of bounds: it {}",
                why.0, why.1
            ));
        }
    }

    /// The table variable behind a ModelStructure entry (a Real), reporting a missing one.
    fn real(&mut self, list: &str, vr: u32) -> Option<&'static Variable> {
        let found = self.info.real(vr);
        if found.is_none() {
            self.problem(format!(
                "ModelStructure/{list} references Real vr {vr}, which does not exist"
            ));
        }
        found
    }

    fn structure(&mut self) {
        let info = self.info;
        let s = &info.structure;
        let states: HashSet<u32> = info
            .variables
            .iter()
            .filter_map(Variable::derivative_of)
            .collect();
        let is_state =
            |var: &Variable| var.kind.base_type() == BaseType::Real && states.contains(&var.vr);

        // ModelStructure lists outputs and calculated parameters, and Unknown refers to Reals.
        let listed = |v: &&Variable| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        };
        for var in info
            .variables
            .iter()
            .filter(listed)
            .filter(|v| v.kind.base_type() != BaseType::Real)
        {
            let c = var.causality.as_str();
            self.problem(format!(
                "{c} `{}` is not a Real; ModelStructure supports Reals only",
                var.name
            ));
        }

        // Outputs: exactly the causality="output" variables.
        let expected: BTreeSet<u32> = info
            .reals()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.vr)
            .collect();
        self.exact_set("Outputs", &s.outputs, &expected);
        let outputs_or_derivatives = s
            .outputs
            .iter()
            .map(|u| ("Outputs", u))
            .chain(s.derivatives.iter().map(|u| ("Derivatives", u)));
        for (list, u) in outputs_or_derivatives {
            self.dependencies(
                list,
                u,
                |d| d.causality == Causality::Input || is_state(d),
                "an input or a state",
            );
        }

        // Derivatives: exactly the Reals with a `derivative_of`.
        let derivatives: BTreeSet<u32> = info
            .variables
            .iter()
            .filter(|v| v.derivative_of().is_some())
            .map(|v| v.vr)
            .collect();
        self.exact_set("Derivatives", &s.derivatives, &derivatives);
        if info.model_exchange && info.n_states != s.derivatives.len() {
            self.problem(format!(
                "n_states = {} but ModelStructure/Derivatives has {} entries",
                info.n_states,
                s.derivatives.len()
            ));
        }

        // InitialUnknowns: outputs and states/derivatives with initial approx/calculated,
        // and calculated parameters (FMI 2.0 section 2.2.8).
        let approx_or_calc = |v: &Variable| {
            matches!(
                v.effective_initial(),
                Some(Initial::Approx | Initial::Calculated)
            )
        };
        let expected: BTreeSet<u32> = info
            .reals()
            .filter(|v| {
                v.causality == Causality::CalculatedParameter
                    || approx_or_calc(v)
                        && (v.causality == Causality::Output
                            || is_state(v)
                            || v.derivative_of().is_some())
            })
            .map(|v| v.vr)
            .collect();
        self.exact_set("InitialUnknowns", &s.initial_unknowns, &expected);
        for u in &s.initial_unknowns {
            let known = |d: &Variable| {
                d.causality == Causality::Input || d.effective_initial() == Some(Initial::Exact)
            };
            self.dependencies(
                "InitialUnknowns",
                u,
                known,
                "an input or a variable with initial=\"exact\"",
            );
        }
    }

    /// `list` must reference each vr of `expected` exactly once, and nothing else.
    fn exact_set(&mut self, list: &str, unknowns: &[Unknown], expected: &BTreeSet<u32>) {
        let mut seen = BTreeSet::new();
        for u in unknowns {
            if self.real(list, u.vr).is_none() {
                continue;
            }
            if !seen.insert(u.vr) {
                self.problem(format!(
                    "ModelStructure/{list} lists `{}` twice",
                    self.name(u.vr)
                ));
            } else if !expected.contains(&u.vr) {
                self.problem(format!(
                    "ModelStructure/{list} must not list `{}`",
                    self.name(u.vr)
                ));
            }
        }
        for vr in expected.difference(&seen) {
            self.problem(format!(
                "ModelStructure/{list} is missing `{}`",
                self.name(*vr)
            ));
        }
    }

    fn dependencies(
        &mut self,
        list: &str,
        u: &Unknown,
        allowed: impl Fn(&Variable) -> bool,
        what: &str,
    ) {
        let Dependencies::On(deps) = &u.dependencies else {
            return;
        };
        for &d in deps {
            if let Some(dep) = self.real(list, d)
                && !allowed(dep)
            {
                self.problem(format!(
                    "ModelStructure/{list}: `{}` depends on `{}`, which is not {what}",
                    self.name(u.vr),
                    dep.name
                ));
            }
        }
    }

    fn name(&self, real_vr: u32) -> &'static str {
        self.info.real(real_vr).map_or("?", |v| v.name)
    }

    fn default_experiment(&mut self) {
        let e = self.info.default_experiment;
        let finite = [e.start_time, e.stop_time, e.tolerance, e.step_size]
            .iter()
            .all(|x| x.is_finite());
        if !finite || e.start_time >= e.stop_time || e.tolerance <= 0.0 || e.step_size <= 0.0 {
            self.problem(format!(
                "DefaultExperiment needs finite startTime < stopTime and positive tolerance and \
                    stepSize, got {e:?}"
            ));
        }
    }
}

/// The FMI 2.0 `structured` naming convention without quoted names: `der(` name (`,` n)?
/// `)` or a `.`-separated list of identifiers, each with optional `[i,j]` indices.
pub fn is_structured_name(name: &str) -> bool {
    if let Some(inner) = name.strip_prefix("der(").and_then(|s| s.strip_suffix(')')) {
        let (ident, order) = inner.split_once(',').unwrap_or((inner, "1"));
        let order = order.trim();
        return is_identifier(ident)
            && !order.is_empty()
            && order.bytes().all(|b| b.is_ascii_digit());
    }
    is_identifier(name)
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && s.split('.').all(|part| {
            let (bname, indices) = part.split_once('[').unwrap_or((part, ""));
            let bname_ok = bname
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && bname.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            let indices_ok = indices.is_empty()
                || indices.strip_suffix(']').is_some_and(|list| {
                    list.split(',').all(|i| {
                        !i.trim().is_empty() && i.trim().bytes().all(|b| b.is_ascii_digit())
                    })
                });
            bname_ok && indices_ok
        })
}
