//! The FMI 3.0 types of the table's variables, for the generic `Get`/`Set` of
//! [`crate::instance::values`]: Float64 (Reals, and the independent variable `time`),
//! Int32 (Integers), Int64 (Enumerations: FMI 3.0 accesses them with `fmi3GetInt64`) and
//! Boolean. A value reference is the FMI 3.0 one ([`ModelInfo::fmi3_vr`]); the table's
//! accessors take the variable's FMI 2.0 one.
//!
//! [`ModelInfo::fmi3_vr`]: model_description::ModelInfo::fmi3_vr

use model_description::{BaseType, FMI3_TIME_VR, Kind, Variable};

use crate::access::VariableIndex;
use crate::error::ModelResult;
use crate::instance::values::{self as v2, Found, ValueType};
use crate::model::{Context, Interface, Model};
use crate::state_machine::State;

/// The FMI 3.0 type name of a table variable.
pub(crate) fn type_name(kind: &Kind) -> &'static str {
    match kind {
        Kind::Real { .. } => "Float64",
        Kind::Integer { .. } => "Int32",
        Kind::Enumeration { .. } => "Enumeration (Int64)",
        Kind::Boolean { .. } => "Boolean",
    }
}

/// The variable `var` if it is of the function family `F`, else a message naming it.
#[inline(always)]
fn of_type<F: Family>(var: Result<&'static Variable, String>) -> Result<&'static Variable, String> {
    let var = var?;
    match F::is(&var.kind) {
        true => Ok(var),
        false => Err(wrong_type(var, F::NAME)),
    }
}

/// The message for a variable used with the functions of another type.
#[cold]
#[inline(never)]
fn wrong_type(var: &Variable, family: &str) -> String {
    format!(
        "`{}` (value reference {}) is {}, not {family}",
        var.name,
        var.vr,
        type_name(&var.kind)
    )
}

/// The FMI 3.0 part of a type: its family name and which table kinds it accesses.
trait Family {
    const NAME: &'static str;
    fn is(kind: &Kind) -> bool;
}

/// Implements the lookup of [`ValueType`] for an FMI 3.0 family.
macro_rules! fmi3_lookup {
    () => {
        #[inline]
        fn find(vars: &VariableIndex, vr: u32) -> Result<Found, String> {
            if vr == FMI3_TIME_VR {
                return match <Self as ValueType<M>>::time(0.0) {
                    Some(_) => Ok(Found::Time),
                    None => Err(format!(
                        "`time` (value reference {vr}) is Float64, not {}",
                        <Self as Family>::NAME
                    )),
                };
            }
            of_type::<Self>(vars.get3(vr)).map(Found::Variable)
        }
        #[inline]
        fn find_settable(
            vars: &VariableIndex,
            vr: u32,
            interface: Interface,
            state: State,
        ) -> Result<&'static Variable, String> {
            if vr == FMI3_TIME_VR {
                return Err(
                    "`time` is the independent variable: it is set by fmi3SetTime (Model \
                        Exchange) or advanced by fmi3DoStep (Co-Simulation)"
                        .into(),
                );
            }
            of_type::<Self>(vars.get_settable3(vr, interface, state))
        }
        /// A value reference [`Self::find_settable`] accepted: in the type's range.
        #[inline]
        fn table_vr(vars: &VariableIndex, vr: u32) -> u32 {
            vars.split3(vr).map_or(vr, |(_, v)| v)
        }
    };
}

/// `fmi3Float64`: Real variables and `time`.
pub(crate) struct Float64;
/// `fmi3Int32`: Integer variables.
pub(crate) struct Int32;
/// `fmi3Int64`: Enumeration variables.
pub(crate) struct Int64;
/// `fmi3Boolean`, read as a byte (any non-zero byte is true).
pub(crate) struct Boolean;

