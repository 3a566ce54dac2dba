//! One declaration per variable.
//!
//! A model declares each of its variables once, as a row of a [`Table`]: its FMI
//! attributes ([`Decl`]: name, causality, variability, initial, unit, description, what
//! it depends on, what it is the derivative of) and where its value lives in the model
//! ([`Access`]). Everything else follows from the rows:
//!
//! - **value references**: a row's position among the rows of its base type (Real,
//!   Integer/Enumeration, Boolean), in declaration order;
//! - **the [`ModelInfo`]** (so `modelDescription.xml` and the GUID): start values are read
//!   from `M::default()` through the rows' accessors, `<ModelStructure>` is derived from
//!   the declared dependencies and derivatives;
//! - **dispatch** of `fmi2Get*` / `fmi2Set*`: value reference → row → accessor;
//! - **the FMU-state field list**: every stored variable, in declaration order
//!   ([`Table::save`], [`Table::load`]).
//!
//! ```
//! use fmi2_export::stored;
//! use fmi2_export::table::{Access, Decl, Depends, Identity, Table};
//! # use model_description::DefaultExperiment;
//!
//! #[derive(Default)]
//! struct Spring { x: [f64; 2], k: f64 }
//!
//! let identity = Identity {
//!     model_name: "Spring", model_identifier: "Spring", description: "a spring",
//!     author: "me", version: "1.0", license: "MIT", model_exchange: false,
//!     directional_derivatives: false,
//!     default_experiment: DefaultExperiment {
//!         start_time: 0.0, stop_time: 1.0, tolerance: 1e-6, step_size: 1e-3,
//!     },
//! };
//! let mut t = Table::<Spring>::new(identity);
//! t.reals(["x", "v"].map(|n| Decl::state(n, "m", "a state").depends(Depends::Itself)),
//!         stored!(|s, i| s.x[i]));
//! t.real(Decl::parameter("k", "N/m", "stiffness"), stored!(|s, _| s.k));
//! t.real(Decl::output("force", "N", "spring force").depends(Depends::On(vec!["x"])),
//!        Access::Computed(|s, _ctx, _| Ok(-s.k * s.x[0])));
//! let t = t.finish();
//! assert_eq!(t.info().vr("force"), Some(3));
//! let mut s = Spring { x: [0.5, 0.0], k: 2.0 };
//! let ctx = fmi2_export::Context::detached(0.0, &fmi2_export::Experiment::NONE);
//! assert_eq!(t.get_real(&mut s, &ctx, 3), Ok(-1.0));
//! ```

use std::ops::Range;
use std::sync::OnceLock;

use model_description::{
    BaseType, Bounds, Causality, DefaultExperiment, Dependencies, EnumerationType, Initial, Kind,
    ModelInfo, ModelStructure, Unknown, Variability, Variable,
};

use crate::access::VariableIndex;
use crate::error::{ModelError, ModelResult};
use crate::model::Context;
use crate::serial::{Reader, Writer};

/// Where a variable's value lives in the model `M`; `T` is its C value type (`f64`,
/// `i32` for Integers and Enumerations, `bool`). The `usize` is the row's position
/// within the group it was declared in (see [`TableBuilder::reals`]), so that one accessor
/// serves a block of variables, e.g. `|m, i| m.y[i]`.
pub enum Access<M, T> {
    /// A value the model keeps: read by `get`, written by `set` (which may reject a
    /// value, e.g. an unknown enumeration item). Its value in `M::default()` is its start
    /// value; it is saved in the FMU state. Whether the environment may set it is decided
    /// by the layer from the row's causality, variability and initial. Write simple ones
    /// with [`stored!`](crate::stored).
    Stored {
        /// The value.
        get: fn(&M, usize) -> T,
        /// Changes the value.
        set: fn(&mut M, usize, T) -> ModelResult,
    },
    /// A value the model computes when it is read (never set, not saved), in the
    /// instance's [`Context`] (its time, for one).
    Computed(fn(&mut M, &Context, usize) -> ModelResult<T>),
}

impl<M, T> Clone for Access<M, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M, T> Copy for Access<M, T> {}

