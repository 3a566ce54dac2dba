//! The FMI 2.0 harness: load a built FMU shared object with libloading, capture its log
//! per instance, drive an instance into any reachable state of the FMI 2.0 state
//! machine, and call any of the 44 `fmi2*` functions on it with valid arguments.
//!
//! Used by `fmu-plant/tests/conformance.rs`, `fmu-controller/tests/conformance.rs` and
//! `fmi2-export/tests/abi.rs`. The checks built on it are in [`checks`]; the standard's
//! tables, transcribed independently of the layer, in [`standard`].

#![allow(non_snake_case)]

pub mod checks;
pub mod standard;

use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

pub use fmi_sys::fmi2::{self as f, Fmi2Binding, fmi2Component, fmi2FMUstate, fmi2Status};
use model_description::ModelInfo;
pub use standard::State;

pub const OK: fmi2Status = f::fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = f::fmi2Status_fmi2Warning;
pub const DISCARD: fmi2Status = f::fmi2Status_fmi2Discard;
pub const ERROR: fmi2Status = f::fmi2Status_fmi2Error;
pub const FATAL: fmi2Status = f::fmi2Status_fmi2Fatal;

/// The log line of a call the state machine forbids.
pub const ILLEGAL: &str = "illegal call sequence";

// ---------------------------------------------------------------- the FMU under test

/// What the checks need to know about an FMU crate.
pub struct Spec {
    /// Cargo package, e.g. `fmu-plant`.
    pub package: &'static str,
    /// Library name, e.g. `fmu_plant` (the shared object is `lib<lib>.so`).
    pub lib: &'static str,
    /// The variable table (GUID, number of states, event indicators).
    pub info: &'static ModelInfo,
    /// A continuous Real input: settable in every state whose table allows `fmi2SetReal`.
    pub input: u32,
    /// A Real output.
    pub output: u32,
    /// An input value that makes `fmi2DoStep` return `fmi2Discard` within a few steps
    /// (to reach stepFailed), if the FMU has one.
    pub diverge: Option<(u32, f64)>,
    /// A communication step size.
    pub step: f64,
    /// A fixed (not tunable) parameter.
    pub fixed_parameter: Option<u32>,
    /// A calculatedParameter.
    pub calculated_parameter: Option<u32>,
}

impl Spec {
    /// The interfaces of the FMU (CS always; ME if declared): `me` flags.
    pub fn interfaces(&self) -> Vec<bool> {
        let mut v = vec![false];
        if self.info.model_exchange {
            v.push(true);
        }
        v
    }

    pub fn guid(&self) -> CString {
        CString::new(model_description::guid(self.info)).unwrap()
    }

    /// A partial derivative every FMU that declares directional derivatives must compute:
    /// `(unknown, known)`, FMI 2.0 value references taken from the table, so that the
    /// kit stays model-independent. The first state derivative of `<Derivatives>` by its
    /// state; without continuous states, the output by the input.
    pub fn partial(&self) -> (u32, u32) {
        let info = self.info;
        let derivative = (info.structure.derivatives.first())
            .and_then(|d| Some((d.vr, info.real(d.vr)?.derivative_of()?)));
        derivative.unwrap_or((self.output, self.input))
    }
}

/// A loaded FMU shared object.
pub struct Fmu {
    pub spec: &'static Spec,
    pub b: Fmi2Binding,
    pub path: PathBuf,
}

/// The shared object under test: `$<LIB>_LIBRARY` (e.g. `FMU_PLANT_LIBRARY`) if set —
/// the cross tests point it at a binary taken from the shipped FMU — else the one cargo
/// built for this test run, `target/<profile>/lib<lib>.so` (the test executable is in
/// `target/<profile>/deps/`).
pub fn product_path(spec: &Spec) -> PathBuf {
    library_override(spec, "LIBRARY").unwrap_or_else(|| {
        let exe = std::env::current_exe().unwrap();
        let profile_dir = exe.parent().and_then(Path::parent).unwrap();
        profile_dir.join(so_name(spec.lib))
    })
}

/// `$<LIB>_<what>`, e.g. `FMU_PLANT_FAULT_INJECTION_LIBRARY`.
fn library_override(spec: &Spec, what: &str) -> Option<PathBuf> {
    std::env::var_os(format!("{}_{what}", spec.lib.to_uppercase())).map(PathBuf::from)
}

