//! The fuzz input: a bounded sequence of FMI calls with arbitrary arguments, decoded
//! from the fuzzer's bytes with `arbitrary`.

use super::*;
use std::ffi::{CString, c_char};
use std::ptr;

use arbitrary::{Arbitrary, Unstructured};

/// The decoded fuzz input: a prologue (so that short inputs already reach stepping)
/// and a bounded list of operations.
#[derive(Debug)]
pub struct Ops(pub Vec<Op>);

impl<'a> Arbitrary<'a> for Ops {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        let instance = |fmu_type| {
            Op::Instantiate(InstantiateArgs {
                name: Str::Plain,
                fmu_type,
                guid: Guid::Right,
                resource: Str::Plain,
                no_logger: false,
                alloc: false,
                env: false,
                no_callbacks: false,
                visible: false,
                logging_on: false,
            })
        };
        let cs = || instance(FmuType::Cs);
        let me = || instance(FmuType::Me);
        let mut ops = match u.arbitrary::<u8>().unwrap_or(0) >> 5 {
            0 | 1 => vec![],
            2 => vec![cs()],
            3 | 4 => vec![cs(), Op::Boot(0, None)],
            5 => vec![me(), Op::Boot(0, None)],
            6 => vec![cs(), Op::Boot(0, None), me(), Op::Boot(1, None)],
            _ => vec![
                cs(),
                Op::Boot(0, None),
                Op::DoStep(StepArgs {
                    i: 0,
                    at_current: true,
                    t: Real::Zero,
                    h: StepSize::Ms(9),
                    steps: 1,
                }),
            ],
        };
        while ops.len() < MAX_OPS && !u.is_empty() {
            ops.push(Op::arbitrary(u)?);
        }
        Ok(Ops(ops))
    }
}

/// A string argument.
#[derive(Arbitrary, Debug, Clone)]
pub enum Str {
    Null,
    Empty,
    Plain,
    /// printf conversions: the FMU must not pass our strings as a format.
    Percent,
    Long,
    NonUtf8,
    Text(String),
}

impl Str {
    pub(crate) fn make(&self, plain: &str) -> Option<CString> {
        let s: Vec<u8> = match self {
            Str::Null => return None,
            Str::Empty => vec![],
            Str::Plain => plain.as_bytes().to_vec(),
            Str::Percent => b"%s%s%n%d%x%%%999999999s".to_vec(),
            Str::Long => vec![b'x'; 5000],
            Str::NonUtf8 => vec![0xff, 0xfe, b'a', 0xc3],
            Str::Text(t) => t.bytes().filter(|&b| b != 0).take(200).collect(),
        };
        Some(CString::new(s).unwrap())
    }
}

pub(crate) fn ptr_of(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(ptr::null(), |s| s.as_ptr())
}

/// A Real argument: mostly sensible, sometimes extreme.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Real {
    /// The variable's start value (or 1) times `1 + k/1000`.
    NearStart(i8),
    Small(i16),
    Any(f64),
    Zero,
    NegZero,
    Nan,
    Inf,
    NegInf,
    Huge,
    NegHuge,
    Tiny,
    Max,
}

impl Real {
    pub(crate) fn value(self, start: f64) -> f64 {
        match self {
            Real::NearStart(k) => start * (1.0 + k as f64 / 1000.0),
            Real::Small(k) => k as f64 / 100.0,
            Real::Any(x) => x,
            Real::Zero => 0.0,
            Real::NegZero => -0.0,
            Real::Nan => f64::NAN,
            Real::Inf => f64::INFINITY,
            Real::NegInf => f64::NEG_INFINITY,
            Real::Huge => 1e300,
            Real::NegHuge => -1e300,
            Real::Tiny => 5e-324,
            Real::Max => f64::MAX,
        }
    }
}

/// A step size: mostly short, sometimes invalid. Long finite steps are left out on
/// purpose (the integrators would take seconds: a timeout, not a bug).
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum StepSize {
    Ms(u8),
    Zero,
    Negative(u8),
    Nan,
    Inf,
    NegInf,
    Tiny,
    Huge,
}

impl StepSize {
    pub(crate) fn value(self) -> f64 {
        match self {
            StepSize::Ms(k) => (k as f64 + 1.0) * 1e-3,
            StepSize::Zero => 0.0,
            StepSize::Negative(k) => -(k as f64 + 1.0) * 1e-3,
            StepSize::Nan => f64::NAN,
            StepSize::Inf => f64::INFINITY,
            StepSize::NegInf => f64::NEG_INFINITY,
            StepSize::Tiny => 1e-300,
            StepSize::Huge => 1e300,
        }
    }
}

