//! The FMI 3.0 fuzz input: a bounded sequence of `fmi3*` calls with arbitrary arguments,
//! decoded from the fuzzer's bytes with `arbitrary`. The argument types of FMI 2.0
//! (strings, Reals, step sizes, value references, tokens, blobs, the experiment) are
//! reused; what is new is FMI 3.0's.

use crate::{Blob, Guid, MAX_OPS, Real, SetupArgs, StepArgs, StepSize, Str, Vr};

use arbitrary::{Arbitrary, Unstructured};

/// The decoded fuzz input: a prologue (so that short inputs already reach stepping and
/// Continuous-Time Mode) and a bounded list of operations.
#[derive(Debug)]
pub struct Ops(pub Vec<Op>);

impl<'a> Arbitrary<'a> for Ops {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        let mut ops = prologue(u.arbitrary::<u8>().unwrap_or(0) >> 5);
        while ops.len() < MAX_OPS && !u.is_empty() {
            ops.push(Op::arbitrary(u)?);
        }
        Ok(Ops(ops))
    }
}

/// The prologue `k` (0..8): none, a Co-Simulation instance, a booted one, a booted Model
/// Exchange instance in Continuous-Time Mode, both, or a CS instance after one step.
fn prologue(k: u8) -> Vec<Op> {
    let instance = |kind| {
        Op::Instantiate(InstantiateArgs {
            kind,
            name: Str::Plain,
            token: Guid::Right,
            resource: Str::Plain,
            no_logger: false,
            env: false,
            visible: false,
            logging_on: false,
        })
    };
    let cs = || instance(InstanceKind::Cs(CsArgs::default()));
    let me = || instance(InstanceKind::Me);
    let boot = |i| Op::Boot(i, None);
    match k {
        0 | 1 => vec![],
        2 => vec![cs()],
        3 | 4 => vec![cs(), boot(0)],
        5 => vec![me(), boot(0), Op::EnterContinuousTimeMode(0)],
        6 => vec![cs(), boot(0), me(), boot(1)],
        _ => vec![
            cs(),
            boot(0),
            Op::DoStep(Step3Args {
                step: StepArgs {
                    i: 0,
                    at_current: true,
                    t: Real::Zero,
                    h: StepSize::Ms(9),
                    steps: 1,
                },
                no_set_prior: false,
                nulls: None,
            }),
        ],
    }
}

/// The interface-specific arguments of `fmi3InstantiateCoSimulation`; all false / empty
/// is what this FMU supports.
#[derive(Arbitrary, Debug, Clone, Default)]
pub struct CsArgs {
    pub(crate) event_mode_used: bool,
    pub(crate) early_return_allowed: bool,
    /// Required intermediate variables: `None` none, else these (at most `MAX_LEN`), or a
    /// NULL array of `n` if `null` (n = 0 included).
    pub(crate) required: Option<(Vec<Vr>, bool, u8)>,
    pub(crate) intermediate_update: bool,
}

/// Which `fmi3Instantiate*`.
#[derive(Arbitrary, Debug, Clone)]
pub enum InstanceKind {
    Cs(CsArgs),
    Me,
    /// `fmi3InstantiateScheduledExecution`, with or without its callbacks.
    Scheduled(bool),
}

/// The arguments of the `fmi3Instantiate*` functions.
#[derive(Arbitrary, Debug, Clone)]
pub struct InstantiateArgs {
    pub(crate) kind: InstanceKind,
    pub(crate) name: Str,
    pub(crate) token: Guid,
    pub(crate) resource: Str,
    /// A NULL `logMessage` (allowed by FMI 3.0).
    pub(crate) no_logger: bool,
    pub(crate) env: bool,
    pub(crate) visible: bool,
    pub(crate) logging_on: bool,
}

/// How a Get/Set call's arrays are passed: right, with `nValues` other than the number
/// of value references (the variables are scalars: `nValues` must equal it), or with a
/// NULL value-reference or value array.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Shape {
    Right,
    NValues(u8),
    NullVrs,
    NullValues,
}

