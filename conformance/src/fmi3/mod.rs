//! The FMI 3.0 harness: load a built FMU shared object with libloading, capture its log
//! per instance (keyed by the `instanceEnvironment` pointer each instance is given),
//! drive an instance into any reachable state of the FMI 3.0 state machines, and call
//! any of the 75 `fmi3*` functions on it with valid arguments.
//!
//! The FMU under test is described by the same [`Spec`] as for FMI 2.0; its value
//! references are FMI 2.0 ones, converted with [`vr3`]. The checks built on the harness
//! are in [`checks`]; the standard's calling sequences, transcribed independently of the
//! layer, in [`standard`].

#![allow(non_snake_case)]

pub mod checks;
pub mod standard;

use std::collections::HashMap;
use std::ffi::{CStr, CString, c_void};
use std::path::PathBuf;
use std::ptr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};

pub use fmi_sys::fmi3::{self as f, Fmi3Binding, fmi3FMUState, fmi3Instance, fmi3Status};
pub use standard::State;

use crate::fmi2::{Spec, fault_injection_path, fmi2_export_fault_prefix, product_path};

pub const OK: fmi3Status = f::fmi3Status_fmi3OK;
pub const WARNING: fmi3Status = f::fmi3Status_fmi3Warning;
pub const DISCARD: fmi3Status = f::fmi3Status_fmi3Discard;
pub const ERROR: fmi3Status = f::fmi3Status_fmi3Error;
pub const FATAL: fmi3Status = f::fmi3Status_fmi3Fatal;

/// The log line of a call the state machine forbids.
pub const ILLEGAL: &str = "illegal call sequence";

/// The FMI 3.0 value reference of the Real (Float64) variable with FMI 2.0 value
/// reference `vr`.
pub fn vr3(spec: &Spec, vr: u32) -> u32 {
    let var = spec
        .info
        .reals()
        .find(|v| v.vr == vr)
        .unwrap_or_else(|| panic!("no Real with value reference {vr}"));
    spec.info.fmi3_vr(var)
}

/// The name of the Real variable with FMI 2.0 value reference `vr`.
pub fn real_name(spec: &Spec, vr: u32) -> &'static str {
    spec.info.real(vr).expect("a Real variable").name
}

// ---------------------------------------------------------------- log capture

/// What an instance logged: status and message, in order.
pub type Log = Vec<(fmi3Status, String)>;

static LOGS: OnceLock<Mutex<HashMap<usize, Log>>> = OnceLock::new();

fn log_map() -> std::sync::MutexGuard<'static, HashMap<usize, Log>> {
    LOGS.get_or_init(Default::default)
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
}

/// A new `instanceEnvironment` (a number, never dereferenced), unique in the process.
pub fn new_environment() -> usize {
    static N: AtomicUsize = AtomicUsize::new(1);
    N.fetch_add(1, Ordering::Relaxed)
}

/// The `fmi3LogMessageCallback`: files the message under its `instanceEnvironment`.
pub unsafe extern "C" fn log_message(
    environment: f::fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: f::fmi3String,
    message: f::fmi3String,
) {
    let text = if message.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes a NUL-terminated string valid during the call.
        unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned()
    };
    log_map()
        .entry(environment as usize)
        .or_default()
        .push((status, text));
}

/// Messages logged with `environment`.
pub fn logs(environment: usize) -> Log {
    log_map().get(&environment).cloned().unwrap_or_default()
}

// ---------------------------------------------------------------- the FMU under test

/// A loaded FMU shared object, through its FMI 3.0 functions.
pub struct Fmu {
    pub spec: &'static Spec,
    pub b: Fmi3Binding,
    pub path: PathBuf,
}

/// The arguments of an `fmi3Instantiate*` call, with the harness's defaults.
#[derive(Clone, Debug)]
pub struct Request {
    pub name: Option<CString>,
    pub token: Option<CString>,
    pub me: bool,
    pub event_mode_used: bool,
    pub required_intermediate: Vec<u32>,
    /// Pass the log callback (else NULL).
    pub log: bool,
    pub environment: usize,
}

impl Request {
    /// A valid request for an instance called `name` (a fresh environment).
    pub fn new(spec: &Spec, name: &str, me: bool) -> Self {
        Self {
            name: Some(CString::new(name).unwrap()),
            token: Some(spec.guid()),
            me,
            event_mode_used: false,
            required_intermediate: Vec::new(),
            log: true,
            environment: new_environment(),
        }
    }
}