fn so_name(lib: &str) -> String {
    format!(
        "{}{lib}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// The workspace root (the including crate's manifest directory's parent).
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_owned()
}

/// Build the `fault-injection` variant of the FMU crate into its own target directory,
/// `target/fault-injection` (never `target/release`, where packaging takes the shipped
/// shared objects from), once per test executable, and return its path; or
/// `$<LIB>_FAULT_INJECTION_LIBRARY`, built by whoever set it (the cross tests, whose
/// test executables run under an emulator that cannot run cargo).
pub fn fault_injection_path(spec: &Spec) -> PathBuf {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT
        .get_or_init(|| {
            if let Some(path) = library_override(spec, "FAULT_INJECTION_LIBRARY") {
                return path;
            }
            let root = workspace_root();
            let target = root.join("target").join("fault-injection");
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let feature = format!("{}/fault-injection", spec.package);
            let out = std::process::Command::new(cargo)
                .current_dir(&root)
                .args(["build", "--lib", "-p", spec.package, "--features", &feature])
                .arg("--target-dir")
                .arg(&target)
                .output()
                .expect("cargo runs");
            assert!(
                out.status.success(),
                "building the fault-injection variant failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            target.join("debug").join(so_name(spec.lib))
        })
        .clone()
}

impl Fmu {
    /// Load the shared object at `path` (installs the log capture first).
    pub fn load(spec: &'static Spec, path: PathBuf) -> Self {
        capture_logs();
        assert!(
            path.exists(),
            "{} missing: build it with `cargo build --release --lib -p {}` (make rust-test does)",
            path.display(),
            spec.package
        );
        // SAFETY: an FMU of this workspace; its initialisers are Rust's.
        let b =
            unsafe { Fmi2Binding::from_library(libloading::Library::new(&path).unwrap()) }.unwrap();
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

    /// `fmi2Instantiate` with the given arguments (NULL for `None`).
    pub fn instantiate_raw(
        &self,
        name: Option<&str>,
        me: bool,
        guid: Option<&CStr>,
        resources: Option<&CStr>,
        callbacks: Option<&f::fmi2CallbackFunctions>,
        visible: bool,
    ) -> fmi2Component {
        let name = name.map(|n| CString::new(n).unwrap());
        let c_or_null = |s: Option<&CStr>| s.map_or(ptr::null(), CStr::as_ptr);
        let fmu_type = if me {
            f::fmi2Type_fmi2ModelExchange
        } else {
            f::fmi2Type_fmi2CoSimulation
        };
        // SAFETY: valid or NULL strings and callbacks; the FMU copies what it keeps.
        unsafe {
            self.b.fmi2Instantiate(
                name.as_ref().map_or(ptr::null(), |n| n.as_ptr()),
                fmu_type,
                c_or_null(guid),
                c_or_null(resources),
                callbacks.map_or(ptr::null(), |c| c as *const _),
                visible.into(),
                0,
            )
        }
    }

    /// A new instance named `<prefix>#<n>` (unique, so its log is its own).
    pub fn instance(&self, prefix: &str, me: bool) -> Inst<'_> {
        self.named(&unique_name(prefix), me)
    }

    /// A new instance with exactly this name.
    pub fn named(&self, name: &str, me: bool) -> Inst<'_> {
        let guid = self.spec.guid();
        let c = self.instantiate_raw(
            Some(name),
            me,
            Some(&guid),
            Some(c"file:///nonexistent/resources"),
            Some(&callbacks()),
            false,
        );
        assert!(!c.is_null(), "instantiate {name}: {:#?}", logs(name));
        Inst {
            fmu: self,
            c,
            name: name.to_owned(),
            me,
            time: 0.0,
        }
    }

    /// An instance in `state` (stepFailed: `None` if the FMU has no diverging input;
    /// fatal: from the fault-injection build).
    pub fn reach(&self, prefix: &str, me: bool, state: State) -> Option<Inst<'_>> {
        if state == State::Fatal {
            let fmu = Fmu::fault_injection(self.spec);
            let function = "fmi2ExitInitializationMode";
            let name = format!(
                "{}{function}/{}",
                fmi2_export_fault_prefix(),
                unique_name(prefix)
            );
            let i = fmu.reach_named(&name, me, State::InitializationMode)?;
            assert_eq!(unsafe { fmu.b.fmi2ExitInitializationMode(i.c) }, FATAL);
            return Some(i);
        }
        self.reach_named(&unique_name(prefix), me, state)
    }

    /// An instance named `name` in `state` (not fatal).
    pub fn reach_named(&self, name: &str, me: bool, state: State) -> Option<Inst<'_>> {
        let spec = self.spec;
        let mut i = self.named(name, me);
        match state {
            State::Instantiated => {}
            State::InitializationMode => i.setup_and_enter(),
            State::StepComplete | State::EventMode => i.initialized(),
            State::ContinuousTimeMode => {
                i.initialized();
                i.ok(unsafe { self.b.fmi2EnterContinuousTimeMode(i.c) });
            }
            State::Terminated => {
                i.initialized();
                i.ok(unsafe { self.b.fmi2Terminate(i.c) });
            }
            State::Error => {
                i.initialized();
                // An argument error (not a sequence error) puts it in the Error state.
                let s = if me {
                    unsafe { self.b.fmi2SetTime(i.c, f64::NAN) }
                } else {
                    unsafe { self.b.fmi2DoStep(i.c, i.time, -1.0, 1) }
                };
                assert_eq!(s, ERROR);
            }
            State::StepFailed => {
                let (vr, value) = spec.diverge?;
                i.initialized();
                i.ok(i.set_real(vr, value));
                for _ in 0..10_000 {
                    match i.step() {
                        OK => {}
                        DISCARD => return Some(i),
                        s => panic!("fmi2DoStep {s}: {:#?}", i.logs()),
                    }
                }
                panic!("no fmi2Discard with {vr} = {value}");
            }
            _ => panic!("{state:?} is not reachable"),
        }
        Some(i)
    }
}

