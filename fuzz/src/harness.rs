//! The importer side of the fuzzing: live instances, FMU states and blobs, and the
//! checks applied to every call's result. [`Harness::op`] is the whole state machine of
//! the calls, one arm per operation; each call family's methods are in a submodule.

use super::*;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr;
use std::sync::{Mutex, Once, OnceLock, PoisonError};

use fmi2_export::Model;
use fmi2_export::abi;
use fmi2_export::fmi_sys::fmi2::*;
use model_description::{Causality, Kind, ModelInfo};

mod co_simulation;
mod fmu_state;
mod lifecycle;
mod model_exchange;
mod values;

pub(crate) use fmu_state::Slots;
pub(crate) use lifecycle::{categories, guid_arg};

/// A live instance and the time where its next step starts (`fmi2Component` and
/// `fmi3Instance` are both `void*`).
pub(crate) struct Inst {
    pub(crate) c: *mut c_void,
    pub(crate) time: f64,
}

/// The live instances: operand `i` names instance `i % n`; 255, or `i` without any
/// instance, names NULL.
#[derive(Default)]
pub(crate) struct Insts(pub(crate) Vec<Inst>);

impl Insts {
    pub(crate) fn c(&self, i: u8) -> *mut c_void {
        self.get(i).map_or(ptr::null_mut(), |x| x.c)
    }

    fn index(&self, i: u8) -> Option<usize> {
        (!self.0.is_empty() && i != 255).then(|| i as usize % self.0.len())
    }

    pub(crate) fn get(&self, i: u8) -> Option<&Inst> {
        self.index(i).map(|k| &self.0[k])
    }

    /// Instance `i`'s time (0 if NULL).
    pub(crate) fn time(&self, i: u8) -> f64 {
        self.get(i).map_or(0.0, |x| x.time)
    }

    /// Instance `i`'s time is now `t` (where the next step starts).
    pub(crate) fn set_time(&mut self, i: u8, t: f64) {
        if let Some(k) = self.index(i) {
            self.0[k].time = t;
        }
    }

    /// Forget instance `i`; its pointer (NULL if none).
    pub(crate) fn remove(&mut self, i: u8) -> *mut c_void {
        self.index(i)
            .map_or(ptr::null_mut(), |k| self.0.remove(k).c)
    }
}

struct Harness<M: Model> {
    info: &'static ModelInfo,
    guid: CString,
    other_guid: CString,
    insts: Insts,
    slots: Slots,
    strict: bool,
    trace: bool,
    parameters: Parameters,
    _m: std::marker::PhantomData<M>,
}

/// The values `fmi2SetReal` gives a parameter.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Parameters {
    /// As drawn (near the start value, small, any `f64`, or a special value).
    Any,
    /// From a palette: the start value, its double or half, or a special value (0, -0,
    /// NaN, ±Inf, ±1e300, the smallest subnormal, MAX). Parameter sets then repeat, so a
    /// model that does expensive work per parameter set and caches it (the controller's
    /// LQR design) serves most inputs from its cache: the same shipped code, exercised at
    /// the rate of its calls instead of its Riccati equations.
    Palette,
}

impl Parameters {
    /// The value of a parameter whose start value is `start`, drawn as `r`.
    pub(crate) fn value(self, r: Real, start: f64) -> f64 {
        match (self, r) {
            (Parameters::Palette, Real::NearStart(k)) => {
                start * [1.0, 2.0, 0.5, 1.0][(k as u8 % 4) as usize]
            }
            (Parameters::Palette, Real::Small(_) | Real::Any(_)) => start,
            _ => r.value(start),
        }
    }
}

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

struct Sink;
impl log::Log for Sink {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        // Format the message (reads every byte the FMU sent); keep it out of stderr but
        // with FMU_FUZZ_TRACE.
        let s = format!("{}", record.args());
        if trace() {
            eprintln!("trace:   log: {s}");
        }
        std::hint::black_box(s);
    }
    fn flush(&self) {}
}

/// The instance environment the harness passes (or NULL).
pub(crate) static ENV: u8 = 0;

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}
unsafe extern "C" fn alloc_cb(n: usize, size: usize) -> *mut c_void {
    unsafe { calloc(n, size) }
}
unsafe extern "C" fn free_cb(p: *mut c_void) {
    unsafe { free(p) }
}

pub(crate) fn trace() -> bool {
    static TRACE: OnceLock<bool> = OnceLock::new();
    *TRACE.get_or_init(|| std::env::var_os("FMU_FUZZ_TRACE").is_some())
}

pub(crate) fn setup_once() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = log::set_logger(&Sink);
        log::set_max_level(log::LevelFilter::Trace);
        // libfuzzer-sys's hook aborts on *any* panic, even one the FMU catches and
        // reports as fmi2Fatal (its design). Keep that only in strict mode; otherwise a
        // panic that escapes still aborts (libfuzzer-sys's catch_unwind), a caught one
        // is the FMU's business.
        // The harness's own assertions (an invariant broken) are still printed.
        if std::env::var_os("FMU_FUZZ_STRICT").is_none() {
            let _ = std::panic::take_hook();
            std::panic::set_hook(Box::new(|info| {
                let here = std::path::Path::new(file!()).parent().unwrap();
                if info
                    .location()
                    .is_some_and(|l| std::path::Path::new(l.file()).starts_with(here))
                {
                    eprintln!("fmu-fuzz: {info}");
                }
            }));
        }
    });
}