impl Fmu {
    /// Load the shared object at `path`.
    pub fn load(spec: &'static Spec, path: PathBuf) -> Self {
        assert!(
            path.exists(),
            "{} missing: build it with `cargo build --release --lib -p {}` (make rust-test does)",
            path.display(),
            spec.package
        );
        // SAFETY: an FMU of this workspace; its initialisers are Rust's.
        let b =
            unsafe { Fmi3Binding::from_library(libloading::Library::new(&path).unwrap()) }.unwrap();
        Self { spec, b, path }
    }

    /// The product build of this test run.
    pub fn product(spec: &'static Spec) -> &'static Fmu {
        static FMU: OnceLock<Fmu> = OnceLock::new();
        FMU.get_or_init(|| Fmu::load(spec, product_path(spec)))
    }

    /// The fault-injection build (built on first use).
    pub fn fault_injection(spec: &'static Spec) -> &'static Fmu {
        static FMU: OnceLock<Fmu> = OnceLock::new();
        FMU.get_or_init(|| Fmu::load(spec, fault_injection_path(spec)))
    }

    /// `fmi3InstantiateModelExchange` or `fmi3InstantiateCoSimulation` as `r` asks.
    pub fn instantiate_raw(&self, r: &Request) -> fmi3Instance {
        let c_or_null = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        let log: f::fmi3LogMessageCallback = r.log.then_some(log_message);
        let env = r.environment as *mut c_void;
        let resources = c"/nonexistent/resources/".as_ptr();
        let (name, token) = (c_or_null(&r.name), c_or_null(&r.token));
        // SAFETY: valid or NULL strings, a valid callback; the FMU copies what it keeps.
        unsafe {
            if r.me {
                self.b
                    .fmi3InstantiateModelExchange(name, token, resources, false, false, env, log)
            } else {
                let intermediate = r.required_intermediate.as_ptr();
                let n = r.required_intermediate.len();
                self.b.fmi3InstantiateCoSimulation(
                    name,
                    token,
                    resources,
                    false,
                    false,
                    r.event_mode_used,
                    false,
                    intermediate,
                    n,
                    env,
                    log,
                    None,
                )
            }
        }
    }

    /// A new instance named `<prefix>#<n>` (unique).
    pub fn instance(&self, prefix: &str, me: bool) -> Inst<'_> {
        self.named(&unique_name(prefix), me)
    }

    /// A new instance with exactly this name.
    pub fn named(&self, name: &str, me: bool) -> Inst<'_> {
        self.with(Request::new(self.spec, name, me))
    }

    /// A new instance from a valid request.
    pub fn with(&self, r: Request) -> Inst<'_> {
        let c = self.instantiate_raw(&r);
        let name = r.name.map(|n| n.to_string_lossy().into_owned());
        let name = name.unwrap_or_default();
        assert!(
            !c.is_null(),
            "instantiate {name}: {:#?}",
            logs(r.environment)
        );
        Inst {
            fmu: self,
            c,
            name,
            env: r.environment,
            me: r.me,
            time: 0.0,
        }
    }

    /// An instance in `state` (StepDiscarded: `None` if the FMU has no diverging input;
    /// Fatal: from the fault-injection build).
    pub fn reach(&self, prefix: &str, me: bool, state: State) -> Option<Inst<'_>> {
        if state == State::Fatal {
            let fmu = Fmu::fault_injection(self.spec);
            let function = "fmi3ExitInitializationMode";
            let name = format!(
                "{}{function}/{}",
                fmi2_export_fault_prefix(),
                unique_name(prefix)
            );
            let mut i = fmu.named(&name, me);
            i.enter_initialization();
            assert_eq!(unsafe { fmu.b.fmi3ExitInitializationMode(i.c) }, FATAL);
            return Some(i);
        }
        self.reach_named(&unique_name(prefix), me, state)
    }

    /// An instance named `name` in `state` (not Fatal).
    pub fn reach_named(&self, name: &str, me: bool, state: State) -> Option<Inst<'_>> {
        let mut i = self.named(name, me);
        match state {
            State::Instantiated => {}
            State::InitializationMode => i.enter_initialization(),
            State::StepMode | State::EventMode => i.initialized(),
            State::ContinuousTimeMode => {
                i.initialized();
                i.ok(unsafe { self.b.fmi3EnterContinuousTimeMode(i.c) });
            }
            State::Terminated => {
                i.initialized();
                i.ok(unsafe { self.b.fmi3Terminate(i.c) });
            }
            State::Error => {
                i.initialized();
                // An argument error (not a sequence error) puts it in the Error state.
                let input = vr3(self.spec, self.spec.input);
                assert_eq!(i.set_f64(input, f64::NAN), ERROR, "{:#?}", i.logs());
            }
            State::StepDiscarded => {
                i.initialized();
                i.diverge()?;
            }
            _ => panic!("{state:?} is not reachable"),
        }
        Some(i)
    }
}

