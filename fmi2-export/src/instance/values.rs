//! `fmi2Get*` / `fmi2Set*` (and FMI 3.0's `fmi3Get*` / `fmi3Set*`, see
//! [`crate::fmi3::values`]), once for every type: lookup and settability from the table,
//! value checks, then the model's hooks.

use fmi_sys::fmi2;
use model_description::{BaseType, Kind, Variable};

use super::{Fault, Instance, Outcome};
use crate::access::VariableIndex;
use crate::error::ModelResult;
use crate::model::{Context, Interface, Model};
use crate::state_machine::State;

/// What a value reference of a `Get`/`Set` function family names.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Found {
    /// A variable of the table.
    Variable(&'static Variable),
    /// FMI 3.0's independent variable `time` (the layer's clock).
    Time,
}

/// A type as exchanged through the C API.
pub(crate) trait ValueType<M: Model> {
    /// The C element type.
    type C: Copy;
    /// The base type of the table.
    const BASE: BaseType;
    /// The variable `vr` names in this function family, or a message naming it.
    #[inline]
    fn find(vars: &VariableIndex, vr: u32) -> Result<Found, String> {
        vars.get(Self::BASE, vr).map(Found::Variable)
    }
    /// The variable `vr` names, if the standard lets `interface` set it in `state`.
    #[inline]
    fn find_settable(
        vars: &VariableIndex,
        vr: u32,
        interface: Interface,
        state: State,
    ) -> Result<&'static Variable, String> {
        vars.get_settable(Self::BASE, vr, interface, state)
    }
    /// The table's (FMI 2.0) value reference of a variable [`Self::find_settable`]
    /// accepted.
    #[inline]
    fn table_vr(_vars: &VariableIndex, vr: u32) -> u32 {
        vr
    }
    /// The value of the independent variable at time `t`, for types that carry it.
    fn time(_t: f64) -> Option<Self::C> {
        None
    }
    /// The model's getter (`vr`: the table's, FMI 2.0 value reference), in `ctx`.
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<Self::C>;
    /// The model's setter (`vr`: the table's, FMI 2.0 value reference).
    fn set(model: &mut M, vr: u32, value: Self::C) -> ModelResult;
    /// Reject a value the variable cannot take (a message naming it).
    fn check_set(_var: &Variable, _value: Self::C) -> Result<(), String> {
        Ok(())
    }
    /// A value the model returned that must not reach the importer: `fmi2Get*` fails
    /// with this message (fmi2Error) instead of returning it, e.g. a non-finite Real.
    fn check_get(_var: &Variable, _value: Self::C) -> Option<String> {
        None
    }
}

/// `fmi2Real`.
pub(crate) struct Real;
/// `fmi2Integer` (Integer and Enumeration variables).
pub(crate) struct Integer;
/// `fmi2Boolean`.
pub(crate) struct Boolean;

/// A value outside the variable's declared [`Bounds`](model_description::Bounds): the
/// message names the variable and the bound.
#[inline(always)]
fn check_bounds(var: &Variable, value: f64) -> Result<(), String> {
    match var.bounds.violation(value) {
        None => Ok(()),
        Some(why) => Err(out_of_bounds(var, value, &why)),
    }
}

#[cold]
#[inline(never)]
fn not_finite(var: &Variable, value: f64) -> String {
    format!(
        "value {value} for `{}` (vr {}) is not finite",
        var.name, var.vr
    )
}

#[cold]
#[inline(never)]
fn out_of_bounds(var: &Variable, value: f64, why: &str) -> String {
    format!("{value:?} is out of bounds for `{}`: it {why}", var.name)
}

impl<M: Model> ValueType<M> for Real {
    type C = fmi2::fmi2Real;
    const BASE: BaseType = BaseType::Real;
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<f64> {
        M::table().get_real(model, ctx, vr)
    }
    fn set(model: &mut M, vr: u32, value: f64) -> ModelResult {
        M::table().set_real(model, vr, value)
    }
    #[inline(always)]
    fn check_set(var: &Variable, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(not_finite(var, value));
        }
        check_bounds(var, value)
    }
    fn check_get(var: &Variable, value: f64) -> Option<String> {
        (!value.is_finite()).then(|| {
            format!(
                "the model returned the non-finite value {value} for `{}` (vr {})",
                var.name, var.vr
            )
        })
    }
}

