//! The FMI 2.0 rules that follow from a variable's declaration: its base type, the
//! allowed and default `initial` for its causality and variability (FMI 2.0 section
//! 2.2.7, the table of combinations), and whether it carries a start value.
//!
//! Both [`crate::validate`] and the variable-access checks of `fmi2-export` use these, so
//! the XML and the binary apply the same reading of the standard.

use crate::{Causality, Initial, Kind, Variability, Variable};

/// The base type that selects the `fmi2Get/Set*` function family; value references are
/// unique per base type. Enumerations are accessed as Integer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BaseType {
    /// `fmi2GetReal` / `fmi2SetReal`.
    Real,
    /// `fmi2GetInteger` / `fmi2SetInteger` (Integer and Enumeration variables).
    Integer,
    /// `fmi2GetBoolean` / `fmi2SetBoolean`.
    Boolean,
    /// `fmi2GetString` / `fmi2SetString` (no table variable has this type).
    String,
}

impl BaseType {
    /// The name used in messages (`Real`, `Integer`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }
}

impl Kind {
    /// The base type this kind is accessed with.
    pub fn base_type(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
        }
    }

    /// Whether a start value is given.
    pub fn has_start(&self) -> bool {
        match self {
            Kind::Real { start, .. } => start.is_some(),
            Kind::Integer { start } | Kind::Enumeration { start, .. } => start.is_some(),
            Kind::Boolean { start } => start.is_some(),
        }
    }
}

impl Causality {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
        }
    }
}

impl Variability {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

impl Initial {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

/// What FMI 2.0 allows for `initial` on a valid causality/variability combination.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InitialRule {
    /// The value when the attribute is absent; `None` for inputs, which have no
    /// `initial` (and always a start value).
    pub default: Option<Initial>,
    /// The values that may be written.
    pub allowed: &'static [Initial],
}

/// The FMI 2.0 table of causality × variability (section 2.2.7): `None` if the
/// combination is not allowed, else the rule for `initial` (cases A–D of the standard).
pub fn initial_rule(causality: Causality, variability: Variability) -> Option<InitialRule> {
    use Causality as C;
    use Initial::{Approx, Calculated, Exact};
    use Variability as V;
    // (A) only exact; (B) approx or calculated; (C) any; (D) input: no initial.
    const A: InitialRule = InitialRule {
        default: Some(Exact),
        allowed: &[Exact],
    };
    const B: InitialRule = InitialRule {
        default: Some(Calculated),
        allowed: &[Approx, Calculated],
    };
    const CC: InitialRule = InitialRule {
        default: Some(Calculated),
        allowed: &[Exact, Approx, Calculated],
    };
    const D: InitialRule = InitialRule {
        default: None,
        allowed: &[],
    };
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) => Some(A),
        (C::Parameter, V::Fixed | V::Tunable) => Some(A),
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => Some(B),
        (C::Output | C::Local, V::Discrete | V::Continuous) => Some(CC),
        (C::Input, V::Discrete | V::Continuous) => Some(D),
        _ => None,
    }
}

impl Variable {
    /// The `initial` in force: the declared one, else the standard's default; `None` for
    /// inputs and for combinations the standard forbids.
    pub fn effective_initial(&self) -> Option<Initial> {
        let rule = initial_rule(self.causality, self.variability)?;
        rule.default.and(self.initial.or(rule.default))
    }

    /// Whether FMI 2.0 requires a start value (inputs, `initial` exact or approx).
    pub fn start_required(&self) -> bool {
        self.causality == Causality::Input
            || matches!(
                self.effective_initial(),
                Some(Initial::Exact | Initial::Approx)
            )
    }

    /// The value reference of the state this Real is the derivative of, if any.
    pub fn derivative_of(&self) -> Option<u32> {
        match self.kind {
            Kind::Real { derivative_of, .. } => derivative_of,
            _ => None,
        }
    }

    /// The unit, for Reals that have one.
    pub fn unit(&self) -> Option<&'static str> {
        match self.kind {
            Kind::Real { unit, .. } => unit,
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Causality as C;
    use Variability as V;

    #[test]
    fn table_of_combinations() {
        let valid = |c, v| initial_rule(c, v).is_some();
        // Invalid cells of the standard's table.
        assert!(!valid(C::Parameter, V::Constant));
        assert!(!valid(C::Parameter, V::Continuous));
        assert!(!valid(C::CalculatedParameter, V::Discrete));
        assert!(!valid(C::Input, V::Constant));
        assert!(!valid(C::Input, V::Fixed));
        assert!(!valid(C::Output, V::Fixed));
        assert!(!valid(C::Output, V::Tunable));
        // Valid ones and their defaults.
        assert_eq!(
            initial_rule(C::Parameter, V::Tunable).unwrap().default,
            Some(Initial::Exact)
        );
        assert_eq!(
            initial_rule(C::CalculatedParameter, V::Fixed)
                .unwrap()
                .default,
            Some(Initial::Calculated)
        );
        assert_eq!(
            initial_rule(C::Output, V::Continuous)
                .unwrap()
                .allowed
                .len(),
            3
        );
        assert_eq!(initial_rule(C::Input, V::Continuous).unwrap().default, None);
        assert_eq!(
            initial_rule(C::Output, V::Constant).unwrap().allowed,
            &[Initial::Exact]
        );
    }

    #[test]
    fn effective_initial_and_start() {
        let v = |causality, variability, initial| Variable {
            bounds: crate::Bounds::NONE,
            name: "x",
            vr: 0,
            causality,
            variability,
            initial,
            description: "x",
            kind: Kind::Real {
                unit: None,
                start: Some(1.0),
                derivative_of: None,
            },
        };
        assert_eq!(
            v(C::Output, V::Continuous, None).effective_initial(),
            Some(Initial::Calculated)
        );
        assert_eq!(
            v(C::Output, V::Continuous, Some(Initial::Exact)).effective_initial(),
            Some(Initial::Exact)
        );
        assert_eq!(v(C::Input, V::Continuous, None).effective_initial(), None);
        assert!(v(C::Input, V::Continuous, None).start_required());
        assert!(v(C::Parameter, V::Fixed, None).start_required());
        assert!(!v(C::Local, V::Continuous, None).start_required());
        assert!(v(C::Local, V::Continuous, Some(Initial::Approx)).start_required());
    }
}