/// `<prefix>#<n>`, unique in the process.
pub fn unique_name(prefix: &str) -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    format!("{prefix}#{}", N.fetch_add(1, Ordering::Relaxed))
}

// ---------------------------------------------------------------- an instance

/// The output arguments of `fmi3DoStep`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepResult {
    pub status: fmi3Status,
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// One instance, freed on drop.
pub struct Inst<'a> {
    pub fmu: &'a Fmu,
    pub c: fmi3Instance,
    pub name: String,
    /// The `instanceEnvironment` its log is filed under.
    pub env: usize,
    pub me: bool,
    /// The FMU's current time as the driver knows it.
    pub time: f64,
}

impl Inst<'_> {
    pub fn logs(&self) -> Log {
        logs(self.env)
    }

    /// The log lines since `from` (a length of [`Self::logs`]).
    pub fn logs_since(&self, from: usize) -> Vec<String> {
        self.logs()[from..].iter().map(|(_, m)| m.clone()).collect()
    }

    /// Call `call`; it must return `status` and log a line containing every `needle`.
    #[track_caller]
    pub fn expect_all(
        &self,
        status: fmi3Status,
        needles: &[&str],
        call: impl FnOnce(&Self) -> fmi3Status,
    ) {
        let n = self.logs().len();
        let s = call(self);
        let new = self.logs_since(n);
        assert_eq!(s, status, "{}: {new:#?}", self.name);
        assert!(
            new.iter().any(|m| needles.iter().all(|n| m.contains(n))),
            "{}: no log line containing {needles:?}: {new:#?}",
            self.name
        );
    }

    /// Call `call`; it must return `status` and log a line containing `needle`.
    #[track_caller]
    pub fn expect(&self, status: fmi3Status, needle: &str, call: impl FnOnce(&Self) -> fmi3Status) {
        self.expect_all(status, &[needle], call);
    }

    #[track_caller]
    pub fn ok(&self, s: fmi3Status) {
        assert_eq!(s, OK, "{}: {:#?}", self.name, self.logs());
    }

    /// `fmi3EnterInitializationMode` at time 0, no tolerance, no stop time.
    pub fn enter_initialization(&mut self) {
        let s = unsafe {
            self.fmu
                .b
                .fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0)
        };
        self.ok(s);
        self.time = 0.0;
    }

    /// Enter and exit initialisation: Step Mode (CS) or Event Mode (ME).
    pub fn initialized(&mut self) {
        self.enter_initialization();
        self.ok(unsafe { self.fmu.b.fmi3ExitInitializationMode(self.c) });
    }

    pub fn set_f64(&self, vr: u32, value: f64) -> fmi3Status {
        unsafe { self.fmu.b.fmi3SetFloat64(self.c, &vr, 1, &value, 1) }
    }

    pub fn get_f64(&self, vr: u32) -> Result<f64, fmi3Status> {
        let mut v = f64::NAN;
        match unsafe { self.fmu.b.fmi3GetFloat64(self.c, &vr, 1, &mut v, 1) } {
            OK => Ok(v),
            s => Err(s),
        }
    }

    /// `fmi3DoStep` of size `h` from `t`, with its output arguments.
    pub fn do_step(&self, t: f64, h: f64) -> StepResult {
        let mut r = StepResult {
            last_successful_time: f64::NAN,
            ..Default::default()
        };
        r.status = unsafe {
            self.fmu.b.fmi3DoStep(
                self.c,
                t,
                h,
                true,
                &mut r.event_handling_needed,
                &mut r.terminate_simulation,
                &mut r.early_return,
                &mut r.last_successful_time,
            )
        };
        r
    }

    /// One step of the spec's size from the current time (advanced if OK).
    pub fn step(&mut self) -> fmi3Status {
        let r = self.do_step(self.time, self.fmu.spec.step);
        if r.status == OK {
            self.time += self.fmu.spec.step;
        }
        r.status
    }

    /// [`Self::step`], which must succeed.
    #[track_caller]
    pub fn step_ok(&mut self) {
        let s = self.step();
        self.ok(s);
    }

    /// Step Mode to Step Discarded with the spec's diverging input (`None` without one):
    /// `fmi3Discard` with `terminateSimulation`, and the time reached.
    pub fn diverge(&mut self) -> Option<()> {
        let (vr, value) = self.fmu.spec.diverge?;
        self.ok(self.set_f64(vr3(self.fmu.spec, vr), value));
        for _ in 0..10_000 {
            let r = self.do_step(self.time, self.fmu.spec.step);
            match r.status {
                OK => self.time += self.fmu.spec.step,
                DISCARD => {
                    assert!(r.terminate_simulation, "{r:?}");
                    assert_eq!(r.last_successful_time, self.time, "{r:?}");
                    return Some(());
                }
                s => panic!("fmi3DoStep {s}: {:#?}", self.logs()),
            }
        }
        panic!("no fmi3Discard with {vr} = {value}");
    }

    pub fn get_state(&self) -> fmi3FMUState {
        let mut s: fmi3FMUState = ptr::null_mut();
        self.ok(unsafe { self.fmu.b.fmi3GetFMUState(self.c, &mut s) });
        s
    }

    pub fn free_state(&self, mut s: fmi3FMUState) {
        self.ok(unsafe { self.fmu.b.fmi3FreeFMUState(self.c, &mut s) });
    }

    /// The serialised bytes of `s`.
    #[expect(
        clippy::not_unsafe_ptr_arg_deref,
        reason = "an FMU state handle, only passed on to the FMU (which checks it)"
    )]
    pub fn serialize(&self, s: fmi3FMUState) -> Vec<u8> {
        let b = &self.fmu.b;
        let mut size = 0;
        self.ok(unsafe { b.fmi3SerializedFMUStateSize(self.c, s, &mut size) });
        let mut bytes = vec![0u8; size];
        self.ok(unsafe { b.fmi3SerializeFMUState(self.c, s, bytes.as_mut_ptr(), size) });
        bytes
    }

    /// `fmi3DeserializeFMUState` of `bytes`.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<fmi3FMUState, fmi3Status> {
        let mut s: fmi3FMUState = ptr::null_mut();
        let b = &self.fmu.b;
        match unsafe { b.fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut s) } {
            OK => Ok(s),
            status => Err(status),
        }
    }

    /// Whether `call` is rejected as a call-sequence error.
    pub fn illegal(&self, call: impl FnOnce(&Self) -> fmi3Status) -> bool {
        let n = self.logs().len();
        let s = call(self);
        s == ERROR && self.logs_since(n).iter().any(|m| m.contains(ILLEGAL))
    }

    /// Check with calls whose cells tell the states apart that the instance is in the
    /// Error state (Terminated after an error: the columns are the same):
    /// `fmi3GetFloat64` allowed (not Fatal), `fmi3SetFloat64` not (not Instantiated,
    /// Initialization, Step, Event or Continuous-Time Mode), `fmi3Terminate` not (not
    /// Step Discarded).
    #[track_caller]
    pub fn assert_error_state(&self) {
        let b = &self.fmu.b;
        let input = vr3(self.fmu.spec, self.fmu.spec.input);
        let mut v = 0.0;
        assert!(!self.illegal(|i| unsafe { b.fmi3GetFloat64(i.c, &input, 1, &mut v, 1) }));
        assert!(self.illegal(|i| unsafe { b.fmi3SetFloat64(i.c, &input, 1, &0.0, 1) }));
        assert!(self.illegal(|i| unsafe { b.fmi3Terminate(i.c) }));
    }

    /// Check that the instance is in the Fatal state: even what Error allows is refused.
    #[track_caller]
    pub fn assert_fatal_state(&self) {
        let b = &self.fmu.b;
        let input = vr3(self.fmu.spec, self.fmu.spec.input);
        let mut v = 0.0;
        assert!(self.illegal(|i| unsafe { b.fmi3GetFloat64(i.c, &input, 1, &mut v, 1) }));
        assert!(self.illegal(|i| unsafe { b.fmi3Reset(i.c) }));
        assert!(self.illegal(|i| unsafe { b.fmi3SetDebugLogging(i.c, true, 0, ptr::null()) }));
    }

    /// Free now (`fmi3FreeInstance`).
    pub fn free(self) {
        drop(self)
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance of this library, freed exactly once.
        unsafe { self.fmu.b.fmi3FreeInstance(self.c) }
    }
}

