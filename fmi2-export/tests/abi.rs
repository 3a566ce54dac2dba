//! The example FMU (`examples/oscillator/`), loaded with libloading and driven through its
//! C ABI, as an importer would.
//!
//! `cargo test -p fmi2-export` builds the example first (cargo builds examples for
//! `cargo test`); the shared object is found next to the test executable's directory.
//! Log messages reach the `log` crate through fmi-sys's C logger (`callback_logger_handler`
//! formats printf-style, so `%` escaping is exercised) and are captured per instance name.

#![allow(non_snake_case)]

/// The shared harness of the FMU crates' conformance tests (for its list of functions).
use fmi_conformance::fmi2 as common;

#[path = "../examples/oscillator/model.rs"]
#[allow(dead_code)]
mod model;

use std::ffi::{CString, c_char};
use std::path::PathBuf;
use std::ptr;
use std::sync::{Mutex, OnceLock};

use fmi2_export::Model;
use fmi2_export::fmi_sys::fmi2::{self as f, Fmi2Binding, fmi2Component, fmi2FMUstate, fmi2Status};
use model::Oscillator;

/// The value reference of the example's variable `name`.
fn vr(name: &str) -> u32 {
    Oscillator::info()
        .vr(name)
        .expect("a variable of the example")
}

const OK: fmi2Status = f::fmi2Status_fmi2OK;
const DISCARD: fmi2Status = f::fmi2Status_fmi2Discard;
const ERROR: fmi2Status = f::fmi2Status_fmi2Error;
const FATAL: fmi2Status = f::fmi2Status_fmi2Fatal;

// ---------------------------------------------------------------- log capture

static LOGS: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let entry = (
            record.target().to_owned(),
            record.level(),
            record.args().to_string(),
        );
        LOGS.lock().unwrap().push(entry);
    }
    fn flush(&self) {}
}

/// Messages logged for `instance` (fmi-sys maps fmi2OK to Info, Warning to Warn,
/// Discard to Trace, Error and Fatal to Error).
fn logs(instance: &str) -> Vec<(log::Level, String)> {
    LOGS.lock()
        .unwrap()
        .iter()
        .filter(|(i, _, _)| i == instance)
        .map(|(_, l, m)| (*l, m.clone()))
        .collect()
}

#[track_caller]
fn assert_logged(instance: &str, level: log::Level, needle: &str) {
    let logs = logs(instance);
    assert!(
        logs.iter().any(|(l, m)| *l == level && m.contains(needle)),
        "no {level} log containing {needle:?} for {instance}: {logs:#?}"
    );
}

// ---------------------------------------------------------------- the FMU

fn library_path() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(|deps| deps.parent()).unwrap();
    let name = format!(
        "{}oscillator{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    profile_dir.join("examples").join(name)
}

fn fmu() -> &'static Fmi2Binding {
    static FMU: OnceLock<Fmi2Binding> = OnceLock::new();
    FMU.get_or_init(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
        let path = library_path();
        assert!(
            path.exists(),
            "{} missing: run `cargo test -p fmi2-export` (it builds the example)",
            path.display()
        );
        // SAFETY: the library is our example FMU; its initialisers are Rust's.
        unsafe { Fmi2Binding::from_library(libloading::Library::new(path).unwrap()).unwrap() }
    })
}