/// `<prefix>#<n>`, unique in the process.
fn unique_name(prefix: &str) -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    format!("{prefix}#{}", N.fetch_add(1, Ordering::Relaxed))
}

/// `fmi2_export::FAULT_INJECTION_PREFIX` (only defined with the feature, which the
/// tests' own build never has).
pub fn fmi2_export_fault_prefix() -> &'static str {
    "fault-injection:panic-in:"
}

/// The callbacks: fmi-sys's C logger, which formats printf-style and forwards to the
/// `log` crate with the instance name as target.
pub fn callbacks() -> f::fmi2CallbackFunctions {
    f::fmi2CallbackFunctions {
        logger: Some(f::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    }
}

// ---------------------------------------------------------------- log capture

type Entries = HashMap<String, Vec<(log::Level, String)>>;
static LOGS: OnceLock<Mutex<Entries>> = OnceLock::new();

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let mut logs = LOGS.get_or_init(Default::default).lock().unwrap();
        logs.entry(record.target().to_owned())
            .or_default()
            .push((record.level(), record.args().to_string()));
    }
    fn flush(&self) {}
}

fn capture_logs() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Messages logged for `instance` (fmi-sys maps fmi2OK to Info, Warning to Warn,
/// Discard to Trace, Error and Fatal to Error).
pub fn logs(instance: &str) -> Vec<(log::Level, String)> {
    LOGS.get_or_init(Default::default)
        .lock()
        .unwrap()
        .get(instance)
        .cloned()
        .unwrap_or_default()
}

// ---------------------------------------------------------------- an instance

/// One instance, freed on drop.
pub struct Inst<'a> {
    pub fmu: &'a Fmu,
    pub c: fmi2Component,
    pub name: String,
    pub me: bool,
    /// The FMU's current time as the driver knows it.
    pub time: f64,
}

impl<'a> Inst<'a> {
    pub fn logs(&self) -> Vec<(log::Level, String)> {
        logs(&self.name)
    }

    /// The log lines since `from` (a length of [`Self::logs`]).
    pub fn logs_since(&self, from: usize) -> Vec<String> {
        self.logs()[from..].iter().map(|(_, m)| m.clone()).collect()
    }

    /// Call `call`; it must return `status` and log a line containing `needle`.
    #[track_caller]
    pub fn expect(&self, status: fmi2Status, needle: &str, call: impl FnOnce(&Self) -> fmi2Status) {
        let n = self.logs().len();
        let s = call(self);
        let new = self.logs_since(n);
        assert_eq!(s, status, "{}: {new:#?}", self.name);
        assert!(
            new.iter().any(|m| m.contains(needle)),
            "{}: no log line containing {needle:?}: {new:#?}",
            self.name
        );
    }