impl<M: Model> ValueType<M> for Integer {
    type C = fmi2::fmi2Integer;
    const BASE: BaseType = BaseType::Integer;
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<i32> {
        M::table().get_integer(model, ctx, vr)
    }
    fn set(model: &mut M, vr: u32, value: i32) -> ModelResult {
        M::table().set_integer(model, vr, value)
    }
    /// Enumerations only take the values of their items.
    fn check_set(var: &Variable, value: i32) -> Result<(), String> {
        let Kind::Enumeration { type_name, .. } = var.kind else {
            return check_bounds(var, f64::from(value));
        };
        let items = M::info()
            .enumerations
            .iter()
            .find(|e| e.name == type_name)
            .map_or(&[][..], |e| e.items);
        match items.iter().any(|&(_, v, _)| v == value) {
            true => Ok(()),
            false => {
                let names: Vec<String> =
                    items.iter().map(|(n, v, _)| format!("{v} = {n}")).collect();
                Err(format!(
                    "{value} is not an item of enumeration `{type_name}` of `{}` ({})",
                    var.name,
                    names.join(", ")
                ))
            }
        }
    }
}

impl<M: Model> ValueType<M> for Boolean {
    type C = fmi2::fmi2Boolean;
    const BASE: BaseType = BaseType::Boolean;
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<fmi2::fmi2Boolean> {
        M::table()
            .get_boolean(model, ctx, vr)
            .map(fmi2::fmi2Boolean::from)
    }
    /// Any non-zero value is true (C convention).
    fn set(model: &mut M, vr: u32, value: fmi2::fmi2Boolean) -> ModelResult {
        M::table().set_boolean(model, vr, value != 0)
    }
}

impl<M: Model> Instance<M> {
    /// `fmi2Get*` of `T`: `out[i]` = value of `vrs[i]`.
    pub fn get_values<T: ValueType<M>>(&mut self, vrs: &[u32], out: &mut [T::C]) -> Outcome {
        let vars = self.vars;
        self.with_context(|model, ctx| {
            for (&vr, out) in vrs.iter().zip(out) {
                let var = match T::find(vars, vr)? {
                    Found::Variable(var) => var,
                    Found::Time => {
                        *out = T::time(ctx.time())
                            .ok_or_else(|| Fault::error("`time` is a Float64"))?;
                        continue;
                    }
                };
                let value = T::get(model, ctx, var.vr).map_err(Fault::from)?;
                if let Some(problem) = T::check_get(var, value) {
                    return Err(Fault::error(problem));
                }
                *out = value;
            }
            Ok(())
        })
    }

    /// `fmi2Set*` of `T`: every reference and value is checked before the first is set.
    pub fn set_values<T: ValueType<M>>(&mut self, vrs: &[u32], values: &[T::C]) -> Outcome {
        let (interface, state) = (self.interface(), self.layer.state);
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = T::find_settable(self.vars, vr, interface, state)?;
            T::check_set(var, value)?;
        }
        let mut result = Ok(());
        for (&vr, &value) in vrs.iter().zip(values) {
            let r = T::set(&mut self.model, T::table_vr(self.vars, vr), value);
            result = self.hook(r);
            if result.is_err() {
                break;
            }
        }
        if !vrs.is_empty() {
            self.model.changed();
        }
        result
    }

    /// `fmi2GetString` / `fmi2SetString`: there are no String variables.
    pub fn no_strings(&self, vrs: &[u32]) -> Outcome {
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => Err(Fault::error(
                self.vars
                    .get(BaseType::String, vr)
                    .err()
                    .unwrap_or_default(),
            )),
        }
    }
}