/// The model's GUID and a well-formed GUID of a model with the same variables under
/// another name, computed once per model (they are constant; hashing the table per input
/// was a tenth of an execution).
pub(crate) fn guids(info: &'static ModelInfo) -> (CString, CString) {
    static GUIDS: Mutex<Vec<(usize, CString, CString)>> = Mutex::new(Vec::new());
    let key = ptr::from_ref(info) as usize;
    let mut guids = GUIDS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, g, o)) = guids.iter().find(|(k, ..)| *k == key) {
        return (g.clone(), o.clone());
    }
    let g = CString::new(model_description::guid(info)).unwrap();
    let o = CString::new(model_description::guid(&ModelInfo {
        model_identifier: "Other",
        ..info.clone()
    }))
    .unwrap();
    guids.push((key, g.clone(), o.clone()));
    (g, o)
}

/// Run the operations against model `M`, parameters as drawn.
pub fn run<M: Model>(ops: Ops) {
    run_with::<M>(ops, Parameters::Any);
}

/// Run the operations against model `M`, parameters as `parameters` says.
pub fn run_with<M: Model>(ops: Ops, parameters: Parameters) {
    setup_once();
    let info = M::info();
    let (guid, other_guid) = guids(info);
    let mut h = Harness::<M> {
        info,
        guid,
        other_guid,
        insts: Insts::default(),
        slots: Slots::default(),
        strict: std::env::var_os("FMU_FUZZ_STRICT").is_some(),
        trace: trace(),
        parameters,
        _m: std::marker::PhantomData,
    };
    for op in ops.0 {
        // SAFETY: the harness keeps the importer's side of the contract (module docs).
        unsafe { h.op(op) };
    }
    unsafe { h.cleanup() };
}

fn is_real(k: &Kind) -> bool {
    matches!(k, Kind::Real { .. })
}
fn is_integer(k: &Kind) -> bool {
    matches!(k, Kind::Integer { .. } | Kind::Enumeration { .. })
}
fn is_boolean(k: &Kind) -> bool {
    matches!(k, Kind::Boolean { .. })
}
/// No String variables: a String value reference is always another type's or arbitrary.
fn is_string(_: &Kind) -> bool {
    false
}

/// The index in `info.variables` of the variable `v` selects: mostly one of those whose
/// kind is `want`, sometimes any; `None`: an arbitrary value reference (`v.raw`).
pub(crate) fn pick(info: &ModelInfo, v: Vr, want: fn(&Kind) -> bool) -> Option<usize> {
    let vars = info.variables;
    if v.sel < 200 {
        let typed = || (0..vars.len()).filter(|&k| want(&vars[k].kind));
        let n = typed().count();
        if n > 0 {
            return typed().nth(v.idx as usize % n);
        }
    }
    (v.sel < 230 && !vars.is_empty()).then(|| v.idx as usize % vars.len())
}

/// The start value of a variable of kind `k`, as a Real (1 if it has none).
pub(crate) fn start_of(k: &Kind) -> f64 {
    match *k {
        Kind::Real { start, .. } => start.unwrap_or(1.0),
        Kind::Integer { start } | Kind::Enumeration { start, .. } => start.unwrap_or(1) as f64,
        Kind::Boolean { start } => start.unwrap_or(false) as u8 as f64,
    }
}