/// The callbacks (copied by the FMU, so a temporary is enough).
fn callbacks() -> f::fmi2CallbackFunctions {
    f::fmi2CallbackFunctions {
        logger: Some(fmi2_export::fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    }
}

fn guid() -> CString {
    CString::new(model_description::guid(Oscillator::info())).unwrap()
}

/// One instance, freed on drop.
struct Instance {
    c: fmi2Component,
    name: String,
}

// SAFETY (for the thread test): FMI allows any thread, one call at a time per instance.
unsafe impl Send for Instance {}

impl Instance {
    fn new(name: &str, fmu_type: f::fmi2Type) -> Self {
        let c = instantiate(name, fmu_type, &guid(), Some(&callbacks()));
        assert!(!c.is_null(), "instantiate {name}: {:#?}", logs(name));
        Self {
            c,
            name: name.to_owned(),
        }
    }
    fn cs(name: &str) -> Self {
        Self::new(name, f::fmi2Type_fmi2CoSimulation)
    }
    fn me(name: &str) -> Self {
        Self::new(name, f::fmi2Type_fmi2ModelExchange)
    }
    /// Setup (0 to `stop`), enter and exit initialisation.
    fn initialized(self, stop: Option<f64>) -> Self {
        assert_eq!(self.setup(stop), OK);
        assert_eq!(unsafe { fmu().fmi2EnterInitializationMode(self.c) }, OK);
        assert_eq!(unsafe { fmu().fmi2ExitInitializationMode(self.c) }, OK);
        self
    }
    fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe {
            fmu().fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                0.0,
                stop.is_some().into(),
                stop.unwrap_or(0.0),
            )
        }
    }
    fn get(&self, vr: u32) -> Result<f64, fmi2Status> {
        let mut v = [f64::NAN];
        match unsafe { fmu().fmi2GetReal(self.c, &vr, 1, v.as_mut_ptr()) } {
            OK => Ok(v[0]),
            s => Err(s),
        }
    }
    fn set(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { fmu().fmi2SetReal(self.c, &vr, 1, &value) }
    }
    fn set_int(&self, vr: u32, value: i32) -> fmi2Status {
        unsafe { fmu().fmi2SetInteger(self.c, &vr, 1, &value) }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmu().fmi2DoStep(self.c, t, h, 1) }
    }
    /// `n` steps of `h` from `t0`; the time reached.
    fn steps(&self, t0: f64, h: f64, n: usize) -> f64 {
        let mut t = t0;
        for _ in 0..n {
            assert_eq!(self.step(t, h), OK, "{:#?}", logs(&self.name));
            t += h;
        }
        t
    }
    fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(unsafe { fmu().fmi2GetFMUstate(self.c, &mut s) }, OK);
        s
    }
    fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0;
        assert_eq!(
            unsafe { fmu().fmi2SerializedFMUstateSize(self.c, s, &mut size) },
            OK
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            unsafe { fmu().fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr().cast(), size) },
            OK
        );
        bytes
    }
    fn deserialize(&self, bytes: &[u8]) -> Result<fmi2FMUstate, fmi2Status> {
        let mut s: fmi2FMUstate = ptr::null_mut();
        match unsafe {
            fmu().fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s)
        } {
            OK => Ok(s),
            e => Err(e),
        }
    }
    fn free_state(&self, mut s: fmi2FMUstate) {
        assert_eq!(unsafe { fmu().fmi2FreeFMUstate(self.c, &mut s) }, OK);
        assert!(s.is_null());
    }
    fn reset(&self) -> fmi2Status {
        unsafe { fmu().fmi2Reset(self.c) }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { fmu().fmi2FreeInstance(self.c) };
    }
}

fn instantiate(
    name: &str,
    fmu_type: f::fmi2Type,
    guid: &CString,
    callbacks: Option<&f::fmi2CallbackFunctions>,
) -> fmi2Component {
    let name = CString::new(name).unwrap();
    let resources = c"file:///tmp/oscillator%20fmu/resources";
    let callbacks = callbacks.map_or(ptr::null(), |c| c as *const _);
    unsafe {
        fmu().fmi2Instantiate(
            name.as_ptr(),
            fmu_type,
            guid.as_ptr(),
            resources.as_ptr(),
            callbacks,
            0,
            0,
        )
    }
}

/// x(t) of x'' + 0.1 x' + 4 x = 0, x(0) = 1, x'(0) = 0.
fn exact_x(t: f64) -> f64 {
    let (zeta_w, w0) = (0.05, 2.0f64);
    let wd = (w0 * w0 - zeta_w * zeta_w).sqrt();
    (-zeta_w * t).exp() * ((wd * t).cos() + zeta_w / wd * (wd * t).sin())
}

// ---------------------------------------------------------------- tests

#[test]
fn exports_exactly_the_fmi2_and_fmi3_functions() {
    fmu();
    let out = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library_path())
        .output()
        .expect("nm (binutils) runs");
    assert!(out.status.success());
    let mut names: Vec<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2).map(str::to_owned))
        .collect();
    names.sort();
    let mut expected = common::FUNCTIONS.to_vec();
    expected.extend(fmi_conformance::fmi3::FUNCTIONS3);
    expected.sort();
    assert_eq!(names, expected);
}

#[test]
fn version_and_platform() {
    let s = |p: *const c_char| unsafe { std::ffi::CStr::from_ptr(p) }.to_str().unwrap();
    assert_eq!(s(unsafe { fmu().fmi2GetVersion() }), "2.0");
    assert_eq!(s(unsafe { fmu().fmi2GetTypesPlatform() }), "default");
}

#[test]
fn co_simulation_follows_the_exact_solution() {
    let i = Instance::cs("cs_exact").initialized(Some(10.0));
    assert_eq!(i.get(vr("omega")), Ok(2.0));
    let t = i.steps(0.0, 0.01, 100);
    assert!(
        (i.get(vr("x")).unwrap() - exact_x(t)).abs() < 1e-9,
        "x({t}) = {:?} vs {}",
        i.get(vr("x")),
        exact_x(t)
    );
    let mut last = 0.0;
    assert_eq!(
        unsafe {
            fmu().fmi2GetRealStatus(i.c, f::fmi2StatusKind_fmi2LastSuccessfulTime, &mut last)
        },
        OK
    );
    assert_eq!(last, t);
    assert_eq!(unsafe { fmu().fmi2Terminate(i.c) }, OK);
    assert_eq!(
        i.get(vr("v")).map(f64::is_finite),
        Ok(true),
        "outputs readable after terminate"
    );
}