/// `Access::Stored` for a place in the model: `stored!(|m, i| m.y[i])` reads and writes
/// `m.y[i]`; `stored!(|m, _| m.rtol)` a single field.
#[macro_export]
macro_rules! stored {
    (|$m:ident, $i:pat_param| $place:expr) => {
        $crate::table::Access::Stored {
            get: |$m, $i| $place,
            set: |$m, $i, value| {
                $place = value;
                Ok(())
            },
        }
    };
}

/// `Access::Stored` for an enum field exchanged as its FMI Enumeration value:
/// `stored_enum!(|m| m.mode)` for a field whose type converts into `i32` and back
/// (`From<E> for i32`, `TryFrom<i32> for E`).
#[macro_export]
macro_rules! stored_enum {
    (|$m:ident| $place:expr) => {
        $crate::table::Access::Stored {
            get: |$m, _| i32::from($place),
            set: |$m, _, value| {
                $place = value.try_into().map_err(|_| {
                    $crate::ModelError::error(format!("{value} is not an item of the enumeration"))
                })?;
                Ok(())
            },
        }
    };
}

/// What an output, derivative or initial unknown depends on (`<ModelStructure>`).
#[derive(Clone, Debug, PartialEq)]
pub enum Depends {
    /// Every known (no `dependencies` attribute). The default.
    Knowns,
    /// Only itself: an output that is a state.
    Itself,
    /// The continuous states (the variables other rows are declared derivatives of).
    States,
    /// The continuous states and every input.
    StatesAndInputs,
    /// Every input.
    Inputs,
    /// These variables, by name.
    On(Vec<&'static str>),
}

/// The FMI attributes of one variable, without its value reference (the table assigns
/// it) or start value (read from `M::default()` for stored variables).
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    name: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    unit: &'static str,
    description: &'static str,
    derivative_of: Option<&'static str>,
    depends: Depends,
    bounds: Bounds,
}

impl Decl {
    fn new(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            causality,
            variability,
            initial,
            unit,
            description,
            derivative_of: None,
            depends: Depends::Knowns,
            bounds: Bounds::NONE,
        }
    }

    /// A continuous output whose start value is its exact initial value (a state the
    /// environment may set before initialisation).
    pub fn state(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        use Variability::Continuous;
        Self::new(
            name,
            Causality::Output,
            Continuous,
            Some(Initial::Exact),
            unit,
            description,
        )
    }

    /// A continuous output computed by the model (`initial="calculated"`).
    pub fn output(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        use Variability::Continuous;
        Self::new(
            name,
            Causality::Output,
            Continuous,
            Some(Initial::Calculated),
            unit,
            description,
        )
    }

    /// A continuous input.
    pub fn input(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        use Variability::Continuous;
        Self::new(name, Causality::Input, Continuous, None, unit, description)
    }

    /// A fixed parameter (`initial="exact"`).
    pub fn parameter(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        use Variability::Fixed;
        let exact = Some(Initial::Exact);
        Self::new(name, Causality::Parameter, Fixed, exact, unit, description)
    }

    /// A fixed calculatedParameter (computed at initialisation).
    pub fn calculated_parameter(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        use Variability::Fixed;
        let calculated = Some(Initial::Calculated);
        Self::new(
            name,
            Causality::CalculatedParameter,
            Fixed,
            calculated,
            unit,
            description,
        )
    }

    /// A continuous local computed by the model (`initial="calculated"`).
    pub fn local(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        use Variability::Continuous;
        let calculated = Some(Initial::Calculated);
        Self::new(
            name,
            Causality::Local,
            Continuous,
            calculated,
            unit,
            description,
        )
    }

    /// Declares this variable the time derivative of the Real `state`, which makes
    /// `state` a continuous state (Model Exchange). The derivative must not have
    /// `initial="exact"` (`model_description::validate` refuses it): a state that is the
    /// derivative of another gets a variable `der(state)` of its own, a [`Decl::local`]
    /// computed from it, as in the FMI Reference-FMUs.
    pub fn derivative_of(self, state: &'static str) -> Self {
        Self {
            derivative_of: Some(state),
            ..self
        }
    }

    /// A parameter the environment may change after initialisation (variability
    /// tunable instead of fixed).
    pub fn tunable(self) -> Self {
        Self {
            variability: Variability::Tunable,
            ..self
        }
    }

    /// What it depends on, for `<ModelStructure>` (outputs and derivatives).
    pub fn depends(self, on: Depends) -> Self {
        Self {
            depends: on,
            ..self
        }
    }

    /// The least value the variable accepts (FMI `min`): the layer refuses a smaller
    /// one at `Set`, naming the variable, and both descriptions carry it.
    pub fn min(self, min: f64) -> Self {
        let bounds = Bounds {
            min: Some(min),
            ..self.bounds
        };
        Self { bounds, ..self }
    }

    /// The greatest value the variable accepts (FMI `max`), as [`Decl::min`].
    pub fn max(self, max: f64) -> Self {
        let bounds = Bounds {
            max: Some(max),
            ..self.bounds
        };
        Self { bounds, ..self }
    }

    /// A quantity that must be > 0 (`min` = [`Bounds::POSITIVE`]).
    pub fn positive(self) -> Self {
        self.min(Bounds::POSITIVE)
    }

    /// A quantity that must be >= 0.
    pub fn non_negative(self) -> Self {
        self.min(0.0)
    }

    /// An Integer that must be a positive odd number (the exponents of the fixed-time
    /// laws): `min` 1 in the descriptions, oddness checked by the layer.
    pub fn positive_odd(self) -> Self {
        let bounds = Bounds {
            odd: true,
            ..self.bounds
        };
        Self { bounds, ..self }.min(1.0)
    }

    /// The variable's name.
    pub fn name(&self) -> &'static str {
        self.name
    }
}

