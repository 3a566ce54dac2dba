//! Values set and read by name, typed from the model description: a Real, an Integer, an
//! Enumeration (by item name or value), a Boolean or a String.

use crate::description::{Type, Variable};
use crate::error::{EngineError, usage};
use fmi_import::{CallError, Slave};

/// A value as a caller gives it; converted to the variable's type on setting.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A real number.
    Real(f64),
    /// An integer.
    Integer(i64),
    /// A truth value.
    Boolean(bool),
    /// A string: for a String variable, or the name of an Enumeration item.
    String(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Real(x) => write!(f, "{x}"),
            Self::Integer(i) => write!(f, "{i}"),
            Self::Boolean(b) => write!(f, "{b}"),
            Self::String(s) => write!(f, "{s:?}"),
        }
    }
}

/// A value typed for its variable.
pub(crate) enum Typed {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// The value typed for the variable `v` of member `owner`, or an error that names it and
/// says why.
pub(crate) fn typed(owner: &str, v: &Variable, value: &Value) -> Result<Typed, EngineError> {
    let wrong = || {
        usage(format!(
            "{owner}.{}: {value} is not a value of its type {}",
            v.name,
            v.kind.name()
        ))
    };
    let integer = |i: i64| i32::try_from(i).map_err(|_| wrong());
    Ok(match (&v.kind, value) {
        (Type::Real, Value::Real(x)) => Typed::Real(*x),
        (Type::Real, Value::Integer(i)) => Typed::Real(*i as f64),
        (Type::Integer | Type::Enumeration(_), Value::Integer(i)) => Typed::Integer(integer(*i)?),
        (Type::Integer | Type::Enumeration(_), Value::Real(x)) if x.fract() == 0.0 => {
            Typed::Integer(integer(*x as i64)?)
        }
        (Type::Enumeration(items), Value::String(s)) => {
            let found = items.iter().find(|(name, _)| name == s).ok_or_else(|| {
                let names: Vec<&str> = items.iter().map(|(n, _)| n.as_str()).collect();
                usage(format!(
                    "{owner}.{}: {s:?} is not one of its items {names:?}",
                    v.name
                ))
            })?;
            Typed::Integer(found.1)
        }
        (Type::Boolean, Value::Boolean(b)) => Typed::Boolean(*b),
        (Type::Boolean, Value::Integer(i)) => Typed::Boolean(*i != 0),
        (Type::String, Value::String(s)) => Typed::String(s.clone()),
        _ => return Err(wrong()),
    })
}

/// Sets a typed value on the variable with value reference `vr`.
pub(crate) fn put(slave: &mut Slave, vr: u32, value: &Typed) -> Result<(), CallError> {
    let vr = [vr];
    match value {
        Typed::Real(x) => slave.set_real(&vr, &[*x]),
        Typed::Integer(i) => slave.set_integer(&vr, &[*i]),
        Typed::Boolean(b) => slave.set_boolean(&vr, &[*b]),
        Typed::String(s) => slave.set_string(&vr, &[s]),
    }
}

/// Reads the variable `v` of `slave` (an Enumeration as its integer value).
pub(crate) fn get(slave: &mut Slave, v: &Variable) -> Result<Value, CallError> {
    let vr = [v.vr];
    Ok(match v.kind {
        Type::Real => {
            let mut x = [0.0];
            slave.get_real(&vr, &mut x)?;
            Value::Real(x[0])
        }
        Type::Integer | Type::Enumeration(_) => {
            let mut i = [0];
            slave.get_integer(&vr, &mut i)?;
            Value::Integer(i64::from(i[0]))
        }
        Type::Boolean => Value::Boolean(slave.get_boolean(&vr)?[0]),
        Type::String => Value::String(slave.get_string(&vr)?.remove(0)),
    })
}

/// The zero of the variable's type (what a Jacobi connector starts at with
/// `Connectors::Zero`).
pub(crate) fn zero(kind: &Type) -> Value {
    match kind {
        Type::Real => Value::Real(0.0),
        Type::Integer | Type::Enumeration(_) => Value::Integer(0),
        Type::Boolean => Value::Boolean(false),
        Type::String => Value::String(String::new()),
    }
}

impl Value {
    /// As a real number (a Boolean as 0 or 1); `None` for a String.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Self::Real(x) => Some(*x),
            Self::Integer(i) => Some(*i as f64),
            Self::Boolean(b) => Some(f64::from(u8::from(*b))),
            Self::String(_) => None,
        }
    }
}