#[test]
fn model_exchange_through_the_c_api() {
    let i = Instance::me("me_euler").initialized(None);
    let mut info = f::fmi2EventInfo {
        newDiscreteStatesNeeded: 1,
        terminateSimulation: 1,
        nominalsOfContinuousStatesChanged: 1,
        valuesOfContinuousStatesChanged: 1,
        nextEventTimeDefined: 1,
        nextEventTime: 9.0,
    };
    assert_eq!(unsafe { fmu().fmi2NewDiscreteStates(i.c, &mut info) }, OK);
    assert_eq!(
        (
            info.newDiscreteStatesNeeded,
            info.terminateSimulation,
            info.nextEventTimeDefined
        ),
        (0, 0, 0)
    );
    assert_eq!(unsafe { fmu().fmi2EnterContinuousTimeMode(i.c) }, OK);
    let (mut x, mut dx, mut nominal) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    assert_eq!(
        unsafe { fmu().fmi2GetNominalsOfContinuousStates(i.c, nominal.as_mut_ptr(), 2) },
        OK
    );
    assert_eq!(nominal, [1.0, 1.0]);
    assert_eq!(
        unsafe { fmu().fmi2GetEventIndicators(i.c, ptr::null_mut(), 0) },
        OK
    );
    let h = 1e-4;
    let mut t = 0.0;
    for _ in 0..10_000 {
        unsafe {
            assert_eq!(fmu().fmi2GetContinuousStates(i.c, x.as_mut_ptr(), 2), OK);
            assert_eq!(fmu().fmi2GetDerivatives(i.c, dx.as_mut_ptr(), 2), OK);
            t += h;
            x = [x[0] + h * dx[0], x[1] + h * dx[1]];
            assert_eq!(fmu().fmi2SetTime(i.c, t), OK);
            assert_eq!(fmu().fmi2SetContinuousStates(i.c, x.as_ptr(), 2), OK);
            let (mut enter, mut terminate) = (1, 1);
            assert_eq!(
                fmu().fmi2CompletedIntegratorStep(i.c, 1, &mut enter, &mut terminate),
                OK
            );
            assert_eq!((enter, terminate), (0, 0));
        }
    }
    assert!(
        (i.get(vr("x")).unwrap() - exact_x(t)).abs() < 1e-3,
        "explicit Euler, h = 1e-4"
    );
    // Wrong lengths and non-finite states.
    assert_eq!(
        unsafe { fmu().fmi2SetContinuousStates(i.c, x.as_ptr(), 1) },
        ERROR
    );
    assert_logged(
        "me_euler",
        log::Level::Error,
        "fmi2SetContinuousStates: nx = 1, but the model has 2",
    );
    assert_eq!(i.reset(), OK);
    let i = i.initialized(None);
    assert_eq!(unsafe { fmu().fmi2EnterContinuousTimeMode(i.c) }, OK);
    let bad = [f64::NAN, 0.0];
    assert_eq!(
        unsafe { fmu().fmi2SetContinuousStates(i.c, bad.as_ptr(), 2) },
        ERROR
    );
    assert_logged("me_euler", log::Level::Error, "x[0] = NaN is not finite");
    // Co-Simulation functions are not part of Model Exchange.
    assert_eq!(i.reset(), OK);
    assert_eq!(i.step(0.0, 0.1), ERROR);
    assert_logged(
        "me_euler",
        log::Level::Error,
        "fmi2DoStep: illegal call sequence (state Instantiated)",
    );
}