/// What identifies a model, beside its variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Identity {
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
    /// Whether the model also has a Model Exchange interface.
    pub model_exchange: bool,
    /// Whether the model implements [`Model::directional_derivative`](crate::Model::directional_derivative):
    /// the description then declares directional (and, FMI 3.0, adjoint) derivatives, and
    /// the layer answers `fmi2GetDirectionalDerivative`, `fmi3GetDirectionalDerivative`
    /// and `fmi3GetAdjointDerivative` through it.
    pub directional_derivatives: bool,
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
}

/// Reads a stored variable.
type Getter<M, T> = fn(&M, usize) -> T;
/// Writes a stored variable.
type Setter<M, T> = fn(&mut M, usize, T) -> ModelResult;

/// The [`Identity`] of a model crate's FMU: `modelName` = `modelIdentifier` = `$name`,
/// author, version and license from the crate's `Cargo.toml` (so the package metadata is
/// the one place they are written); `model_exchange` and `directional_derivatives` are
/// the interface's two optional capabilities.
#[macro_export]
macro_rules! identity {
    (
        $name:expr,
        $description:expr,
        model_exchange: $me:expr,
        directional_derivatives: $dd:expr,
        $experiment:expr $(,)?
    ) => {
        $crate::table::Identity {
            model_name: $name,
            model_identifier: $name,
            description: $description,
            author: env!("CARGO_PKG_AUTHORS"),
            version: env!("CARGO_PKG_VERSION"),
            license: env!("CARGO_PKG_LICENSE"),
            model_exchange: $me,
            directional_derivatives: $dd,
            default_experiment: $experiment,
        }
    };
}

/// One row's accessor and its position within its group.
struct Slot<M, T> {
    access: Access<M, T>,
    index: usize,
}

impl<M, T: Copy> Slot<M, T> {
    #[inline]
    fn get(&self, m: &mut M, ctx: &Context) -> ModelResult<T> {
        match self.access {
            Access::Stored { get, .. } => Ok(get(m, self.index)),
            Access::Computed(get) => get(m, ctx, self.index),
        }
    }
}

/// The accessors of one base type, by value reference.
struct Slots<M, T>(Vec<Slot<M, T>>);

impl<M, T: Copy> Slots<M, T> {
    #[inline]
    fn slot(&self, base: BaseType, vr: u32) -> ModelResult<&Slot<M, T>> {
        match self.0.get(vr as usize) {
            Some(slot) => Ok(slot),
            None => Err(no_variable(base, vr)),
        }
    }
    #[inline]
    fn get(&self, base: BaseType, m: &mut M, ctx: &Context, vr: u32) -> ModelResult<T> {
        self.slot(base, vr)?.get(m, ctx)
    }
    #[inline]
    fn set(&self, base: BaseType, m: &mut M, vr: u32, value: T) -> ModelResult {
        let slot = self.slot(base, vr)?;
        match slot.access {
            Access::Stored { set, .. } => set(m, slot.index, value),
            Access::Computed(_) => Err(ModelError::not_settable(base.name(), vr)),
        }
    }
    /// The stored variables' accessors (`Access::Stored`) with their positions.
    fn stored(&self) -> impl Iterator<Item = (Getter<M, T>, Setter<M, T>, usize)> {
        self.0.iter().filter_map(|s| match s.access {
            Access::Stored { get, set } => Some((get, set, s.index)),
            Access::Computed(_) => None,
        })
    }
}

