//! Variable access from the table: value-reference lookup per base type, and which
//! variables `fmi2Set*` may change in which state (FMI 2.0 section 2.2.7, the footnotes
//! of the state-machine tables).

use std::collections::HashMap;

use model_description::{BaseType, Causality, Initial, ModelInfo, Variability, Variable};

use crate::model::Interface;
use crate::state_machine::{State, Version};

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
    /// The first FMI 3.0 value reference of the Reals, the Integers (and Enumerations)
    /// and the Booleans: FMI 3.0's are FMI 2.0's shifted by these
    /// ([`ModelInfo::fmi3_vr`]), so a lookup is a subtraction.
    fmi3_offsets: [u32; 3],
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
                .filter(|&&s| check_settable(var, interface, s, Version::Fmi2).is_ok())
                .fold(0, |mask, &s| mask | 1 << s as u32)
        });
        Self { var, settable }
    }
}

impl VariableIndex {
    pub(crate) fn new(info: &ModelInfo) -> Self {
        let mut index = Self::of(info.variables);
        // The offsets of ModelInfo::fmi3_vr: `time`, then each base type's block.
        let count = |base| {
            (info.variables.iter())
                .filter(|v| v.kind.base_type() == base)
                .count() as u32
        };
        let integers = 1 + count(BaseType::Real);
        index.fmi3_offsets = [1, integers, integers + count(BaseType::Integer)];
        debug_assert!(
            info.variables
                .iter()
                .all(|v| { index.split3(info.fmi3_vr(v)) == Some((v.kind.base_type(), v.vr)) })
        );
        index
    }

    fn of(variables: &'static [Variable]) -> Self {
        let mut index = Self {
            dense: Default::default(),
            sparse: HashMap::new(),
            fmi3_offsets: [0; 3],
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

    #[inline]
    fn entry(&self, base: BaseType, vr: u32) -> Option<Entry> {
        match self.dense[base as usize].get(vr as usize) {
            Some(slot) => *slot,
            None if vr < DENSE_LIMIT => None,
            None => self.sparse.get(&(base, vr)).copied(),
        }
    }

    #[inline]
    fn find(&self, base: BaseType, vr: u32) -> Option<&'static Variable> {
        self.entry(base, vr).map(|e| e.var)
    }

    /// [`Self::get`] for `fmi2Set*` in `state` of `interface`: also the message of
    /// [`check_settable`] if the variable may not be set there.
    #[inline]
    pub(crate) fn get_settable(
        &self,
        base: BaseType,
        vr: u32,
        interface: Interface,
        state: State,
    ) -> Result<&'static Variable, String> {
        match self.entry(base, vr) {
            Some(e) if e.settable[interface as usize] & 1 << state as u32 != 0 => Ok(e.var),
            Some(e) => Err(not_settable(e.var, interface, state, Version::Fmi2)),
            None => Err(self.unknown(base, vr)),
        }
    }

    /// The variable of base type `base` with value reference `vr`, or a message naming
    /// the reference (and its real type, if it exists with another one).
    #[inline]
    pub(crate) fn get(&self, base: BaseType, vr: u32) -> Result<&'static Variable, String> {
        match self.find(base, vr) {
            Some(v) => Ok(v),
            None => Err(self.unknown(base, vr)),
        }
    }

    /// The base type and the table's (FMI 2.0) value reference of FMI 3.0 value
    /// reference `vr` (`vr` > 0: 0 is `time`); `None` below the first offset.
    #[inline(always)]
    pub(crate) fn split3(&self, vr: u32) -> Option<(BaseType, u32)> {
        let [reals, integers, booleans] = self.fmi3_offsets;
        match vr {
            _ if vr >= booleans => Some((BaseType::Boolean, vr - booleans)),
            _ if vr >= integers => Some((BaseType::Integer, vr - integers)),
            _ if vr >= reals => Some((BaseType::Real, vr - reals)),
            _ => None,
        }
    }

    /// The variable with FMI 3.0 value reference `vr`, or a message naming the reference
    /// (`time` is not a table variable: see [`crate::fmi3::values`]).
    #[inline(always)]
    pub(crate) fn get3(&self, vr: u32) -> Result<&'static Variable, String> {
        match self.split3(vr).and_then(|(base, v)| self.find(base, v)) {
            Some(var) => Ok(var),
            None => Err(unknown3(vr)),
        }
    }

    /// [`Self::get3`] for `fmi3Set*` in `state` of `interface`.
    #[inline(always)]
    pub(crate) fn get_settable3(
        &self,
        vr: u32,
        interface: Interface,
        state: State,
    ) -> Result<&'static Variable, String> {
        let Some((base, v)) = self.split3(vr) else {
            return Err(unknown3(vr));
        };
        match self.entry(base, v) {
            Some(e) if e.settable[interface as usize] & 1 << state as u32 != 0 => Ok(e.var),
            Some(e) => Err(not_settable(e.var, interface, state, Version::Fmi3)),
            None => Err(unknown3(vr)),
        }
    }

    /// The message for a value reference `vr` that no variable of base type `base` has.
    #[cold]
    #[inline(never)]
    fn unknown(&self, base: BaseType, vr: u32) -> String {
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
        format!("unknown {} value reference {vr}{hint}", base.name())
    }
}

/// The message of [`check_settable`] for a variable it refuses, the state named as in
/// `version`.
#[cold]
#[inline(never)]
fn not_settable(var: &Variable, interface: Interface, state: State, version: Version) -> String {
    check_settable(var, interface, state, version)
        .err()
        .unwrap_or_default()
}

/// The message for an FMI 3.0 value reference that names no variable.
#[cold]
#[inline(never)]
fn unknown3(vr: u32) -> String {
    format!("unknown value reference {vr}")
}

/// Whether `fmi*Set*` may change `var` in `state`; the error says why not, naming the
/// state as `version` does.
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
    version: Version,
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
                "only inputs and tunable parameters can be set after initialisation"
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
        "cannot set `{}` ({} {}{initial}) in state {}: {rule}",
        var.name,
        var.variability.as_str(),
        var.causality.as_str(),
        state.name(version),
    ))
}

#[cfg(test)]
mod tests;