#[test]
fn instantiate_rejects_bad_requests() {
    fmu();
    let bad_guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    assert!(
        instantiate(
            "bad_guid",
            f::fmi2Type_fmi2CoSimulation,
            &bad_guid,
            Some(&callbacks())
        )
        .is_null()
    );
    assert_logged(
        "bad_guid",
        log::Level::Error,
        "fmi2Instantiate: fmuGUID {00000000-0000-0000-0000-000000000000} does not match the GUID",
    );
    assert!(instantiate("bad_type", 7, &guid(), Some(&callbacks())).is_null());
    assert_logged("bad_type", log::Level::Error, "unknown fmuType 7");
    assert!(
        instantiate(
            "",
            f::fmi2Type_fmi2CoSimulation,
            &guid(),
            Some(&callbacks())
        )
        .is_null()
    );
    assert!(instantiate("no_callbacks", f::fmi2Type_fmi2CoSimulation, &guid(), None).is_null());
    let no_logger = f::fmi2CallbackFunctions {
        logger: None,
        ..callbacks()
    };
    assert!(
        instantiate(
            "no_logger",
            f::fmi2Type_fmi2CoSimulation,
            &guid(),
            Some(&no_logger)
        )
        .is_null()
    );
    let c = unsafe {
        fmu().fmi2Instantiate(
            ptr::null(),
            1,
            guid().as_ptr(),
            ptr::null(),
            &callbacks(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    // An unusable resource location is only a warning.
    let name = c"bad_uri";
    let c = unsafe {
        fmu().fmi2Instantiate(
            name.as_ptr(),
            1,
            guid().as_ptr(),
            c"http://host/r".as_ptr(),
            &callbacks(),
            1,
            0,
        )
    };
    assert!(!c.is_null());
    assert_logged(
        "bad_uri",
        log::Level::Warn,
        "fmuResourceLocation `http://host/r` is not a local file URI",
    );
    unsafe { fmu().fmi2FreeInstance(c) };
    unsafe { fmu().fmi2FreeInstance(ptr::null_mut()) }; // no-op
}

#[test]
fn illegal_call_sequence_is_an_error_then_reset_recovers() {
    let i = Instance::cs("sequence");
    assert_eq!(i.step(0.0, 0.1), ERROR);
    assert_logged(
        "sequence",
        log::Level::Error,
        "fmi2DoStep: illegal call sequence (state Instantiated)",
    );
    // Now in the Error state: inspection is allowed, stepping is not.
    assert_eq!(i.get(vr("x")), Ok(1.0));
    assert_eq!(unsafe { fmu().fmi2EnterInitializationMode(i.c) }, ERROR);
    assert_logged(
        "sequence",
        log::Level::Error,
        "fmi2EnterInitializationMode: illegal call sequence (state Error)",
    );
    assert_eq!(i.reset(), OK);
    let i = i.initialized(None);
    i.steps(0.0, 0.1, 3);
    assert_eq!(unsafe { fmu().fmi2ExitInitializationMode(i.c) }, ERROR);
    assert_logged("sequence", log::Level::Error, "(state StepComplete)");
    // A NULL instance has nowhere to log to.
    assert_eq!(
        unsafe { fmu().fmi2DoStep(ptr::null_mut(), 0.0, 0.1, 1) },
        ERROR
    );
}

#[test]
fn variable_access_refuses_bad_values_and_references() {
    let i = Instance::cs("access");
    assert_eq!(i.set(vr("F"), f64::NAN), ERROR);
    assert_logged(
        "access",
        log::Level::Error,
        "fmi2SetReal: value NaN for `F` (vr 7) is not finite",
    );
    assert_eq!(i.reset(), OK);
    assert_eq!(i.set(99, 1.0), ERROR);
    assert_logged(
        "access",
        log::Level::Error,
        "fmi2SetReal: unknown Real value reference 99",
    );
    assert_eq!(i.reset(), OK);
    assert_eq!(
        i.get(vr("omega")),
        Err(ERROR),
        "GetReal is not allowed before initialisation"
    );
    assert_eq!(i.reset(), OK);
    assert_eq!(i.set(vr("omega"), 1.0), ERROR);
    assert_logged(
        "access",
        log::Level::Error,
        "cannot set `omega` (fixed calculatedParameter, initial calculated)",
    );
    assert_eq!(i.reset(), OK);
    assert_eq!(i.set(vr("der(v)"), 1.0), ERROR);
    assert_eq!(i.reset(), OK);
    assert_eq!(i.set_int(vr("method"), 3), ERROR);
    assert_logged(
        "access",
        log::Level::Error,
        "3 is not an item of enumeration `Method` of `method` (1 = Euler, 2 = RK4)",
    );
}

#[test]
fn variable_access_follows_the_state() {
    let i = Instance::cs("access-state");
    // Before initialisation: states (initial exact) and parameters are settable.
    for (v, x) in [
        (vr("x"), 0.5),
        (vr("k"), 9.0),
        (vr("m"), 1.0),
        (vr("F"), 0.0),
    ] {
        assert_eq!(i.set(v, x), OK);
    }
    assert_eq!(i.set_int(vr("method"), 1), OK);
    let mut b = 7;
    assert_eq!(
        unsafe { fmu().fmi2GetBoolean(i.c, &vr("discard_beyond_x_max"), 1, &mut b) },
        ERROR,
        "not before initialisation"
    );
    assert_eq!(i.reset(), OK);
    assert_eq!(i.set(vr("k"), 9.0), OK);
    let i = i.initialized(None);
    assert_eq!(i.get(vr("omega")), Ok(3.0));
    assert_eq!(
        unsafe { fmu().fmi2GetBoolean(i.c, &vr("discard_beyond_x_max"), 1, &mut b) },
        OK
    );
    assert_eq!(b, 1);
    // After initialisation: inputs and tunable parameters only.
    assert_eq!(i.set(vr("F"), 1.0), OK);
    assert_eq!(i.set(vr("c"), 0.2), OK);
    assert_eq!(i.set(vr("k"), 1.0), ERROR);
    assert_logged(
        "access-state",
        log::Level::Error,
        "cannot set `k` (fixed parameter, initial exact) in state StepComplete",
    );
    assert_eq!(i.reset(), OK);
    let i = i.initialized(None);
    assert_eq!(i.set(vr("x"), 1.0), ERROR);
    assert_logged(
        "access-state",
        log::Level::Error,
        "cannot set `x` (continuous output, initial exact) in state StepComplete",
    );
}

#[test]
fn variable_access_takes_null_arrays_zero_lengths_and_strings() {
    let i = Instance::cs("access-arrays").initialized(None);
    assert_eq!(
        unsafe { fmu().fmi2GetReal(i.c, ptr::null(), 0, ptr::null_mut()) },
        OK
    );
    assert_eq!(
        unsafe { fmu().fmi2GetReal(i.c, ptr::null(), 1, [0.0].as_mut_ptr()) },
        ERROR
    );
    assert_logged(
        "access-arrays",
        log::Level::Error,
        "fmi2GetReal: vr[] is NULL (n = 1)",
    );
    assert_eq!(i.reset(), OK);
    let i = i.initialized(None);
    let mut s: f::fmi2String = ptr::null();
    assert_eq!(unsafe { fmu().fmi2GetString(i.c, &0, 1, &mut s) }, ERROR);
    assert_logged(
        "access-arrays",
        log::Level::Error,
        "fmi2GetString: unknown String value reference 0",
    );
    let mut v = [0i32];
    assert_eq!(
        unsafe { fmu().fmi2GetInteger(i.c, &vr("x"), 1, v.as_mut_ptr()) },
        OK,
        "Integer vr 0 is `substeps`"
    );
    assert_eq!(v, [4]);
}

/// Found by fuzzing (the plant's `energy` came back as NaN with fmi2Warning after extreme
/// parameter values): a non-finite value the model computes is an error of fmi2GetReal,
/// never returned.
#[test]
fn a_non_finite_output_is_an_error_not_a_value() {
    let i = Instance::cs("overflow");
    assert_eq!(i.set(vr("k"), f64::MAX), OK);
    assert_eq!(i.set(vr("m"), 5e-324), OK);
    let i = i.initialized(None);
    assert_eq!(i.get(vr("omega")), Err(ERROR));
    assert_logged(
        "overflow",
        log::Level::Error,
        "fmi2GetReal: the model returned the non-finite value inf for `omega`",
    );
}

#[test]
fn a_non_finite_derivative_is_an_error_not_a_value() {
    let i = Instance::me("overflow-me");
    assert_eq!(i.set(vr("k"), f64::MAX), OK);
    assert_eq!(i.set(vr("m"), 5e-324), OK);
    let i = i.initialized(None);
    let mut dx = [0.0; 2];
    assert_eq!(
        unsafe { fmu().fmi2GetDerivatives(i.c, dx.as_mut_ptr(), 2) },
        ERROR
    );
    assert_logged(
        "overflow-me",
        log::Level::Error,
        "der(v) = -inf is not finite",
    );
}

#[test]
fn step_arguments_are_checked() {
    let i = Instance::cs("steps").initialized(Some(1.0));
    let cases: [(f64, f64, &str); 5] = [
        (
            0.0,
            0.0,
            "communicationStepSize 0 must be positive and finite",
        ),
        (0.0, -0.1, "communicationStepSize -0.1 must be positive"),
        (0.0, f64::NAN, "communicationStepSize NaN"),
        (
            0.5,
            0.1,
            "currentCommunicationPoint 0.5 is not the FMU's current time 0",
        ),
        (0.0, 1.5, "ends at 1.5, after stopTime 1"),
    ];
    for (t, h, message) in cases {
        assert_eq!(i.step(t, h), ERROR, "{message}");
        assert_logged("steps", log::Level::Error, message);
        assert_eq!(i.reset(), OK);
        assert_eq!(i.setup(Some(1.0)), OK);
        unsafe {
            assert_eq!(fmu().fmi2EnterInitializationMode(i.c), OK);
            assert_eq!(fmu().fmi2ExitInitializationMode(i.c), OK);
        }
    }
    // Rounding of the master's clock is accepted; stepping exactly to stopTime is fine.
    let t = i.steps(0.0, 0.1, 9);
    assert_eq!(i.step(t * (1.0 + 1e-12), 0.1), OK);
}

#[test]
fn discard_terminates_the_simulation() {
    let i = Instance::cs("discard").initialized(None);
    assert_eq!(i.set(vr("x_max"), 2.0), OK);
    assert_eq!(i.set(vr("F"), 100.0), OK); // x ~ 1 + 50 t^2
    let t = i.steps(0.0, 0.1, 1);
    assert_eq!(i.step(t, 0.1), DISCARD);
    assert_logged(
        "discard",
        log::Level::Trace,
        "fmi2DoStep: step from 0.1 by 0.1 discarded, simulation terminated: |x| = 2.",
    );
    let (mut terminated, mut last, mut status) = (0, 0.0, OK);
    unsafe {
        assert_eq!(
            fmu().fmi2GetBooleanStatus(i.c, f::fmi2StatusKind_fmi2Terminated, &mut terminated),
            OK
        );
        assert_eq!(
            fmu().fmi2GetRealStatus(i.c, f::fmi2StatusKind_fmi2LastSuccessfulTime, &mut last),
            OK
        );
        assert_eq!(
            fmu().fmi2GetStatus(i.c, f::fmi2StatusKind_fmi2DoStepStatus, &mut status),
            DISCARD
        );
    }
    assert_eq!((terminated, last), (1, t));
    assert_eq!(i.step(t, 0.1), ERROR, "no step after a discarded one");
    assert_logged("discard", log::Level::Error, "(state StepFailed)");
}

#[test]
fn unsupported_functions() {
    let i = Instance::cs("unsupported").initialized(None);
    let (vrs, order, value) = ([vr("F")], [1], [0.0]);
    let (mut n, mut s): (i32, f::fmi2String) = (0, ptr::null());
    unsafe {
        assert_eq!(
            fmu().fmi2GetIntegerStatus(i.c, f::fmi2StatusKind_fmi2DoStepStatus, &mut n),
            DISCARD
        );
        assert_eq!(
            fmu().fmi2GetStringStatus(i.c, f::fmi2StatusKind_fmi2PendingStatus, &mut s),
            DISCARD
        );
        assert_logged(
            "unsupported",
            log::Level::Trace,
            "no String status for fmi2PendingStatus",
        );
        assert_eq!(
            fmu().fmi2SetRealInputDerivatives(i.c, vrs.as_ptr(), 1, order.as_ptr(), value.as_ptr()),
            ERROR
        );
        assert_logged(
            "unsupported",
            log::Level::Error,
            "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=\"false\")",
        );
    }
    let calls: [(&str, &dyn Fn(fmi2Component) -> fmi2Status); 3] = [
        ("fmi2CancelStep: illegal call sequence", &|c| unsafe {
            fmu().fmi2CancelStep(c)
        }),
        ("fmi2GetRealOutputDerivatives: not supported", &|c| unsafe {
            fmu().fmi2GetRealOutputDerivatives(
                c,
                vrs.as_ptr(),
                1,
                order.as_ptr(),
                [0.0].as_mut_ptr(),
            )
        }),
        ("fmi2GetDirectionalDerivative: not supported", &|c| unsafe {
            fmu().fmi2GetDirectionalDerivative(
                c,
                vrs.as_ptr(),
                1,
                vrs.as_ptr(),
                1,
                value.as_ptr(),
                [0.0].as_mut_ptr(),
            )
        }),
    ];
    for (message, call) in calls {
        let i = Instance::cs("unsupported2").initialized(None);
        assert_eq!(call(i.c), ERROR, "{message}");
        assert_logged("unsupported2", log::Level::Error, message);
    }
}

#[test]
fn fmu_state_round_trips_bit_for_bit() {
    let a = Instance::cs("state_a").initialized(Some(10.0));
    let t = a.steps(0.0, 0.01, 50);
    let saved = a.get_state();
    let bytes = a.serialize(saved);
    let t_end = a.steps(t, 0.01, 50);
    let after = (a.get(vr("x")).unwrap(), a.get(vr("v")).unwrap());

    // Restore in place and redo: bit-identical.
    assert_eq!(unsafe { fmu().fmi2SetFMUstate(a.c, saved) }, OK);
    assert_eq!(a.steps(t, 0.01, 50), t_end);
    assert_eq!(
        (
            a.get(vr("x")).unwrap().to_bits(),
            a.get(vr("v")).unwrap().to_bits()
        ),
        (after.0.to_bits(), after.1.to_bits())
    );

    // Deserialize into another instance (even one not initialised yet) and redo there.
    let b = Instance::cs("state_b");
    let restored = b.deserialize(&bytes).unwrap();
    assert_eq!(
        b.serialize(restored),
        bytes,
        "serialisation is deterministic"
    );
    assert_eq!(unsafe { fmu().fmi2SetFMUstate(b.c, restored) }, OK);
    assert_eq!(b.steps(t, 0.01, 50), t_end);
    assert_eq!(b.get(vr("x")).unwrap().to_bits(), after.0.to_bits());

    // Overwrite an existing state, then free both.
    let mut existing = saved;
    assert_eq!(unsafe { fmu().fmi2GetFMUstate(a.c, &mut existing) }, OK);
    assert_eq!(existing, saved, "reused");
    a.free_state(saved);
    b.free_state(restored);
    let mut null: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmu().fmi2FreeFMUstate(a.c, &mut null) }, OK);

    // A Model Exchange instance refuses a Co-Simulation state.
    let me = Instance::me("state_me");
    assert_eq!(me.deserialize(&bytes), Err(ERROR));
    assert_logged(
        "state_me",
        log::Level::Error,
        "state StepComplete of a CoSimulation instance cannot be restored here",
    );
}

#[test]
fn corrupted_serialized_states_are_rejected() {
    use model_description::hash::fnv1a64;
    let i = Instance::cs("corrupt").initialized(None);
    i.steps(0.0, 0.1, 2);
    let s = i.get_state();
    let good = i.serialize(s);
    i.free_state(s);
    let with_checksum = |mut body: Vec<u8>| {
        body.truncate(body.len() - 8);
        let sum = fnv1a64(&body);
        body.extend_from_slice(&sum.to_le_bytes());
        body
    };
    let id = Oscillator::info().model_identifier.as_bytes();
    let id_at = good.windows(id.len()).position(|w| w == id).unwrap();
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (good[..good.len() - 1].to_vec(), "truncated data"),
        (good[..20].to_vec(), "truncated data"),
        (Vec::new(), "truncated data"),
        (
            [&good[..], &[0]].concat(),
            "unexpected trailing data: 1 bytes",
        ),
        ([b"XXXXXXXX", &good[8..]].concat(), "wrong magic"),
    ];
    let mut version = good.clone();
    version[8] = 2;
    cases.push((version, "format version 2, this FMU reads version 1"));
    let mut foreign = good.clone();
    foreign[id_at] = b'O';
    cases.push((
        foreign,
        "it belongs to model `Oscillator`, this is `oscillator`",
    ));
    let mut flipped = good.clone();
    let n = flipped.len();
    flipped[n - 20] ^= 1;
    cases.push((flipped, "checksum mismatch"));
    let mut guid = good.clone();
    guid[id_at + id.len() + 8 + 1] ^= 1; // first hex digit after `{` of the GUID
    cases.push((with_checksum(guid), "foreign GUID {"));
    // Valid frame, but the model bytes lack the last field: the model rejects them.
    let model_len_at = n - 8 - 8 * 7 - 4 * 2 - 1 - 8;
    let mut short = good.clone();
    short.remove(n - 9); // the model's last byte (its `bool`)
    short[model_len_at] -= 1;
    cases.push((
        with_checksum(short),
        "the model rejected its data: truncated data",
    ));
    for (bytes, message) in cases {
        assert_eq!(i.deserialize(&bytes), Err(ERROR), "{message}");
        assert_logged(
            "corrupt",
            log::Level::Error,
            &format!("fmi2DeSerializeFMUstate: rejected serialized FMU state: {message}"),
        );
        assert_eq!(i.reset(), OK);
    }
    assert!(i.deserialize(&good).is_ok());
}