/// The error of a value reference the table does not have (the layer checks references
/// first, so this means a table and its dispatch disagree).
#[cold]
#[inline(never)]
fn no_variable(base: BaseType, vr: u32) -> ModelError {
    ModelError::no_variable(base.name(), vr)
}

/// A row before the table is finished: the declaration and its base type.
struct Row {
    decl: Decl,
    kind: Kind,
    vr: u32,
}

/// A model's variables, declared once (see the module documentation).
pub struct Table<M: 'static> {
    info: ModelInfo,
    reals: Slots<M, f64>,
    integers: Slots<M, i32>,
    booleans: Slots<M, bool>,
    prepared: OnceLock<Prepared>,
}

/// What every `fmi2Instantiate` needs that depends on the table only: worked out at the
/// first instantiation, once per process, and shared by all instances (it was per
/// instance: most of an instantiation's cost).
pub(crate) struct Prepared {
    /// `model_description::validate` of the info, as its message.
    pub valid: Result<(), String>,
    /// `model_description::guid` of the info.
    pub guid: String,
    /// The variables by base type and value reference.
    pub vars: VariableIndex,
}

/// A [`Table`] being declared.
pub struct TableBuilder<M: 'static> {
    identity: Identity,
    defaults: M,
    rows: Vec<Row>,
    enumerations: Vec<EnumerationType>,
    reals: Slots<M, f64>,
    integers: Slots<M, i32>,
    booleans: Slots<M, bool>,
}

impl<M: Default + 'static> Table<M> {
    /// Starts the declaration of a model's table.
    #[allow(clippy::new_ret_no_self)]
    pub fn new(identity: Identity) -> TableBuilder<M> {
        TableBuilder {
            identity,
            defaults: M::default(),
            rows: Vec::new(),
            enumerations: Vec::new(),
            reals: Slots(Vec::new()),
            integers: Slots(Vec::new()),
            booleans: Slots(Vec::new()),
        }
    }
}

