//! The importer side of the FMI 3.0 fuzzing: the state (instances, FMU states, blobs,
//! of the shared [`Insts`] and [`Slots`]) and the checks applied to every call's
//! result. [`Harness::op`] is the state machine of the calls, one arm per operation;
//! each call family's methods are in a submodule.

use super::*;
use crate::harness::{ENV, Inst, Insts, Parameters, Slots, guids, pick, setup_once, trace};
use crate::{Blob, MAX_INSTANCES, MAX_LEN, Real, SetupArgs, Str, Vr, ptr_of};
use std::ffi::{CStr, CString, c_void};
use std::ptr;
use std::sync::{Mutex, PoisonError};

use fmi2_export::Model;
use fmi2_export::abi3 as abi;
use fmi2_export::fmi_sys::fmi3::*;
use model_description::{FMI3_TIME_VR, Kind, ModelInfo, Variable};

mod co_simulation;
mod fmu_state;
mod lifecycle;
mod model_exchange;
mod values;

const OK: fmi3Status = fmi3Status_fmi3OK;
const WARNING: fmi3Status = fmi3Status_fmi3Warning;
const DISCARD: fmi3Status = fmi3Status_fmi3Discard;
const FATAL: fmi3Status = fmi3Status_fmi3Fatal;

struct Harness<M: Model> {
    info: &'static ModelInfo,
    /// The FMI 3.0 value reference of each of `info.variables`.
    vr3: &'static [u32],
    token: CString,
    other_token: CString,
    insts: Insts,
    slots: Slots,
    strict: bool,
    trace: bool,
    parameters: Parameters,
    _m: std::marker::PhantomData<M>,
}

/// Run the operations against model `M`, parameters as drawn.
pub fn run<M: Model>(ops: Ops) {
    run_with::<M>(ops, Parameters::Any);
}

/// Run the operations against model `M`, parameters as `parameters` says.
pub fn run_with<M: Model>(ops: Ops, parameters: Parameters) {
    setup_once();
    let info = M::info();
    let (token, other_token) = guids(info);
    let mut h = Harness::<M> {
        info,
        vr3: fmi3_vrs(info),
        token,
        other_token,
        insts: Insts::default(),
        slots: Slots::default(),
        strict: std::env::var_os("FMU_FUZZ_STRICT").is_some(),
        trace: trace(),
        parameters,
        _m: std::marker::PhantomData,
    };
    for op in ops.0 {
        if h.trace {
            eprintln!("trace: {op:?}");
        }
        // SAFETY: the harness keeps the importer's side of the contract (crate docs).
        unsafe { h.op(op) };
    }
    unsafe { h.cleanup() };
}

/// The FMI 3.0 value references of `info`'s variables, computed once per model.
fn fmi3_vrs(info: &'static ModelInfo) -> &'static [u32] {
    static VRS: Mutex<Vec<(usize, &'static [u32])>> = Mutex::new(Vec::new());
    let key = ptr::from_ref(info) as usize;
    let mut all = VRS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, v)) = all.iter().find(|(k, _)| *k == key) {
        return v;
    }
    let v: Vec<u32> = info.variables.iter().map(|x| info.fmi3_vr(x)).collect();
    let v: &'static [u32] = Vec::leak(v);
    all.push((key, v));
    v
}

/// The `logMessage` callback: the status in range, the environment the harness's, the
/// strings readable. A broken invariant panics here, which aborts (an `extern "C"`
/// function does not unwind): a crash for libFuzzer, with the message printed.
unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    assert!(status <= FATAL, "logMessage with status {status}");
    let ours = (&raw const ENV).cast_mut().cast::<c_void>();
    assert!(
        env.is_null() || env == ours,
        "logMessage with a foreign environment"
    );
    assert!(!message.is_null(), "logMessage with a NULL message");
    // SAFETY: the FMU passes NUL-terminated strings (or a NULL category).
    let (category, message) = unsafe {
        let category = (!category.is_null()).then(|| CStr::from_ptr(category));
        (category, CStr::from_ptr(message))
    };
    let category = category.map_or("(NULL)".into(), CStr::to_string_lossy);
    let message = message.to_string_lossy();
    if trace() {
        eprintln!("trace:   log: [{status}] {category}: {message}");
    }
    std::hint::black_box((category, message));
}