#[test]
fn instances_are_independent_across_threads() {
    let threads: Vec<_> = (0..4)
        .map(|k| {
            std::thread::spawn(move || {
                let i = Instance::cs(&format!("thread{k}"));
                assert_eq!(i.set(vr("k"), 4.0 * f64::from(k + 1)), OK);
                let i = i.initialized(None);
                i.steps(0.0, 0.01, 200);
                (k, i.get(vr("omega")).unwrap(), i.get(vr("x")).unwrap())
            })
        })
        .collect();
    let results: Vec<_> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    for (k, omega, _) in &results {
        assert_eq!(*omega, 2.0 * f64::from(k + 1).sqrt());
    }
    assert!(results.windows(2).all(|w| w[0].2 != w[1].2));
    // Interleaved calls on two instances of one thread.
    let (a, b) = (
        Instance::cs("inter_a").initialized(None),
        Instance::cs("inter_b").initialized(None),
    );
    assert_eq!(b.set(vr("F"), 10.0), OK);
    for n in 0..10 {
        let t = f64::from(n) * 0.1;
        assert_eq!((a.step(t, 0.1), b.step(t, 0.1)), (OK, OK));
    }
    let alone = Instance::cs("inter_alone").initialized(None);
    alone.steps(0.0, 0.1, 10);
    assert_eq!(
        a.get(vr("x")).unwrap().to_bits(),
        alone.get(vr("x")).unwrap().to_bits(),
        "b's input does not reach a"
    );
    assert_ne!(a.get(vr("x")), b.get(vr("x")));
}