// ---------------------------------------------------------------- the 75 functions

/// Every function of the FMI 3.0 headers (`fmi3FunctionTypes.h`), which the same shared
/// object exports beside FMI 2.0's.
pub const FUNCTIONS3: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// Valid arguments that do not come from the instance under test: an FMU state and its
/// serialised bytes from a donor instance of the same library and interface, and a
/// valid continuous-state vector.
pub struct Donor<'a> {
    pub inst: Inst<'a>,
    pub state: fmi3FMUState,
    pub bytes: Vec<u8>,
    pub x: Vec<f64>,
}

impl<'a> Donor<'a> {
    pub fn new(fmu: &'a Fmu, me: bool) -> Self {
        let mut inst = fmu.instance("donor", me);
        let state = inst.get_state();
        let bytes = inst.serialize(state);
        let mut x = vec![0.0; fmu.spec.info.n_states];
        if me {
            inst.initialized();
            inst.ok(unsafe {
                fmu.b
                    .fmi3GetContinuousStates(inst.c, x.as_mut_ptr(), x.len())
            });
        }
        Self {
            inst,
            state,
            bytes,
            x,
        }
    }

    /// A new FMU state (a copy of the donor's), owned by the caller.
    pub fn fresh_state(&self) -> fmi3FMUState {
        self.inst
            .deserialize(&self.bytes)
            .expect("the donor's bytes")
    }