impl<M: 'static> TableBuilder<M> {
    fn push<T: Copy>(
        rows: &mut Vec<Row>,
        slots: &mut Slots<M, T>,
        defaults: &M,
        decls: impl IntoIterator<Item = Decl>,
        access: Access<M, T>,
        kind: impl Fn(&Decl, Option<T>) -> Kind,
    ) -> Range<u32> {
        let first = slots.0.len() as u32;
        for (index, decl) in decls.into_iter().enumerate() {
            let start = match access {
                Access::Stored { get, .. } => Some(get(defaults, index)),
                Access::Computed(_) => None,
            };
            let vr = slots.0.len() as u32;
            slots.0.push(Slot { access, index });
            rows.push(Row {
                kind: kind(&decl, start),
                decl,
                vr,
            });
        }
        first..slots.0.len() as u32
    }

    /// Declares a group of Real variables that share one accessor (called with the
    /// position in the group); returns their value references.
    pub fn reals(
        &mut self,
        decls: impl IntoIterator<Item = Decl>,
        access: Access<M, f64>,
    ) -> Range<u32> {
        Self::push(
            &mut self.rows,
            &mut self.reals,
            &self.defaults,
            decls,
            access,
            |decl, start| Kind::Real {
                unit: (!decl.unit.is_empty()).then_some(decl.unit),
                start,
                derivative_of: None,
            },
        )
    }

    /// Declares one Real variable; returns its value reference.
    pub fn real(&mut self, decl: Decl, access: Access<M, f64>) -> u32 {
        self.reals([decl], access).start
    }

    /// Declares a group of Integer variables that share one accessor.
    pub fn integers(
        &mut self,
        decls: impl IntoIterator<Item = Decl>,
        access: Access<M, i32>,
    ) -> Range<u32> {
        Self::push(
            &mut self.rows,
            &mut self.integers,
            &self.defaults,
            decls,
            access,
            |_, start| Kind::Integer { start },
        )
    }

    /// Declares one Boolean variable.
    pub fn boolean(&mut self, decl: Decl, access: Access<M, bool>) -> u32 {
        let range = Self::push(
            &mut self.rows,
            &mut self.booleans,
            &self.defaults,
            [decl],
            access,
            |_, start| Kind::Boolean { start },
        );
        range.start
    }

    /// Declares one Enumeration variable of the type `items` (declared with the first
    /// variable that uses it): `(item name, value, description)`. Its accessor exchanges
    /// the item's value; the layer only passes values of items to `set`.
    pub fn enumeration(
        &mut self,
        decl: Decl,
        type_name: &'static str,
        items: impl IntoIterator<Item = (&'static str, i32, &'static str)>,
        access: Access<M, i32>,
    ) -> u32 {
        if !self.enumerations.iter().any(|e| e.name == type_name) {
            let items: Vec<_> = items.into_iter().collect();
            self.enumerations.push(EnumerationType {
                name: type_name,
                items: items.leak(),
            });
        }
        let range = Self::push(
            &mut self.rows,
            &mut self.integers,
            &self.defaults,
            [decl],
            access,
            |_, start| Kind::Enumeration { type_name, start },
        );
        range.start
    }

    /// The rows as `modelDescription.xml`'s variables; `derivative` gives the value
    /// reference of the state a row is the derivative of.
    fn variables(&self, derivative: impl Fn(&Row) -> Option<u32>) -> Vec<Variable> {
        self.rows
            .iter()
            .map(|r| {
                let kind = match r.kind {
                    Kind::Real { unit, start, .. } => Kind::Real {
                        unit,
                        start,
                        derivative_of: derivative(r),
                    },
                    other => other,
                };
                Variable {
                    name: r.decl.name,
                    vr: r.vr,
                    causality: r.decl.causality,
                    variability: r.decl.variability,
                    initial: r.decl.initial,
                    description: r.decl.description,
                    kind,
                    bounds: r.decl.bounds,
                }
            })
            .collect()
    }

    /// The finished table: value references, the [`ModelInfo`] with its
    /// `<ModelStructure>`, and the dispatch. Panics on a reference to an undeclared name
    /// (a programming error that the model crate's tests find).
    pub fn finish(self) -> Table<M> {
        let find = |name: &str| -> u32 {
            self.rows
                .iter()
                .find(|r| r.decl.name == name && r.kind.base_type() == BaseType::Real)
                .unwrap_or_else(|| panic!("no Real variable `{name}` is declared"))
                .vr
        };
        let derivative = |r: &Row| r.decl.derivative_of.map(find);
        let states: Vec<u32> = self.rows.iter().filter_map(derivative).collect();
        let inputs: Vec<u32> = self
            .rows
            .iter()
            .filter(|r| r.decl.causality == Causality::Input)
            .map(|r| r.vr)
            .collect();
        let dependencies = |r: &Row| match &r.decl.depends {
            Depends::Knowns => Dependencies::All,
            Depends::Itself => Dependencies::On(vec![r.vr]),
            Depends::States => Dependencies::On(states.clone()),
            Depends::StatesAndInputs => {
                Dependencies::On(states.iter().chain(&inputs).copied().collect())
            }
            Depends::Inputs => Dependencies::On(inputs.clone()),
            Depends::On(names) => Dependencies::On(names.iter().map(|n| find(n)).collect()),
        };
        let unknown = |r: &Row, dependencies| Unknown {
            vr: r.vr,
            dependencies,
        };
        let reals = || {
            self.rows
                .iter()
                .filter(|r| r.kind.base_type() == BaseType::Real)
        };
        let computed =
            |r: &&Row| matches!(r.decl.initial, Some(Initial::Approx | Initial::Calculated));
        let is_state = |r: &Row| states.contains(&r.vr);
        let structure = ModelStructure {
            outputs: reals()
                .filter(|r| r.decl.causality == Causality::Output)
                .map(|r| unknown(r, dependencies(r)))
                .collect(),
            derivatives: reals()
                .filter(|r| r.decl.derivative_of.is_some())
                .map(|r| unknown(r, dependencies(r)))
                .collect(),
            initial_unknowns: reals()
                .filter(|r| {
                    let output = r.decl.causality == Causality::Output;
                    let calculated = r.decl.causality == Causality::CalculatedParameter;
                    let continuous = r.decl.derivative_of.is_some() || is_state(r);
                    calculated || (computed(r) && (output || continuous))
                })
                .map(|r| unknown(r, Dependencies::All))
                .collect(),
        };
        let variables = self.variables(derivative);
        let id = self.identity;
        let info = ModelInfo {
            model_name: id.model_name,
            model_identifier: id.model_identifier,
            description: id.description,
            author: id.author,
            version: id.version,
            license: id.license,
            model_exchange: id.model_exchange,
            directional_derivatives: id.directional_derivatives,
            n_states: states.len(),
            n_event_indicators: 0,
            variables: variables.leak(),
            enumerations: self.enumerations.leak(),
            structure,
            default_experiment: id.default_experiment,
        };
        Table {
            info,
            reals: self.reals,
            integers: self.integers,
            booleans: self.booleans,
            prepared: OnceLock::new(),
        }
    }
}