#[test]
fn panic_in_the_model_is_fatal() {
    let i = Instance::cs("panic").initialized(None);
    assert_eq!(
        i.set_int(vr("substeps"), 0),
        OK,
        "tunable; the example only checks it at initialisation"
    );
    assert_eq!(i.step(0.0, 0.1), FATAL);
    assert_logged(
        "panic",
        log::Level::Error,
        "fmi2DoStep: internal error (panic): substeps = 0 must be >= 1",
    );
    assert_eq!(i.reset(), ERROR, "after fmi2Fatal only fmi2FreeInstance");
    assert_logged(
        "panic",
        log::Level::Error,
        "fmi2Reset: illegal call sequence (state Fatal)",
    );
}

#[test]
fn model_errors_put_the_instance_in_error() {
    let i = Instance::cs("model_error");
    assert_eq!(i.setup(None), OK);
    assert_eq!(i.set(vr("m"), -1.0), OK);
    unsafe {
        assert_eq!(fmu().fmi2EnterInitializationMode(i.c), OK);
        assert_eq!(fmu().fmi2ExitInitializationMode(i.c), ERROR);
    }
    assert_logged(
        "model_error",
        log::Level::Error,
        "fmi2ExitInitializationMode: parameter m = -1 must be positive",
    );
    assert_eq!(i.get(vr("m")), Ok(-1.0), "values stay readable in Error");
    assert_eq!(i.reset(), OK);
    assert_eq!(
        i.get(vr("m")),
        Err(ERROR),
        "not readable before initialisation"
    );
    assert_eq!(i.reset(), OK);
    let i = i.initialized(None);
    assert_eq!(i.get(vr("m")), Ok(1.0), "reset restored the start values");
}