/// An integer argument: mostly small, sometimes any (Int64 beyond `i32` included).
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Int {
    Small(i8),
    Any(i64),
}

impl Int {
    pub(crate) fn value(self) -> i64 {
        match self {
            Int::Small(k) => (k % 8) as i64,
            Int::Any(x) => x,
        }
    }
}

/// 1 to 4 `fmi3DoStep` calls; output arguments all valid (`nulls` = `None`) or NULL
/// where bit k of `nulls` is set (eventHandlingNeeded, terminateSimulation,
/// earlyReturn, lastSuccessfulTime).
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct Step3Args {
    pub(crate) step: StepArgs,
    pub(crate) no_set_prior: bool,
    pub(crate) nulls: Option<u8>,
}

/// The arguments of the optional functions this FMU does not provide (each answers
/// fmi3Error after its state check).
#[derive(Arbitrary, Debug, Clone)]
pub struct UnsupportedArgs {
    pub(crate) i: u8,
    pub(crate) which: u8,
    pub(crate) vr: Vr,
    pub(crate) n: u8,
    pub(crate) null: bool,
}

/// One FMI 3.0 call (or a short, well-formed sequence to get deeper quickly).
#[derive(Arbitrary, Debug, Clone)]
pub enum Op {
    Instantiate(InstantiateArgs),
    Free(u8),
    /// enterInitializationMode (start time 0 or the given one) + exitInitializationMode.
    Boot(u8, Option<Real>),
    /// fmi3EnterInitializationMode with this experiment (its instance `i`).
    EnterInit(SetupArgs),
    ExitInit(u8),
    Terminate(u8),
    Reset(u8),
    SetDebugLogging {
        i: u8,
        on: bool,
        cats: Vec<Str>,
        null_array: bool,
    },
    SetFloat64 {
        i: u8,
        vars: Vec<(Vr, Real)>,
        shape: Shape,
    },
    GetFloat64 {
        i: u8,
        vrs: Vec<Vr>,
        shape: Shape,
    },
    SetInt32 {
        i: u8,
        vars: Vec<(Vr, Int)>,
        shape: Shape,
    },
    GetInt32 {
        i: u8,
        vrs: Vec<Vr>,
        shape: Shape,
    },
    /// Enumerations.
    SetInt64 {
        i: u8,
        vars: Vec<(Vr, Int)>,
        shape: Shape,
    },
    GetInt64 {
        i: u8,
        vrs: Vec<Vr>,
        shape: Shape,
    },
    SetBoolean {
        i: u8,
        vars: Vec<(Vr, bool)>,
        shape: Shape,
    },
    GetBoolean {
        i: u8,
        vrs: Vec<Vr>,
        shape: Shape,
    },
    /// Get/Set of a type no variable has (Float32, …, String, Binary, Clock, the Clock
    /// intervals and shifts): function `which`, `vrs` (n = 0 included).
    Absent {
        i: u8,
        which: u8,
        vrs: Vec<Vr>,
        shape: Shape,
    },
    DoStep(Step3Args),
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
        null: bool,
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
    /// GetContinuousStateDerivatives / GetEventIndicators / GetContinuousStates /
    /// GetNominalsOfContinuousStates (`which`).
    GetMeArray {
        i: u8,
        which: u8,
        n: Option<u8>,
        null: bool,
    },
    /// GetNumberOfContinuousStates / GetNumberOfEventIndicators.
    GetNumber {
        i: u8,
        states: bool,
        null: bool,
    },
    EnterEventMode(u8),
    /// Output arguments valid (`None`) or NULL where bit k of the mask is set.
    UpdateDiscreteStates {
        i: u8,
        nulls: Option<u8>,
    },
    EnterContinuousTimeMode(u8),
    CompletedIntegratorStep {
        i: u8,
        no_set_prior: bool,
        nulls: Option<u8>,
    },
    Unsupported(UnsupportedArgs),
    Version,
}