    #[track_caller]
    pub fn ok(&self, s: fmi2Status) {
        assert_eq!(s, OK, "{}: {:#?}", self.name, self.logs());
    }

    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe {
            self.fmu.b.fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                0.0,
                stop.is_some().into(),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn setup_and_enter(&mut self) {
        self.ok(self.setup(None));
        self.ok(unsafe { self.fmu.b.fmi2EnterInitializationMode(self.c) });
    }

    /// Setup, enter and exit initialisation: stepComplete (CS) or Event Mode (ME).
    pub fn initialized(&mut self) {
        self.setup_and_enter();
        self.ok(unsafe { self.fmu.b.fmi2ExitInitializationMode(self.c) });
    }

    pub fn set_real(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { self.fmu.b.fmi2SetReal(self.c, &vr, 1, &value) }
    }

    pub fn get_real(&self, vr: u32) -> Result<f64, fmi2Status> {
        let mut v = f64::NAN;
        match unsafe { self.fmu.b.fmi2GetReal(self.c, &vr, 1, &mut v) } {
            OK => Ok(v),
            s => Err(s),
        }
    }

    /// One step of the spec's size from the current time (advanced if OK).
    pub fn step(&mut self) -> fmi2Status {
        let h = self.fmu.spec.step;
        let s = unsafe { self.fmu.b.fmi2DoStep(self.c, self.time, h, 1) };
        if s == OK {
            self.time += h;
        }
        s
    }

    /// [`Self::step`], which must succeed.
    #[track_caller]
    pub fn step_ok(&mut self) {
        let s = self.step();
        self.ok(s);
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = ptr::null_mut();
        self.ok(unsafe { self.fmu.b.fmi2GetFMUstate(self.c, &mut s) });
        s
    }

    /// Whether `call` is rejected as a call-sequence error.
    pub fn illegal(&self, call: impl FnOnce(&Self) -> fmi2Status) -> bool {
        let n = self.logs().len();
        let s = call(self);
        s == ERROR && self.logs_since(n).iter().any(|m| m.contains(ILLEGAL))
    }

    /// Check with calls whose cells differ between the states that the instance is in
    /// the Error state: `fmi2GetReal` and `fmi2Reset` allowed; `fmi2SetReal`,
    /// `fmi2Terminate` and (CS) `fmi2GetBooleanStatus` not.
    #[track_caller]
    pub fn assert_error_state(&self) {
        let b = &self.fmu.b;
        let input = self.fmu.spec.input;
        let mut v = 0.0;
        assert!(!self.illegal(|i| unsafe { b.fmi2GetReal(i.c, &input, 1, &mut v) }));
        assert!(self.illegal(|i| unsafe { b.fmi2SetReal(i.c, &input, 1, &0.0) }));
        assert!(self.illegal(|i| unsafe { b.fmi2Terminate(i.c) }));
        if !self.me {
            let mut t = 0;
            assert!(self.illegal(|i| unsafe {
                b.fmi2GetBooleanStatus(i.c, f::fmi2StatusKind_fmi2Terminated, &mut t)
            }));
        }
    }

    /// Check that the instance is in the fatal state: even what Error allows is refused.
    #[track_caller]
    pub fn assert_fatal_state(&self) {
        let b = &self.fmu.b;
        let input = self.fmu.spec.input;
        let mut v = 0.0;
        assert!(self.illegal(|i| unsafe { b.fmi2GetReal(i.c, &input, 1, &mut v) }));
        assert!(self.illegal(|i| unsafe { b.fmi2Reset(i.c) }));
        assert!(self.illegal(|i| unsafe { b.fmi2SetDebugLogging(i.c, 1, 0, ptr::null()) }));
    }

    /// Free now (`fmi2FreeInstance`).
    pub fn free(self) {
        drop(self)
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance of this library, freed exactly once.
        unsafe { self.fmu.b.fmi2FreeInstance(self.c) }
    }
}

// ---------------------------------------------------------------- the 44 functions

/// Every function of FMI 2.0 (Common, Model Exchange, Co-Simulation): 44.
pub const FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Valid arguments that do not come from the instance under test: FMU states and their
/// serialised bytes from a donor instance of the same interface, and a valid
/// continuous-state vector.
pub struct Donor<'a> {
    pub inst: Inst<'a>,
    pub state: fmi2FMUstate,
    pub bytes: Vec<u8>,
    pub x: Vec<f64>,
}