/// A value reference: mostly one of the table's (of the right type), sometimes any.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct Vr {
    pub(crate) sel: u8,
    pub(crate) idx: u16,
    pub(crate) raw: u32,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Guid {
    Right,
    OtherModel,
    Wrong,
    Null,
    Mangled(u8),
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum FmuType {
    Cs,
    Me,
    Raw(u32),
}

/// A serialised state to deserialise.
#[derive(Arbitrary, Debug, Clone)]
pub enum Blob {
    /// A blob serialised earlier, possibly mutated; `fix` recomputes the checksum so
    /// the mutation reaches the decoder behind it.
    Stored {
        idx: u8,
        flips: Vec<(u16, u8)>,
        truncate: Option<u16>,
        fix: bool,
    },
    Raw(Vec<u8>),
    Null(u8),
}

/// The arguments of fmi2Instantiate.
#[derive(Arbitrary, Debug, Clone)]
pub struct InstantiateArgs {
    pub(crate) name: Str,
    pub(crate) fmu_type: FmuType,
    pub(crate) guid: Guid,
    pub(crate) resource: Str,
    pub(crate) no_logger: bool,
    pub(crate) alloc: bool,
    pub(crate) env: bool,
    pub(crate) no_callbacks: bool,
    pub(crate) visible: bool,
    pub(crate) logging_on: bool,
}

/// The arguments of fmi2SetupExperiment (and the instance).
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct SetupArgs {
    pub(crate) i: u8,
    pub(crate) tol_defined: bool,
    pub(crate) tol: Real,
    pub(crate) start: Real,
    pub(crate) stop_defined: bool,
    pub(crate) stop: Real,
}

/// 1 + `steps % 4` fmi2DoStep calls of `h` in a row, at the instance's time or at `t`.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct StepArgs {
    pub(crate) i: u8,
    pub(crate) at_current: bool,
    pub(crate) t: Real,
    pub(crate) h: StepSize,
    pub(crate) steps: u8,
}

/// One FMI call (or a short, well-formed sequence to get deeper quickly).
#[derive(Arbitrary, Debug, Clone)]
pub enum Op {
    Instantiate(InstantiateArgs),
    Free(u8),
    /// setupExperiment + enterInitializationMode + exitInitializationMode.
    Boot(u8, Option<Real>),
    SetupExperiment(SetupArgs),
    EnterInit(u8),
    ExitInit(u8),
    Terminate(u8),
    Reset(u8),
    SetDebugLogging {
        i: u8,
        on: bool,
        cats: Vec<Str>,
        null_array: bool,
    },
    SetReal {
        i: u8,
        vars: Vec<(Vr, Real)>,
    },
    GetReal {
        i: u8,
        vrs: Vec<Vr>,
        null_values: bool,
    },
    SetInteger {
        i: u8,
        vars: Vec<(Vr, i32)>,
    },
    GetInteger {
        i: u8,
        vrs: Vec<Vr>,
    },
    SetBoolean {
        i: u8,
        vars: Vec<(Vr, i32)>,
    },
    GetBoolean {
        i: u8,
        vrs: Vec<Vr>,
    },
    SetString {
        i: u8,
        vars: Vec<(Vr, Str)>,
    },
    GetString {
        i: u8,
        vrs: Vec<Vr>,
    },
    DoStep(StepArgs),
    CancelStep(u8),
    Status {
        i: u8,
        which: u8,
        kind: u32,
        null: bool,
    },
    GetState {
        i: u8,
        reuse: Option<u8>,
        null_ptr: bool,
    },
    SetState {
        i: u8,
        slot: u8,
    },
    FreeState {
        i: u8,
        slot: Option<u8>,
    },
    StateSize {
        i: u8,
        slot: u8,
    },
    Serialize {
        i: u8,
        slot: u8,
        size_delta: i8,
    },
    Deserialize {
        i: u8,
        blob: Blob,
        reuse: Option<u8>,
    },
    SetTime {
        i: u8,
        t: Real,
    },
    SetContinuousStates {
        i: u8,
        x: Vec<Real>,
        n: Option<u8>,
        null: bool,
    },
    /// getDerivatives / getEventIndicators / getContinuousStates / getNominals.
    GetMeArray {
        i: u8,
        which: u8,
        n: Option<u8>,
        null: bool,
    },
    EnterEventMode(u8),
    NewDiscreteStates {
        i: u8,
        null: bool,
    },
    EnterContinuousTimeMode(u8),
    CompletedIntegratorStep {
        i: u8,
        null: bool,
    },
    DirectionalDerivative {
        i: u8,
        unknown: Vec<Vr>,
        known: Vec<(Vr, Real)>,
    },
    InputDerivatives {
        i: u8,
        vars: Vec<(Vr, i32, Real)>,
        get: bool,
    },
    Platform,
}