impl<M: Model> Harness<M> {
    /// One operation: the calls it makes, by family.
    unsafe fn op(&mut self, op: Op) {
        use Op::*;
        // SAFETY (every arm): the harness keeps the importer's side of the contract.
        unsafe {
            match op {
                // Lifecycle.
                Instantiate(a) => self.instantiate(a),
                Free(i) => self.free(i),
                Boot(i, start) => self.boot(i, start),
                SetupExperiment(a) => self.setup_experiment(a),
                EnterInit(i) => self.simple(
                    "fmi2EnterInitializationMode",
                    i,
                    abi::enter_initialization_mode::<M>,
                ),
                ExitInit(i) => self.simple(
                    "fmi2ExitInitializationMode",
                    i,
                    abi::exit_initialization_mode::<M>,
                ),
                Terminate(i) => self.simple("fmi2Terminate", i, abi::terminate::<M>),
                Reset(i) => self.reset(i),
                SetDebugLogging {
                    i,
                    on,
                    cats,
                    null_array,
                } => self.set_debug_logging(i, on, &cats, null_array),
                // Values.
                SetReal { i, vars } => self.set_real(i, &vars),
                GetReal {
                    i,
                    vrs,
                    null_values,
                } => self.get_real(i, &vrs, null_values),
                SetInteger { i, vars } => self.set_integer(i, &vars),
                GetInteger { i, vrs } => self.get_integer(i, &vrs),
                SetBoolean { i, vars } => self.set_boolean(i, &vars),
                GetBoolean { i, vrs } => self.get_boolean(i, &vrs),
                SetString { i, vars } => self.set_string(i, &vars),
                GetString { i, vrs } => self.get_string(i, &vrs),
                // Co-Simulation.
                DoStep(a) => self.do_step(a),
                CancelStep(i) => self.simple("fmi2CancelStep", i, abi::cancel_step::<M>),
                Status {
                    i,
                    which,
                    kind,
                    null,
                } => self.status(i, which, kind, null),
                // FMU state.
                GetState { i, reuse, null_ptr } => self.get_state(i, reuse, null_ptr),
                SetState { i, slot } => self.set_state(i, slot),
                FreeState { i, slot } => self.free_state(i, slot),
                StateSize { i, slot } => self.state_size(i, slot),
                Serialize {
                    i,
                    slot,
                    size_delta,
                } => self.serialize(i, slot, size_delta),
                Deserialize { i, blob, reuse } => self.deserialize(i, blob, reuse),
                // Model Exchange.
                SetTime { i, t } => self.set_time(i, t),
                SetContinuousStates { i, x, n, null } => self.set_continuous_states(i, &x, n, null),
                GetMeArray { i, which, n, null } => self.get_me_array(i, which, n, null),
                EnterEventMode(i) => {
                    self.simple("fmi2EnterEventMode", i, abi::enter_event_mode::<M>)
                }
                NewDiscreteStates { i, null } => self.new_discrete_states(i, null),
                EnterContinuousTimeMode(i) => self.simple(
                    "fmi2EnterContinuousTimeMode",
                    i,
                    abi::enter_continuous_time_mode::<M>,
                ),
                CompletedIntegratorStep { i, null } => self.completed_integrator_step(i, null),
                DirectionalDerivative { i, unknown, known } => {
                    self.directional_derivative(i, &unknown, &known)
                }
                InputDerivatives { i, vars, get } => self.input_derivatives(i, &vars, get),
                Platform => {
                    std::hint::black_box(CStr::from_ptr(abi::get_types_platform::<M>()));
                    std::hint::black_box(CStr::from_ptr(abi::get_version::<M>()));
                }
            }
        }
    }

    /// A call whose only argument is the instance.
    unsafe fn simple(&mut self, name: &str, i: u8, f: unsafe fn(fmi2Component) -> fmi2Status) {
        // SAFETY: a live instance or NULL.
        self.check(name, unsafe { f(self.c(i)) });
    }

    fn c(&self, i: u8) -> fmi2Component {
        self.insts.c(i)
    }

    /// Instance `i`'s time is now `t` (where the next step starts).
    fn set_time_of(&mut self, i: u8, t: f64) {
        self.insts.set_time(i, t);
    }

    fn check(&self, f: &str, s: fmi2Status) -> fmi2Status {
        assert!((0..=5).contains(&s), "{f} returned status {s}");
        if self.trace {
            eprintln!("trace: {f} -> {s}");
        }
        if self.strict {
            assert_ne!(s, FATAL, "{f} returned fmi2Fatal (a panic inside the FMU)");
        }
        s
    }

    /// Value reference and start value for `v`: mostly one of the base type `want`,
    /// sometimes any variable's, sometimes arbitrary.
    fn vr(&self, v: Vr, want: fn(&Kind) -> bool) -> (u32, f64) {
        let vars = self.info.variables;
        pick(self.info, v, want).map_or((v.raw, 1.0), |k| (vars[k].vr, start_of(&vars[k].kind)))
    }

    /// Free every state (through a fresh instance, whatever the others' states) and
    /// every instance, so LeakSanitizer sees only the FMU's own leaks.
    unsafe fn cleanup(&mut self) {
        unsafe {
            if !self.slots.states.is_empty() {
                let callbacks = fmi2CallbackFunctions {
                    logger: Some(logger::callback_logger_handler),
                    allocateMemory: None,
                    freeMemory: None,
                    stepFinished: None,
                    componentEnvironment: ptr::null_mut(),
                };
                let c = abi::instantiate::<M>(
                    c"janitor".as_ptr(),
                    fmi2Type_fmi2CoSimulation,
                    self.guid.as_ptr(),
                    c"file:///tmp".as_ptr(),
                    &callbacks,
                    0,
                    0,
                );
                assert!(
                    !c.is_null(),
                    "fmi2Instantiate with the right GUID returned NULL"
                );
                for mut st in self.slots.states.drain(..) {
                    let s = abi::free_fmu_state::<M>(c, &mut st);
                    assert_eq!(s, OK, "fmi2FreeFMUstate of a live state failed");
                    assert!(
                        st.is_null(),
                        "fmi2FreeFMUstate did not set *FMUstate to NULL"
                    );
                }
                abi::free_instance::<M>(c);
            }
            for inst in self.insts.0.drain(..) {
                abi::free_instance::<M>(inst.c);
            }
        }
    }
}