impl<'a> Donor<'a> {
    pub fn new(fmu: &'a Fmu, me: bool) -> Self {
        let mut inst = fmu.instance("donor", me);
        let state = inst.get_state();
        let mut size = 0;
        inst.ok(unsafe { fmu.b.fmi2SerializedFMUstateSize(inst.c, state, &mut size) });
        let mut bytes = vec![0u8; size];
        inst.ok(unsafe {
            fmu.b
                .fmi2SerializeFMUstate(inst.c, state, bytes.as_mut_ptr().cast(), size)
        });
        let mut x = vec![0.0; fmu.spec.info.n_states];
        if me {
            inst.initialized();
            inst.ok(unsafe {
                fmu.b
                    .fmi2GetContinuousStates(inst.c, x.as_mut_ptr(), x.len())
            });
        }
        Self {
            inst,
            state,
            bytes,
            x,
        }
    }

    /// A new FMU state (a copy of the donor's first one), owned by the caller.
    fn fresh_state(&self) -> fmi2FMUstate {
        let b = &self.inst.fmu.b;
        let mut s: fmi2FMUstate = ptr::null_mut();
        self.inst.ok(unsafe {
            b.fmi2DeSerializeFMUstate(
                self.inst.c,
                self.bytes.as_ptr().cast(),
                self.bytes.len(),
                &mut s,
            )
        });
        s
    }

    /// Free an FMU state of this library through the donor.
    fn free_state(&self, mut s: fmi2FMUstate) {
        if !s.is_null() {
            let b = &self.inst.fmu.b;
            self.inst
                .ok(unsafe { b.fmi2FreeFMUstate(self.inst.c, &mut s) });
        }
    }
}

/// The result of calling one function.
pub enum Called {
    /// A function with a status.
    Status(fmi2Status),
    /// `fmi2GetTypesPlatform`, `fmi2GetVersion`, `fmi2Instantiate` (no instance): the
    /// result was as the standard specifies.
    NoInstance,
    /// `fmi2FreeInstance`: the instance is gone.
    Freed,
}

