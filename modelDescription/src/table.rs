//! The single source of truth a model crate declares: its variables and its identity.
//!
//! The same [`ModelInfo`] drives value-reference dispatch in `fmi2-export` and the
//! generated `modelDescription.xml`; nothing about a variable is written twice.

/// FMI 2.0 causality of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Settable before initialisation (fixed) or also during simulation (tunable).
    Parameter,
    /// Computed from parameters during initialisation; never settable.
    CalculatedParameter,
    /// Set by the environment.
    Input,
    /// Computed by the FMU.
    Output,
    /// Internal (e.g. a derivative `der(x)`).
    Local,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialisation.
    Fixed,
    /// Changes only at event instants.
    Tunable,
    /// Changes only at discrete instants.
    Discrete,
    /// Changes continuously.
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the initial value.
    Exact,
    /// The start value is a guess.
    Approx,
    /// Computed during initialisation.
    Calculated,
}

/// The type and type-specific attributes of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// `<Real>`.
    Real {
        /// Unit name, declared in `UnitDefinitions` (see [`crate::units`]).
        unit: Option<&'static str>,
        /// Start value (required for inputs, parameters and `initial="exact"`).
        start: Option<f64>,
        /// Value reference of the state this variable is the derivative of.
        derivative_of: Option<u32>,
    },
    /// `<Integer>`.
    Integer {
        /// Start value.
        start: Option<i32>,
    },
    /// `<Boolean>`.
    Boolean {
        /// Start value.
        start: Option<bool>,
    },
    /// `<Enumeration>` of a type declared in [`ModelInfo::enumerations`]; accessed as Integer.
    Enumeration {
        /// Name of the declared type.
        type_name: &'static str,
        /// Start value (the item's value).
        start: Option<i32>,
    },
}

/// One scalar variable of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Unique name (FMI structured naming, e.g. `q0` or `der(q0_dot)`).
    pub name: &'static str,
    /// Value reference; unique within the variable's base type.
    pub vr: u32,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial`, where the FMI 2.0 rules allow a choice; `None` writes no attribute.
    pub initial: Option<Initial>,
    /// Human-readable description (always given).
    pub description: &'static str,
    /// Type and type attributes.
    pub kind: Kind,
    /// The values it accepts beyond its type (Reals and Integers).
    pub bounds: Bounds,
}

/// The values a Real or Integer variable accepts beyond its type: FMI's `min` and `max`
/// (both description versions carry them) and oddness, which FMI cannot state. The
/// exporter (`fmi2-export`) checks them at every `Set` and names the variable; the start
/// value must satisfy them ([`crate::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The least value; [`Bounds::POSITIVE`] for a quantity that must be > 0.
    pub min: Option<f64>,
    /// The greatest value.
    pub max: Option<f64>,
    /// An Integer that must be odd.
    pub odd: bool,
}

impl Bounds {
    /// No bounds.
    pub const NONE: Self = Self {
        min: None,
        max: None,
        odd: false,
    };

    /// The `min` of a quantity that must be strictly positive: the smallest positive
    /// normal number (FMI's `min` is inclusive).
    pub const POSITIVE: f64 = f64::MIN_POSITIVE;

    /// Why `value` is out of bounds (`must be ...`), or `None` if it is within them.
    #[inline(always)]
    pub fn violation(&self, value: f64) -> Option<String> {
        let within = self.min.is_none_or(|min| value >= min)
            && self.max.is_none_or(|max| value <= max)
            && (!self.odd || value.rem_euclid(2.0) == 1.0);
        if within { None } else { self.why(value) }
    }

    #[cold]
    #[inline(never)]
    fn why(&self, value: f64) -> Option<String> {
        let strict = |min: f64| min == Self::POSITIVE;
        match (self.min, self.max) {
            (Some(min), _) if value < min && strict(min) => Some("must be > 0".into()),
            (Some(min), _) if value < min => Some(format!("must be >= {min:?}")),
            (_, Some(max)) if value > max => Some(format!("must be <= {max:?}")),
            _ if self.odd && value.rem_euclid(2.0) != 1.0 => Some("must be odd".into()),
            _ => None,
        }
    }