impl Family for Float64 {
    const NAME: &'static str = "Float64";
    fn is(kind: &Kind) -> bool {
        matches!(kind, Kind::Real { .. })
    }
}
impl Family for Int32 {
    const NAME: &'static str = "Int32";
    fn is(kind: &Kind) -> bool {
        matches!(kind, Kind::Integer { .. })
    }
}
impl Family for Int64 {
    const NAME: &'static str = "Int64 (an Enumeration)";
    fn is(kind: &Kind) -> bool {
        matches!(kind, Kind::Enumeration { .. })
    }
}
impl Family for Boolean {
    const NAME: &'static str = "Boolean";
    fn is(kind: &Kind) -> bool {
        matches!(kind, Kind::Boolean { .. })
    }
}

impl<M: Model> ValueType<M> for Float64 {
    type C = f64;
    const BASE: BaseType = BaseType::Real;
    fmi3_lookup!();
    fn time(t: f64) -> Option<f64> {
        Some(t)
    }
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<f64> {
        <v2::Real as ValueType<M>>::get(model, ctx, vr)
    }
    fn set(model: &mut M, vr: u32, value: f64) -> ModelResult {
        <v2::Real as ValueType<M>>::set(model, vr, value)
    }
    #[inline(always)]
    fn check_set(var: &Variable, value: f64) -> Result<(), String> {
        <v2::Real as ValueType<M>>::check_set(var, value)
    }
    fn check_get(var: &Variable, value: f64) -> Option<String> {
        <v2::Real as ValueType<M>>::check_get(var, value)
    }
}

impl<M: Model> ValueType<M> for Int32 {
    type C = i32;
    const BASE: BaseType = BaseType::Integer;
    fmi3_lookup!();
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<i32> {
        <v2::Integer as ValueType<M>>::get(model, ctx, vr)
    }
    fn set(model: &mut M, vr: u32, value: i32) -> ModelResult {
        <v2::Integer as ValueType<M>>::set(model, vr, value)
    }
}

impl<M: Model> ValueType<M> for Int64 {
    type C = i64;
    const BASE: BaseType = BaseType::Integer;
    fmi3_lookup!();
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<i64> {
        <v2::Integer as ValueType<M>>::get(model, ctx, vr).map(i64::from)
    }
    /// Only values [`Self::check_set`] accepted: items, so within `i32`.
    fn set(model: &mut M, vr: u32, value: i64) -> ModelResult {
        <v2::Integer as ValueType<M>>::set(model, vr, value as i32)
    }
    /// Enumerations only take the values of their items.
    fn check_set(var: &Variable, value: i64) -> Result<(), String> {
        match i32::try_from(value) {
            Ok(v) => <v2::Integer as ValueType<M>>::check_set(var, v),
            Err(_) => Err(format!(
                "{value} is not an item of enumeration `{}`",
                var.name
            )),
        }
    }
}

impl<M: Model> ValueType<M> for Boolean {
    type C = u8;
    const BASE: BaseType = BaseType::Boolean;
    fmi3_lookup!();
    fn get(model: &mut M, ctx: &Context, vr: u32) -> ModelResult<u8> {
        M::table().get_boolean(model, ctx, vr).map(u8::from)
    }
    fn set(model: &mut M, vr: u32, value: u8) -> ModelResult {
        M::table().set_boolean(model, vr, value != 0)
    }
}

impl<M: Model> crate::instance::Instance<M> {
    /// The message for value reference `vr` in a function family of a type no variable
    /// has (naming the variable `vr` is, if any).
    pub(crate) fn no_variable3(&self, vr: u32, family: &str) -> String {
        let hint = if vr == FMI3_TIME_VR {
            " (`time` is Float64)".to_owned()
        } else {
            self.vars.get3(vr).map_or(String::new(), |v| {
                format!(" (`{}` is {})", v.name, type_name(&v.kind))
            })
        };
        format!("no {family} variables: unknown value reference {vr}{hint}")
    }
}