    /// Free an FMU state of this library through the donor (NULL: nothing).
    pub fn free_state(&self, s: fmi3FMUState) {
        if !s.is_null() {
            self.inst.free_state(s);
        }
    }
}

impl Drop for Donor<'_> {
    fn drop(&mut self) {
        self.free_state(self.state);
    }
}

/// The result of calling one function.
pub enum Called {
    /// A function with a status.
    Status(fmi3Status),
    /// `fmi3GetVersion`, `fmi3Instantiate*` (no instance): the result was as the
    /// standard specifies.
    NoInstance,
    /// `fmi3FreeInstance`: the instance is gone.
    Freed,
}

/// Call `function` on `inst` with valid arguments (`donor`: of the same library and
/// interface). Frees what the call hands out.
pub fn call(function: &str, inst: &mut Inst, donor: &Donor) -> Called {
    if let Some(called) = call_without_status(function, inst) {
        return called;
    }
    let s = call_modes(function, inst)
        .or_else(|| call_values(function, inst))
        .or_else(|| call_fmu_states(function, inst, donor))
        .or_else(|| call_clocks(function, inst))
        .or_else(|| call_models(function, inst, donor))
        .unwrap_or_else(|| panic!("unknown function {function}"));
    Called::Status(s)
}

/// The functions without an instance, and `fmi3FreeInstance`.
fn call_without_status(function: &str, inst: &Inst) -> Option<Called> {
    let fmu = inst.fmu;
    let b = &fmu.b;
    match function {
        "fmi3GetVersion" => {
            // SAFETY: a static NUL-terminated string.
            assert_eq!(unsafe { CStr::from_ptr(b.fmi3GetVersion()) }, c"3.0");
        }
        "fmi3InstantiateModelExchange" if fmu.spec.info.model_exchange => {
            fmu.instance("another", true).free();
        }
        "fmi3InstantiateModelExchange" => {
            let r = Request::new(fmu.spec, &unique_name("no ME"), true);
            assert!(fmu.instantiate_raw(&r).is_null());
        }
        "fmi3InstantiateCoSimulation" => fmu.instance("another", false).free(),
        "fmi3InstantiateScheduledExecution" => {
            assert!(
                instantiate_scheduled_execution(fmu, &unique_name("SE"))
                    .0
                    .is_null()
            );
        }
        "fmi3FreeInstance" => return Some(Called::Freed),
        _ => return None,
    }
    Some(Called::NoInstance)
}