impl<M: 'static> Table<M> {
    /// The model's identity and interface (the XML and the GUID are written from it).
    pub fn info(&self) -> &ModelInfo {
        &self.info
    }

    /// The [`Prepared`] facts of the table, computed on the first call.
    pub(crate) fn prepared(&self) -> &Prepared {
        self.prepared.get_or_init(|| Prepared {
            valid: model_description::validate(&self.info).map_err(|e| e.to_string()),
            guid: model_description::guid(&self.info),
            vars: VariableIndex::new(&self.info),
        })
    }

    /// `fmi2GetReal` of one value reference, in `ctx`.
    #[inline]
    pub fn get_real(&self, m: &mut M, ctx: &Context, vr: u32) -> ModelResult<f64> {
        self.reals.get(BaseType::Real, m, ctx, vr)
    }
    /// `fmi2SetReal` of one value reference.
    #[inline]
    pub fn set_real(&self, m: &mut M, vr: u32, value: f64) -> ModelResult {
        self.reals.set(BaseType::Real, m, vr, value)
    }
    /// `fmi2GetInteger` of one value reference (Integers and Enumerations), in `ctx`.
    #[inline]
    pub fn get_integer(&self, m: &mut M, ctx: &Context, vr: u32) -> ModelResult<i32> {
        self.integers.get(BaseType::Integer, m, ctx, vr)
    }
    /// `fmi2SetInteger` of one value reference.
    #[inline]
    pub fn set_integer(&self, m: &mut M, vr: u32, value: i32) -> ModelResult {
        self.integers.set(BaseType::Integer, m, vr, value)
    }
    /// `fmi2GetBoolean` of one value reference, in `ctx`.
    #[inline]
    pub fn get_boolean(&self, m: &mut M, ctx: &Context, vr: u32) -> ModelResult<bool> {
        self.booleans.get(BaseType::Boolean, m, ctx, vr)
    }
    /// `fmi2SetBoolean` of one value reference.
    #[inline]
    pub fn set_boolean(&self, m: &mut M, vr: u32, value: bool) -> ModelResult {
        self.booleans.set(BaseType::Boolean, m, vr, value)
    }

    /// Writes every stored variable, Reals then Integers then Booleans, each in
    /// value-reference order (the variable part of an FMU state).
    pub fn save(&self, m: &M, w: &mut Writer) {
        self.reals.stored().for_each(|(get, _, i)| w.f64(get(m, i)));
        self.integers
            .stored()
            .for_each(|(get, _, i)| w.i32(get(m, i)));
        self.booleans
            .stored()
            .for_each(|(get, _, i)| w.bool(get(m, i)));
    }

    /// Reads what [`Table::save`] wrote into `m`, through the variables' setters.
    pub fn load(&self, m: &mut M, r: &mut Reader) -> ModelResult {
        for (_, set, i) in self.reals.stored() {
            set(m, i, r.f64()?)?;
        }
        for (_, set, i) in self.integers.stored() {
            set(m, i, r.i32()?)?;
        }
        for (_, set, i) in self.booleans.stored() {
            set(m, i, r.bool()?)?;
        }
        Ok(())
    }
}