    /// The bounds in words, for documentation (`> 0`, `in [0, 1]`, `odd, >= 1`, ...).
    pub fn text(&self) -> String {
        let mut parts = Vec::new();
        if self.odd {
            parts.push("odd".to_owned());
        }
        match (self.min, self.max) {
            (Some(min), Some(max)) => parts.push(format!("in [{min:?}, {max:?}]")),
            (Some(min), None) if min == Self::POSITIVE => parts.push("> 0".into()),
            (Some(min), None) => parts.push(format!(">= {min:?}")),
            (None, Some(max)) => parts.push(format!("<= {max:?}")),
            (None, None) => {}
        }
        parts.join(", ")
    }
}

/// Builders for table entries:
/// `Variable::real("q0", 1, "base attitude").output(Initial::Exact).with_unit("rad")`.
impl Variable {
    /// A Real with this name, value reference and description; starts as a continuous
    /// local without unit or start value.
    pub const fn real(name: &'static str, vr: u32, description: &'static str) -> Self {
        Self {
            name,
            vr,
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: None,
            description,
            kind: Kind::Real {
                unit: None,
                start: None,
                derivative_of: None,
            },
            bounds: Bounds::NONE,
        }
    }

    /// A fixed parameter (`initial="exact"`) of any kind.
    const fn fixed_parameter(
        name: &'static str,
        vr: u32,
        kind: Kind,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            vr,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            description,
            kind,
            bounds: Bounds::NONE,
        }
    }

    /// An Enumeration of the declared type `type_name`, as a fixed parameter with this start item.
    pub const fn enumeration_parameter(
        name: &'static str,
        vr: u32,
        type_name: &'static str,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::fixed_parameter(
            name,
            vr,
            Kind::Enumeration {
                type_name,
                start: Some(start),
            },
            description,
        )
    }

    /// An Integer fixed parameter with this start value.
    pub const fn integer_parameter(
        name: &'static str,
        vr: u32,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::fixed_parameter(name, vr, Kind::Integer { start: Some(start) }, description)
    }

    /// A Boolean fixed parameter with this start value.
    pub const fn boolean_parameter(
        name: &'static str,
        vr: u32,
        start: bool,
        description: &'static str,
    ) -> Self {
        Self::fixed_parameter(name, vr, Kind::Boolean { start: Some(start) }, description)
    }

    /// Causality output (continuous) with this `initial`.
    pub const fn output(self, initial: Initial) -> Self {
        Self {
            causality: Causality::Output,
            initial: Some(initial),
            ..self
        }
    }

    /// Causality input (continuous).
    pub const fn input(self) -> Self {
        Self {
            causality: Causality::Input,
            initial: None,
            ..self
        }
    }

    /// A fixed parameter (`initial="exact"`).
    pub const fn parameter(self) -> Self {
        Self {
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            ..self
        }
    }

    /// A fixed calculatedParameter (`initial="calculated"`).
    pub const fn calculated_parameter(self) -> Self {
        Self {
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Calculated),
            ..self
        }
    }

    /// A local computed at initialisation and after (`initial="calculated"`).
    pub const fn calculated(self) -> Self {
        Self {
            initial: Some(Initial::Calculated),
            ..self
        }
    }

    /// Sets the unit of a Real (an empty string means none).
    pub const fn with_unit(mut self, unit: &'static str) -> Self {
        if let Kind::Real {
            start,
            derivative_of,
            ..
        } = self.kind
        {
            let unit = if unit.is_empty() { None } else { Some(unit) };
            self.kind = Kind::Real {
                unit,
                start,
                derivative_of,
            };
        }
        self
    }

    /// Sets the start value of a Real.
    pub const fn with_start(mut self, value: f64) -> Self {
        if let Kind::Real {
            unit,
            derivative_of,
            ..
        } = self.kind
        {
            self.kind = Kind::Real {
                unit,
                start: Some(value),
                derivative_of,
            };
        }
        self
    }

    /// Declares a Real the derivative of the Real `state`.
    pub const fn derivative(mut self, state: u32) -> Self {
        if let Kind::Real { unit, start, .. } = self.kind {
            self.kind = Kind::Real {
                unit,
                start,
                derivative_of: Some(state),
            };
        }
        self
    }
}

/// A declared enumeration type (`<TypeDefinitions><SimpleType><Enumeration>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumerationType {
    /// Type name, referenced by [`Kind::Enumeration::type_name`].
    pub name: &'static str,
    /// `(item name, value, description)`.
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// Which variables another depends on (ModelStructure), by value reference of Reals.
#[derive(Clone, Debug, PartialEq)]
pub enum Dependencies {
    /// No `dependencies` attribute: depends on all knowns.
    All,
    /// Depends on exactly these variables (may be empty).
    On(Vec<u32>),
}