/// `fmi3InstantiateScheduledExecution` with valid arguments, and the environment its
/// log is filed under.
pub fn instantiate_scheduled_execution(fmu: &Fmu, name: &str) -> (fmi3Instance, usize) {
    let r = Request::new(fmu.spec, name, false);
    let name = r.name.as_ref().unwrap();
    let token = r.token.as_ref().unwrap();
    let env = r.environment as *mut c_void;
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        fmu.b.fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            env,
            Some(log_message),
            None,
            None,
            None,
        )
    };
    (c, r.environment)
}

/// The functions that change the mode (and those of modes never entered).
fn call_modes(function: &str, inst: &Inst) -> Option<fmi3Status> {
    let (b, c) = (&inst.fmu.b, inst.c);
    let mut flags = [false; 5];
    let mut next = 0.0;
    // SAFETY: valid arguments for a live instance.
    Some(unsafe {
        match function {
            "fmi3SetDebugLogging" => b.fmi3SetDebugLogging(c, true, 0, ptr::null()),
            "fmi3EnterInitializationMode" => {
                b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0)
            }
            "fmi3ExitInitializationMode" => b.fmi3ExitInitializationMode(c),
            "fmi3EnterEventMode" => b.fmi3EnterEventMode(c),
            "fmi3Terminate" => b.fmi3Terminate(c),
            "fmi3Reset" => b.fmi3Reset(c),
            "fmi3EnterConfigurationMode" => b.fmi3EnterConfigurationMode(c),
            "fmi3ExitConfigurationMode" => b.fmi3ExitConfigurationMode(c),
            "fmi3EvaluateDiscreteStates" => b.fmi3EvaluateDiscreteStates(c),
            "fmi3UpdateDiscreteStates" => {
                let [a, t, n, v, d] = &mut flags;
                b.fmi3UpdateDiscreteStates(c, a, t, n, v, d, &mut next)
            }
            "fmi3EnterContinuousTimeMode" => b.fmi3EnterContinuousTimeMode(c),
            "fmi3EnterStepMode" => b.fmi3EnterStepMode(c),
            _ => return None,
        }
    })
}