#[test]
fn debug_logging_categories() {
    let i = Instance::cs("debug");
    let set = |on, names: &[&std::ffi::CStr]| {
        let ptrs: Vec<f::fmi2String> = names.iter().map(|n| n.as_ptr()).collect();
        unsafe { fmu().fmi2SetDebugLogging(i.c, on, ptrs.len(), ptrs.as_ptr()) }
    };
    assert_eq!(set(1, &[c"logEvents"]), OK);
    assert_eq!(i.setup(None), OK);
    assert_eq!(unsafe { fmu().fmi2EnterInitializationMode(i.c) }, OK);
    assert_logged(
        "debug",
        log::Level::Info,
        "fmi2EnterInitializationMode: Instantiated -> InitializationMode",
    );
    assert_eq!(set(0, &[]), OK);
    assert_eq!(unsafe { fmu().fmi2ExitInitializationMode(i.c) }, OK);
    assert!(
        !logs("debug")
            .iter()
            .any(|(_, m)| m.contains("InitializationMode -> StepComplete")),
        "events off"
    );
    // The logger is printf-like: a `%` in a message must arrive as `%`.
    assert_eq!(set(1, &[c"logEvents", c"log%s%n%d"]), ERROR);
    assert_logged(
        "debug",
        log::Level::Error,
        "fmi2SetDebugLogging: unknown log category `log%s%n%d` (known: logEvents,",
    );
    assert_eq!(i.reset(), OK);
    assert_eq!(
        unsafe { fmu().fmi2SetDebugLogging(i.c, 1, 1, ptr::null()) },
        ERROR
    );
    assert_logged(
        "debug",
        log::Level::Error,
        "fmi2SetDebugLogging: categories[] is NULL (n = 1)",
    );
}

/// Writes the example's `modelDescription.xml` to `$FMI2_EXPORT_FMU_DIR` when set (used
/// to assemble an FMU by hand for FMPy); always checks it is written from the same table.
#[test]
fn model_description_of_the_example() {
    let xml = model_description::model_description_xml(Oscillator::info()).unwrap();
    assert!(xml.contains(&format!(
        "guid=\"{}\"",
        model_description::guid(Oscillator::info())
    )));
    if let Some(dir) = std::env::var_os("FMI2_EXPORT_FMU_DIR") {
        std::fs::write(PathBuf::from(dir).join("modelDescription.xml"), xml).unwrap();
    }
}