/// One entry of `<Outputs>`, `<Derivatives>` or `<InitialUnknowns>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unknown {
    /// Value reference of the unknown (a Real).
    pub vr: u32,
    /// Its dependencies.
    pub dependencies: Dependencies,
}

/// The `<ModelStructure>` of a model.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ModelStructure {
    /// `<Outputs>`.
    pub outputs: Vec<Unknown>,
    /// `<Derivatives>`.
    pub derivatives: Vec<Unknown>,
    /// `<InitialUnknowns>`.
    pub initial_unknowns: Vec<Unknown>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    /// Start time (s).
    pub start_time: f64,
    /// Stop time (s).
    pub stop_time: f64,
    /// Relative tolerance.
    pub tolerance: f64,
    /// Suggested communication step (s).
    pub step_size: f64,
}

impl DefaultExperiment {
    /// From `start_time` to `stop_time` (s) with this relative tolerance and suggested
    /// communication step (s).
    pub const fn new(start_time: f64, stop_time: f64, tolerance: f64, step_size: f64) -> Self {
        Self {
            start_time,
            stop_time,
            tolerance,
            step_size,
        }
    }
}

/// Everything that identifies a model and its interface.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: &'static str,
    /// `modelIdentifier` (also the shared object's file name).
    pub model_identifier: &'static str,
    /// `description`.
    pub description: &'static str,
    /// `author`.
    pub author: &'static str,
    /// `version`.
    pub version: &'static str,
    /// `copyright` / `license` text.
    pub license: &'static str,
    /// Whether a `<ModelExchange>` element is written (and the FMU may be instantiated as ME).
    pub model_exchange: bool,
    /// Whether the FMU computes exact directional derivatives (FMI 2.0
    /// `providesDirectionalDerivative`, FMI 3.0 `providesDirectionalDerivatives` and
    /// `providesAdjointDerivatives`, on every interface element).
    pub directional_derivatives: bool,
    /// Number of continuous states (ME).
    pub n_states: usize,
    /// Number of event indicators (ME).
    pub n_event_indicators: usize,
    /// The variable table, in the order written to `<ModelVariables>`.
    pub variables: &'static [Variable],
    /// Enumeration types used by [`Kind::Enumeration`] variables.
    pub enumerations: &'static [EnumerationType],
    /// `<ModelStructure>`.
    pub structure: ModelStructure,
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
}

impl ModelInfo {
    /// The variable with this base type (Real for Real/… see [`Kind`]) and value reference.
    pub fn real(&self, vr: u32) -> Option<&'static Variable> {
        self.variables
            .iter()
            .find(|v| v.vr == vr && matches!(v.kind, Kind::Real { .. }))
    }

    /// The variable called `name` (names are unique).
    pub fn variable(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variable(name).map(|v| v.vr)
    }

    /// The Real variables, in table order.
    pub fn reals(&self) -> impl Iterator<Item = &'static Variable> + Clone {
        self.variables
            .iter()
            .filter(|v| matches!(v.kind, Kind::Real { .. }))
    }
}

/// The value reference of the independent variable `time` in FMI 3.0 (FMI 2.0 has none).
pub const FMI3_TIME_VR: u32 = 0;

impl ModelInfo {
    /// The FMI 3.0 value reference of `v`, a variable of this table. FMI 3.0 wants value
    /// references unique over all variables (FMI 2.0: per base type), so they are the
    /// FMI 2.0 ones shifted past `time` ([`FMI3_TIME_VR`]) and the base types before:
    /// Reals (Float64) from 1, then Integers and Enumerations, then Booleans.
    pub fn fmi3_vr(&self, v: &Variable) -> u32 {
        let count = |base: crate::BaseType| {
            self.variables
                .iter()
                .filter(|w| w.kind.base_type() == base)
                .count() as u32
        };
        use crate::BaseType as B;
        let offset = match v.kind.base_type() {
            B::Real => 1,
            B::Integer => 1 + count(B::Real),
            B::Boolean | B::String => 1 + count(B::Real) + count(B::Integer),
        };
        offset + v.vr
    }

    /// The variable with FMI 3.0 value reference `vr` ([`ModelInfo::fmi3_vr`]); `None`
    /// for `time` and unknown references.
    pub fn fmi3_variable(&self, vr: u32) -> Option<&'static Variable> {
        self.variables.iter().find(|v| self.fmi3_vr(v) == vr)
    }
}