/// `fmi3Get*` / `fmi3Set*`: Float64 with the spec's input, every other type with no
/// value references (this FMU need not have variables of the type).
fn call_values(function: &str, inst: &Inst) -> Option<fmi3Status> {
    let (b, c) = (&inst.fmu.b, inst.c);
    let input = [vr3(inst.fmu.spec, inst.fmu.spec.input)];
    let none = input.as_ptr(); // passed with nValueReferences = 0
    macro_rules! get {
        ($f:ident, $zero:expr) => {{
            let mut v = [$zero];
            b.$f(c, none, 0, v.as_mut_ptr(), 0)
        }};
    }
    macro_rules! set {
        ($f:ident, $zero:expr) => {{
            let v = [$zero];
            b.$f(c, none, 0, v.as_ptr(), 0)
        }};
    }
    let (mut sizes, mut binary): ([usize; 1], [f::fmi3Binary; 1]) = ([0], [ptr::null()]);
    let mut real = [0.0f64];
    // SAFETY: every pointer is valid for the length passed.
    Some(unsafe {
        match function {
            "fmi3GetFloat32" => get!(fmi3GetFloat32, 0f32),
            "fmi3GetFloat64" => b.fmi3GetFloat64(c, input.as_ptr(), 1, real.as_mut_ptr(), 1),
            "fmi3GetInt8" => get!(fmi3GetInt8, 0i8),
            "fmi3GetUInt8" => get!(fmi3GetUInt8, 0u8),
            "fmi3GetInt16" => get!(fmi3GetInt16, 0i16),
            "fmi3GetUInt16" => get!(fmi3GetUInt16, 0u16),
            "fmi3GetInt32" => get!(fmi3GetInt32, 0i32),
            "fmi3GetUInt32" => get!(fmi3GetUInt32, 0u32),
            "fmi3GetInt64" => get!(fmi3GetInt64, 0i64),
            "fmi3GetUInt64" => get!(fmi3GetUInt64, 0u64),
            "fmi3GetBoolean" => get!(fmi3GetBoolean, false),
            "fmi3GetString" => get!(fmi3GetString, ptr::null()),
            "fmi3GetBinary" => {
                b.fmi3GetBinary(c, none, 0, sizes.as_mut_ptr(), binary.as_mut_ptr(), 0)
            }
            "fmi3GetClock" => b.fmi3GetClock(c, none, 0, [false].as_mut_ptr()),
            "fmi3SetFloat32" => set!(fmi3SetFloat32, 0f32),
            "fmi3SetFloat64" => b.fmi3SetFloat64(c, input.as_ptr(), 1, &0.0, 1),
            "fmi3SetInt8" => set!(fmi3SetInt8, 0i8),
            "fmi3SetUInt8" => set!(fmi3SetUInt8, 0u8),
            "fmi3SetInt16" => set!(fmi3SetInt16, 0i16),
            "fmi3SetUInt16" => set!(fmi3SetUInt16, 0u16),
            "fmi3SetInt32" => set!(fmi3SetInt32, 0i32),
            "fmi3SetUInt32" => set!(fmi3SetUInt32, 0u32),
            "fmi3SetInt64" => set!(fmi3SetInt64, 0i64),
            "fmi3SetUInt64" => set!(fmi3SetUInt64, 0u64),
            "fmi3SetBoolean" => set!(fmi3SetBoolean, false),
            "fmi3SetString" => set!(fmi3SetString, c"".as_ptr()),
            "fmi3SetBinary" => b.fmi3SetBinary(c, none, 0, sizes.as_ptr(), binary.as_ptr(), 0),
            "fmi3SetClock" => b.fmi3SetClock(c, none, 0, [false].as_ptr()),
            _ => return None,
        }
    })
}

/// FMU states, variable dependencies and partial derivatives.
fn call_fmu_states(function: &str, inst: &Inst, donor: &Donor) -> Option<fmi3Status> {
    let (b, c) = (&inst.fmu.b, inst.c);
    let spec = inst.fmu.spec;
    let output = vr3(spec, spec.output);
    let (unknown, known) = spec.partial();
    let (unknown, known) = (vr3(spec, unknown), vr3(spec, known));
    let mut real = [0.0f64];
    let (mut n, mut vr, mut kind) = ([0usize; 2], [0u32], [0 as f::fmi3DependencyKind]);
    // SAFETY: every pointer is valid for the length passed; FMU states come from this
    // library.
    Some(unsafe {
        match function {
            "fmi3GetFMUState" => {
                let mut st: fmi3FMUState = ptr::null_mut();
                let s = b.fmi3GetFMUState(c, &mut st);
                donor.free_state(st);
                s
            }
            "fmi3SetFMUState" => b.fmi3SetFMUState(c, donor.state),
            "fmi3FreeFMUState" => {
                let mut st = donor.fresh_state();
                let s = b.fmi3FreeFMUState(c, &mut st);
                donor.free_state(st);
                s
            }
            "fmi3SerializedFMUStateSize" => b.fmi3SerializedFMUStateSize(c, donor.state, &mut n[0]),
            "fmi3SerializeFMUState" => {
                let mut bytes = vec![0u8; donor.bytes.len()];
                b.fmi3SerializeFMUState(c, donor.state, bytes.as_mut_ptr(), bytes.len())
            }
            "fmi3DeserializeFMUState" => {
                let mut st: fmi3FMUState = ptr::null_mut();
                let bytes = &donor.bytes;
                let s = b.fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut st);
                donor.free_state(st);
                s
            }
            "fmi3GetNumberOfVariableDependencies" => {
                b.fmi3GetNumberOfVariableDependencies(c, output, &mut n[0])
            }
            "fmi3GetVariableDependencies" => {
                let [d, i] = &mut n;
                b.fmi3GetVariableDependencies(
                    c,
                    output,
                    d,
                    vr.as_mut_ptr(),
                    i,
                    kind.as_mut_ptr(),
                    0,
                )
            }
            "fmi3GetDirectionalDerivative" => b.fmi3GetDirectionalDerivative(
                c,
                &unknown,
                1,
                &known,
                1,
                &1.0,
                1,
                real.as_mut_ptr(),
                1,
            ),
            "fmi3GetAdjointDerivative" => {
                b.fmi3GetAdjointDerivative(c, &unknown, 1, &known, 1, &1.0, 1, real.as_mut_ptr(), 1)
            }
            "fmi3GetOutputDerivatives" => {
                b.fmi3GetOutputDerivatives(c, &output, 1, &1, real.as_mut_ptr(), 1)
            }
            _ => return None,
        }
    })
}