fn is_float64(k: &Kind) -> bool {
    matches!(k, Kind::Real { .. })
}
fn is_int32(k: &Kind) -> bool {
    matches!(k, Kind::Integer { .. })
}
fn is_int64(k: &Kind) -> bool {
    matches!(k, Kind::Enumeration { .. })
}
fn is_boolean(k: &Kind) -> bool {
    matches!(k, Kind::Boolean { .. })
}
/// No variable has the absent types: any variable's value reference is another type's.
fn any(_: &Kind) -> bool {
    true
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
                Free(i) => abi::free_instance::<M>(self.insts.remove(i)),
                Boot(i, start) => self.boot(i, start),
                EnterInit(a) => self.enter_initialization_mode(a),
                ExitInit(i) => self.simple(
                    "fmi3ExitInitializationMode",
                    i,
                    abi::exit_initialization_mode::<M>,
                ),
                Terminate(i) => self.simple("fmi3Terminate", i, abi::terminate::<M>),
                Reset(i) => self.reset(i),
                SetDebugLogging {
                    i,
                    on,
                    cats,
                    null_array,
                } => self.set_debug_logging(i, on, &cats, null_array),
                Version => {
                    std::hint::black_box(CStr::from_ptr(abi::get_version::<M>()));
                }
                // Values.
                SetFloat64 { i, vars, shape } => self.set_float64(i, &vars, shape),
                GetFloat64 { i, vrs, shape } => self.get_float64(i, &vrs, shape),
                SetInt32 { i, vars, shape } => self.set_int32(i, &vars, shape),
                GetInt32 { i, vrs, shape } => self.get_int32(i, &vrs, shape),
                SetInt64 { i, vars, shape } => self.set_int64(i, &vars, shape),
                GetInt64 { i, vrs, shape } => self.get_int64(i, &vrs, shape),
                SetBoolean { i, vars, shape } => self.set_boolean(i, &vars, shape),
                GetBoolean { i, vrs, shape } => self.get_boolean(i, &vrs, shape),
                Absent {
                    i,
                    which,
                    vrs,
                    shape,
                } => self.absent(i, which, &vrs, shape),
                // Co-Simulation, and what this FMU does not provide.
                DoStep(a) => self.do_step(a),
                Unsupported(a) => self.unsupported(a),
                // FMU state.
                GetState { i, reuse, null_ptr } => self.get_state(i, reuse, null_ptr),
                SetState { i, slot } => self.set_state(i, slot),
                FreeState { i, slot } => self.free_state(i, slot),
                StateSize { i, slot, null } => self.state_size(i, slot, null),
                Serialize {
                    i,
                    slot,
                    size_delta,
                } => self.serialize(i, slot, size_delta),
                Deserialize { i, blob, reuse } => self.deserialize(i, blob, reuse),
                // Model Exchange.
                op => self.model_exchange(op),
            }
        }
    }

    /// The Model Exchange operations.
    unsafe fn model_exchange(&mut self, op: Op) {
        use Op::*;
        // SAFETY (every arm): the harness keeps the importer's side of the contract.
        unsafe {
            match op {
                SetTime { i, t } => self.set_time(i, t),
                SetContinuousStates { i, x, n, null } => self.set_continuous_states(i, &x, n, null),
                GetMeArray { i, which, n, null } => self.get_me_array(i, which, n, null),
                GetNumber { i, states, null } => self.get_number(i, states, null),
                EnterEventMode(i) => {
                    self.simple("fmi3EnterEventMode", i, abi::enter_event_mode::<M>)
                }
                UpdateDiscreteStates { i, nulls } => self.update_discrete_states(i, nulls),
                EnterContinuousTimeMode(i) => self.simple(
                    "fmi3EnterContinuousTimeMode",
                    i,
                    abi::enter_continuous_time_mode::<M>,
                ),
                CompletedIntegratorStep {
                    i,
                    no_set_prior,
                    nulls,
                } => self.completed_integrator_step(i, no_set_prior, nulls),
                _ => unreachable!("not a Model Exchange operation"),
            }
        }
    }

    /// A call whose only argument is the instance.
    unsafe fn simple(&mut self, name: &str, i: u8, f: unsafe fn(fmi3Instance) -> fmi3Status) {
        // SAFETY: a live instance or NULL.
        self.check(name, unsafe { f(self.c(i)) });
    }

    fn c(&self, i: u8) -> fmi3Instance {
        self.insts.c(i)
    }

    fn check(&self, f: &str, s: fmi3Status) -> fmi3Status {
        assert!(s <= FATAL, "{f} returned status {s}");
        if self.trace {
            eprintln!("trace: {f} -> {s}");
        }
        if self.strict {
            assert_ne!(s, FATAL, "{f} returned fmi3Fatal (a panic inside the FMU)");
        }
        s
    }

    /// The FMI 3.0 value reference `v` selects, and its variable: mostly one of kind
    /// `want`, sometimes any variable's, sometimes `time`'s, sometimes arbitrary.
    fn vr(&self, v: Vr, want: fn(&Kind) -> bool) -> (u32, Option<&'static Variable>) {
        if (230..240).contains(&v.sel) {
            return (FMI3_TIME_VR, None);
        }
        match pick(self.info, v, want) {
            Some(k) => (self.vr3[k], Some(&self.info.variables[k])),
            None => (v.raw, None),
        }
    }

    /// The value references `vrs` select (at most `MAX_LEN`).
    fn vrs(&self, vrs: &[Vr], want: fn(&Kind) -> bool) -> Vec<u32> {
        vrs.iter()
            .take(MAX_LEN)
            .map(|&v| self.vr(v, want).0)
            .collect()
    }

    /// Free every state (through a fresh instance, whatever the others' states) and
    /// every instance, so LeakSanitizer sees only the FMU's own leaks.
    unsafe fn cleanup(&mut self) {
        unsafe {
            if !self.slots.states.is_empty() {
                let c = abi::instantiate_co_simulation::<M>(
                    c"janitor".as_ptr(),
                    self.token.as_ptr(),
                    c"/tmp".as_ptr(),
                    false,
                    false,
                    false,
                    false,
                    ptr::null(),
                    0,
                    ptr::null_mut(),
                    Some(log_message),
                    None,
                );
                assert!(
                    !c.is_null(),
                    "fmi3InstantiateCoSimulation with the right token returned NULL"
                );
                for mut st in self.slots.states.drain(..) {
                    let s = abi::free_fmu_state::<M>(c, &mut st);
                    assert_eq!(s, OK, "fmi3FreeFMUState of a live state failed");
                    assert!(
                        st.is_null(),
                        "fmi3FreeFMUState did not set *FMUState to NULL"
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

/// Every byte of an `fmi3Boolean` output must be 0 or 1 (the importer reads a `bool`).
fn assert_bools(f: &str, what: &str, bytes: &[u8]) {
    for (k, &b) in bytes.iter().enumerate() {
        assert!(
            b <= 1,
            "{f} wrote the byte {b} into the fmi3Boolean {what}[{k}]"
        );
    }
}

/// NULL where bit `k` of `nulls` is set, else `p`.
fn or_null<T>(p: *mut T, nulls: Option<u8>, k: u32) -> *mut T {
    match nulls {
        Some(m) if m & (1 << k) != 0 => ptr::null_mut(),
        _ => p,
    }
}