/// Call `function` on `inst` with valid arguments (`donor`: of the same library and
/// interface). Frees what the call hands out.
#[expect(
    clippy::too_many_lines,
    reason = "one arm per FMI 2.0 function, in the standard's order: a table read by name"
)]
pub fn call(function: &str, inst: &mut Inst, donor: &Donor) -> Called {
    let b = &inst.fmu.b;
    let spec = inst.fmu.spec;
    let c = inst.c;
    let (input, output) = (spec.input, spec.output);
    let nx = spec.info.n_states;
    let ni = spec.info.n_event_indicators;
    let mut real = [0.0f64; 1];
    let mut int = [0i32; 1];
    let mut boolean = [0i32; 1];
    let mut string: [f::fmi2String; 1] = [ptr::null()];
    let mut buf = vec![0.0f64; nx.max(ni).max(1)];
    let time = inst.time;
    // SAFETY: every pointer is valid for the length passed; FMU states come from this
    // library.
    let s = unsafe {
        match function {
            "fmi2GetTypesPlatform" => {
                assert_eq!(CStr::from_ptr(b.fmi2GetTypesPlatform()), c"default");
                return Called::NoInstance;
            }
            "fmi2GetVersion" => {
                assert_eq!(CStr::from_ptr(b.fmi2GetVersion()), c"2.0");
                return Called::NoInstance;
            }
            "fmi2Instantiate" => {
                inst.fmu.instance("another", inst.me).free();
                return Called::NoInstance;
            }
            "fmi2FreeInstance" => return Called::Freed,
            "fmi2SetDebugLogging" => b.fmi2SetDebugLogging(c, 1, 0, ptr::null()),
            "fmi2SetupExperiment" => b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => b.fmi2EnterInitializationMode(c),
            "fmi2ExitInitializationMode" => b.fmi2ExitInitializationMode(c),
            "fmi2Terminate" => b.fmi2Terminate(c),
            "fmi2Reset" => b.fmi2Reset(c),
            "fmi2GetReal" => b.fmi2GetReal(c, &input, 1, real.as_mut_ptr()),
            "fmi2GetInteger" => b.fmi2GetInteger(c, ptr::null(), 0, int.as_mut_ptr()),
            "fmi2GetBoolean" => b.fmi2GetBoolean(c, ptr::null(), 0, boolean.as_mut_ptr()),
            "fmi2GetString" => b.fmi2GetString(c, ptr::null(), 0, string.as_mut_ptr()),
            "fmi2SetReal" => b.fmi2SetReal(c, &input, 1, &0.0),
            "fmi2SetInteger" => b.fmi2SetInteger(c, ptr::null(), 0, int.as_ptr()),
            "fmi2SetBoolean" => b.fmi2SetBoolean(c, ptr::null(), 0, boolean.as_ptr()),
            "fmi2SetString" => b.fmi2SetString(c, ptr::null(), 0, string.as_ptr()),
            "fmi2GetFMUstate" => {
                let mut st: fmi2FMUstate = ptr::null_mut();
                let s = b.fmi2GetFMUstate(c, &mut st);
                donor.free_state(st);
                s
            }
            "fmi2SetFMUstate" => b.fmi2SetFMUstate(c, donor.state),
            "fmi2FreeFMUstate" => {
                let mut st = donor.fresh_state();
                let s = b.fmi2FreeFMUstate(c, &mut st);
                donor.free_state(st);
                s
            }
            "fmi2SerializedFMUstateSize" => {
                let mut size = 0;
                b.fmi2SerializedFMUstateSize(c, donor.state, &mut size)
            }
            "fmi2SerializeFMUstate" => {
                let mut bytes = vec![0u8; donor.bytes.len()];
                b.fmi2SerializeFMUstate(c, donor.state, bytes.as_mut_ptr().cast(), bytes.len())
            }
            "fmi2DeSerializeFMUstate" => {
                let mut st: fmi2FMUstate = ptr::null_mut();
                let s = b.fmi2DeSerializeFMUstate(
                    c,
                    donor.bytes.as_ptr().cast(),
                    donor.bytes.len(),
                    &mut st,
                );
                donor.free_state(st);
                s
            }
            "fmi2GetDirectionalDerivative" => {
                let (unknown, known) = spec.partial();
                b.fmi2GetDirectionalDerivative(c, &unknown, 1, &known, 1, &1.0, real.as_mut_ptr())
            }
            "fmi2EnterEventMode" => b.fmi2EnterEventMode(c),
            "fmi2NewDiscreteStates" => {
                let mut info = f::fmi2EventInfo::default();
                b.fmi2NewDiscreteStates(c, &mut info)
            }
            "fmi2EnterContinuousTimeMode" => b.fmi2EnterContinuousTimeMode(c),
            "fmi2CompletedIntegratorStep" => {
                let (mut enter, mut terminate) = (0, 0);
                b.fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut terminate)
            }
            "fmi2SetTime" => b.fmi2SetTime(c, time),
            "fmi2SetContinuousStates" => b.fmi2SetContinuousStates(c, donor.x.as_ptr(), nx),
            "fmi2GetDerivatives" => b.fmi2GetDerivatives(c, buf.as_mut_ptr(), nx),
            "fmi2GetEventIndicators" => b.fmi2GetEventIndicators(c, buf.as_mut_ptr(), ni),
            "fmi2GetContinuousStates" => b.fmi2GetContinuousStates(c, buf.as_mut_ptr(), nx),
            "fmi2GetNominalsOfContinuousStates" => {
                b.fmi2GetNominalsOfContinuousStates(c, buf.as_mut_ptr(), nx)
            }
            "fmi2SetRealInputDerivatives" => b.fmi2SetRealInputDerivatives(c, &input, 1, &1, &0.0),
            "fmi2GetRealOutputDerivatives" => {
                b.fmi2GetRealOutputDerivatives(c, &output, 1, &1, real.as_mut_ptr())
            }
            "fmi2DoStep" => b.fmi2DoStep(c, time, spec.step, 1),
            "fmi2CancelStep" => b.fmi2CancelStep(c),
            "fmi2GetStatus" => {
                let mut st = OK;
                b.fmi2GetStatus(c, f::fmi2StatusKind_fmi2DoStepStatus, &mut st)
            }
            "fmi2GetRealStatus" => b.fmi2GetRealStatus(
                c,
                f::fmi2StatusKind_fmi2LastSuccessfulTime,
                real.as_mut_ptr(),
            ),
            "fmi2GetIntegerStatus" => {
                b.fmi2GetIntegerStatus(c, f::fmi2StatusKind_fmi2DoStepStatus, int.as_mut_ptr())
            }
            "fmi2GetBooleanStatus" => {
                b.fmi2GetBooleanStatus(c, f::fmi2StatusKind_fmi2Terminated, boolean.as_mut_ptr())
            }
            "fmi2GetStringStatus" => {
                b.fmi2GetStringStatus(c, f::fmi2StatusKind_fmi2PendingStatus, string.as_mut_ptr())
            }
            other => panic!("unknown function {other}"),
        }
    };
    Called::Status(s)
}