/// The Clock functions, with no value references (the FMU has no Clocks).
fn call_clocks(function: &str, inst: &Inst) -> Option<fmi3Status> {
    let (b, c) = (&inst.fmu.b, inst.c);
    let vr = [0u32];
    let none = vr.as_ptr(); // passed with nValueReferences = 0
    let (mut real, mut counter, mut resolution) = ([0.0f64], [0u64], [1u64]);
    let mut qualifier = [0 as f::fmi3IntervalQualifier];
    let (r, n, d, q) = (
        real.as_mut_ptr(),
        counter.as_mut_ptr(),
        resolution.as_mut_ptr(),
        qualifier.as_mut_ptr(),
    );
    // SAFETY: every pointer is valid for the (zero) length passed.
    Some(unsafe {
        match function {
            "fmi3GetIntervalDecimal" => b.fmi3GetIntervalDecimal(c, none, 0, r, q),
            "fmi3GetIntervalFraction" => b.fmi3GetIntervalFraction(c, none, 0, n, d, q),
            "fmi3GetShiftDecimal" => b.fmi3GetShiftDecimal(c, none, 0, r),
            "fmi3GetShiftFraction" => b.fmi3GetShiftFraction(c, none, 0, n, d),
            "fmi3SetIntervalDecimal" => b.fmi3SetIntervalDecimal(c, none, 0, r),
            "fmi3SetIntervalFraction" => b.fmi3SetIntervalFraction(c, none, 0, n, d),
            "fmi3SetShiftDecimal" => b.fmi3SetShiftDecimal(c, none, 0, r),
            "fmi3SetShiftFraction" => b.fmi3SetShiftFraction(c, none, 0, n, d),
            "fmi3ActivateModelPartition" => b.fmi3ActivateModelPartition(c, 0, inst.time),
            _ => return None,
        }
    })
}

/// The Model Exchange functions of the model equations, and `fmi3DoStep`.
fn call_models(function: &str, inst: &Inst, donor: &Donor) -> Option<fmi3Status> {
    let (b, c) = (&inst.fmu.b, inst.c);
    let info = inst.fmu.spec.info;
    let (nx, nz) = (info.n_states, info.n_event_indicators);
    let mut buf = vec![0.0f64; nx.max(nz).max(1)];
    let mut n = 0usize;
    let (mut enter, mut terminate) = (false, false);
    // SAFETY: every pointer is valid for the length passed.
    Some(unsafe {
        match function {
            "fmi3CompletedIntegratorStep" => {
                b.fmi3CompletedIntegratorStep(c, true, &mut enter, &mut terminate)
            }
            "fmi3SetTime" => b.fmi3SetTime(c, inst.time),
            "fmi3SetContinuousStates" => b.fmi3SetContinuousStates(c, donor.x.as_ptr(), nx),
            "fmi3GetContinuousStateDerivatives" => {
                b.fmi3GetContinuousStateDerivatives(c, buf.as_mut_ptr(), nx)
            }
            "fmi3GetEventIndicators" => b.fmi3GetEventIndicators(c, buf.as_mut_ptr(), nz),
            "fmi3GetContinuousStates" => b.fmi3GetContinuousStates(c, buf.as_mut_ptr(), nx),
            "fmi3GetNominalsOfContinuousStates" => {
                b.fmi3GetNominalsOfContinuousStates(c, buf.as_mut_ptr(), nx)
            }
            "fmi3GetNumberOfEventIndicators" => b.fmi3GetNumberOfEventIndicators(c, &mut n),
            "fmi3GetNumberOfContinuousStates" => b.fmi3GetNumberOfContinuousStates(c, &mut n),
            "fmi3DoStep" => return Some(inst.do_step(inst.time, inst.fmu.spec.step).status),
            _ => return None,
        }
    })
}
