//! The importer side of the fuzzing: live instances, FMU states and blobs, and the
//! checks applied to every call's result.

use super::*;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr;
use std::sync::Once;

use fmi2_export::Model;
use fmi2_export::abi;
use fmi2_export::fmi_sys::fmi2::*;
use model_description::{Kind, ModelInfo};

struct Inst {
    c: fmi2Component,
    time: f64,
}

struct Harness<M: Model> {
    info: &'static ModelInfo,
    guid: CString,
    other_guid: CString,
    insts: Vec<Inst>,
    states: Vec<fmi2FMUstate>,
    blobs: Vec<Vec<u8>>,
    strict: bool,
    trace: bool,
    _m: std::marker::PhantomData<M>,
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
        // Format the message (reads every byte the FMU sent); keep it out of stderr.
        let s = format!("{}", record.args());
        std::hint::black_box(s);
    }
    fn flush(&self) {}
}

static ENV: u8 = 0;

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

fn setup_once() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = log::set_logger(&Sink);
        log::set_max_level(log::LevelFilter::Trace);
        // libfuzzer-sys's hook aborts on *any* panic, even one the FMU catches and
        // reports as fmi2Fatal (its design). Keep that only in strict mode; otherwise a
        // panic that escapes still aborts (libfuzzer-sys's catch_unwind), a caught one
        // is the FMU's business.
        if std::env::var_os("FMU_FUZZ_STRICT").is_none() {
            let _ = std::panic::take_hook();
            std::panic::set_hook(Box::new(|_| {}));
        }
    });
}

/// Run the operations against model `M`.
pub fn run<M: Model>(ops: Ops) {
    setup_once();
    let info = M::info();
    let mut h = Harness::<M> {
        info,
        guid: CString::new(model_description::guid(info)).unwrap(),
        // A well-formed GUID of a model with the same variables under another name.
        other_guid: CString::new(model_description::guid(&ModelInfo {
            model_identifier: "Other",
            ..info.clone()
        }))
        .unwrap(),
        insts: Vec::new(),
        states: Vec::new(),
        blobs: Vec::new(),
        strict: std::env::var_os("FMU_FUZZ_STRICT").is_some(),
        trace: std::env::var_os("FMU_FUZZ_TRACE").is_some(),
        _m: std::marker::PhantomData,
    };
    for op in ops.0 {
        // SAFETY: the harness keeps the importer's side of the contract (module docs).
        unsafe { h.op(op) };
    }
    unsafe { h.cleanup() };
}

impl<M: Model> Harness<M> {
    fn c(&self, i: u8) -> fmi2Component {
        if self.insts.is_empty() || i == 255 {
            ptr::null_mut()
        } else {
            self.insts[i as usize % self.insts.len()].c
        }
    }

    fn inst(&mut self, i: u8) -> Option<&mut Inst> {
        if self.insts.is_empty() || i == 255 {
            None
        } else {
            let n = self.insts.len();
            Some(&mut self.insts[i as usize % n])
        }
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

    /// Value reference and start value for `v`; `want` selects the base type.
    fn vr(&self, v: Vr, want: fn(&Kind) -> bool) -> (u32, f64) {
        let vars = self.info.variables;
        let start = |k: &Kind| match *k {
            Kind::Real { start, .. } => start.unwrap_or(1.0),
            Kind::Integer { start } | Kind::Enumeration { start, .. } => start.unwrap_or(1) as f64,
            Kind::Boolean { start } => start.unwrap_or(false) as u8 as f64,
        };
        if v.sel < 200 {
            let typed: Vec<_> = vars.iter().filter(|x| want(&x.kind)).collect();
            if !typed.is_empty() {
                let x = typed[v.idx as usize % typed.len()];
                return (x.vr, start(&x.kind));
            }
        }
        if v.sel < 230 && !vars.is_empty() {
            let x = &vars[v.idx as usize % vars.len()];
            return (x.vr, start(&x.kind));
        }
        (v.raw, 1.0)
    }

    fn slot(&self, s: u8) -> Option<usize> {
        (!self.states.is_empty()).then(|| s as usize % self.states.len())
    }

    unsafe fn op(&mut self, op: Op) {
        use Op::*;
        let real = |k: &Kind| matches!(k, Kind::Real { .. });
        let int = |k: &Kind| matches!(k, Kind::Integer { .. } | Kind::Enumeration { .. });
        let boolean = |k: &Kind| matches!(k, Kind::Boolean { .. });
        let string = |_: &Kind| false;
        unsafe {
            match op {
                Instantiate {
                    name,
                    fmu_type,
                    guid,
                    resource,
                    no_logger,
                    alloc,
                    env,
                    no_callbacks,
                    visible,
                    logging_on,
                } => {
                    if self.insts.len() >= MAX_INSTANCES {
                        return;
                    }
                    let name = name.make("fuzz");
                    let resource = resource.make("file:///tmp/fmu%20resources");
                    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
                    let mut mangled = self.guid.as_bytes().to_vec();
                    let guid = match guid {
                        Guid::Right => Some(self.guid.clone()),
                        Guid::OtherModel => Some(self.other_guid.clone()),
                        Guid::Wrong => Some(wrong),
                        Guid::Null => None,
                        Guid::Mangled(k) => {
                            let n = mangled.len();
                            mangled[k as usize % n] ^= 0x20;
                            mangled.retain(|&b| b != 0);
                            Some(CString::new(mangled).unwrap())
                        }
                    };
                    let fmu_type = match fmu_type {
                        FmuType::Cs => fmi2Type_fmi2CoSimulation,
                        FmuType::Me => fmi2Type_fmi2ModelExchange,
                        FmuType::Raw(k) => k,
                    };
                    let callbacks = fmi2CallbackFunctions {
                        logger: if no_logger {
                            None
                        } else {
                            Some(logger::callback_logger_handler)
                        },
                        allocateMemory: alloc.then_some(
                            alloc_cb as unsafe extern "C" fn(usize, usize) -> *mut c_void,
                        ),
                        freeMemory: alloc.then_some(free_cb as unsafe extern "C" fn(*mut c_void)),
                        stepFinished: None,
                        componentEnvironment: if env {
                            (&raw const ENV) as *mut c_void
                        } else {
                            ptr::null_mut()
                        },
                    };
                    let cb: *const fmi2CallbackFunctions = if no_callbacks {
                        ptr::null()
                    } else {
                        &callbacks
                    };
                    let c = abi::instantiate::<M>(
                        ptr_of(&name),
                        fmu_type,
                        ptr_of(&guid),
                        ptr_of(&resource),
                        cb,
                        visible as i32,
                        logging_on as i32,
                    );
                    drop((name, resource, guid, callbacks));
                    if !c.is_null() {
                        self.insts.push(Inst { c, time: 0.0 });
                    }
                }
                Free(i) => {
                    if let Some(k) =
                        (!self.insts.is_empty() && i != 255).then(|| i as usize % self.insts.len())
                    {
                        let inst = self.insts.remove(k);
                        abi::free_instance::<M>(inst.c);
                    } else {
                        abi::free_instance::<M>(ptr::null_mut());
                    }
                }
                Boot(i, start) => {
                    let c = self.c(i);
                    let t0 = start.map_or(0.0, |r| r.value(0.0));
                    let s = self.check(
                        "fmi2SetupExperiment",
                        abi::setup_experiment::<M>(c, 0, 0.0, t0, 0, 0.0),
                    );
                    if s == OK {
                        if let Some(inst) = self.inst(i) {
                            inst.time = t0;
                        }
                    }
                    self.check(
                        "fmi2EnterInitializationMode",
                        abi::enter_initialization_mode::<M>(c),
                    );
                    self.check(
                        "fmi2ExitInitializationMode",
                        abi::exit_initialization_mode::<M>(c),
                    );
                }
                SetupExperiment {
                    i,
                    tol_defined,
                    tol,
                    start,
                    stop_defined,
                    stop,
                } => {
                    let c = self.c(i);
                    let t0 = start.value(0.0);
                    let s = abi::setup_experiment::<M>(
                        c,
                        tol_defined as i32,
                        tol.value(1e-6),
                        t0,
                        stop_defined as i32,
                        stop.value(10.0),
                    );
                    if self.check("fmi2SetupExperiment", s) == OK {
                        if let Some(inst) = self.inst(i) {
                            inst.time = t0;
                        }
                    }
                }
                EnterInit(i) => {
                    self.check(
                        "fmi2EnterInitializationMode",
                        abi::enter_initialization_mode::<M>(self.c(i)),
                    );
                }
                ExitInit(i) => {
                    self.check(
                        "fmi2ExitInitializationMode",
                        abi::exit_initialization_mode::<M>(self.c(i)),
                    );
                }
                Terminate(i) => {
                    self.check("fmi2Terminate", abi::terminate::<M>(self.c(i)));
                }
                Reset(i) => {
                    if self.check("fmi2Reset", abi::reset::<M>(self.c(i))) == OK {
                        if let Some(inst) = self.inst(i) {
                            inst.time = 0.0;
                        }
                    }
                }
                SetDebugLogging {
                    i,
                    on,
                    cats,
                    null_array,
                } => {
                    let cats: Vec<Str> = cats.into_iter().take(MAX_LEN).collect();
                    let names = [
                        "logEvents",
                        "logStatusWarning",
                        "logStatusDiscard",
                        "logStatusError",
                        "logStatusFatal",
                        "logAll",
                    ];
                    let owned: Vec<Option<CString>> = cats
                        .iter()
                        .enumerate()
                        .map(|(k, s)| s.make(names[k % names.len()]))
                        .collect();
                    let ptrs: Vec<fmi2String> = owned.iter().map(ptr_of).collect();
                    let p = if null_array {
                        ptr::null()
                    } else {
                        ptrs.as_ptr()
                    };
                    self.check(
                        "fmi2SetDebugLogging",
                        abi::set_debug_logging::<M>(self.c(i), on as i32, ptrs.len(), p),
                    );
                }
                SetReal { i, vars } => {
                    let (vrs, vals): (Vec<u32>, Vec<f64>) = vars
                        .iter()
                        .take(MAX_LEN)
                        .map(|&(v, r)| {
                            let (vr, start) = self.vr(v, real);
                            (vr, r.value(start))
                        })
                        .unzip();
                    self.check(
                        "fmi2SetReal",
                        abi::set_real::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    );
                }
                GetReal {
                    i,
                    vrs,
                    null_values,
                } => {
                    let vrs: Vec<u32> = vrs
                        .iter()
                        .take(MAX_LEN)
                        .map(|&v| self.vr(v, real).0)
                        .collect();
                    let mut vals = vec![0.0f64; vrs.len()];
                    let p = if null_values {
                        ptr::null_mut()
                    } else {
                        vals.as_mut_ptr()
                    };
                    let s = self.check(
                        "fmi2GetReal",
                        abi::get_real::<M>(self.c(i), vrs.as_ptr(), vrs.len(), p),
                    );
                    if s == OK || s == WARNING {
                        for (vr, v) in vrs.iter().zip(&vals) {
                            assert!(
                                v.is_finite(),
                                "fmi2GetReal returned status {s} and the non-finite value {v} for \
                                    vr {vr}"
                            );
                        }
                    }
                }
                SetInteger { i, vars } => {
                    let (vrs, vals): (Vec<u32>, Vec<i32>) = vars
                        .iter()
                        .take(MAX_LEN)
                        .map(|&(v, x)| (self.vr(v, int).0, x % 8))
                        .unzip();
                    self.check(
                        "fmi2SetInteger",
                        abi::set_integer::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    );
                }
                GetInteger { i, vrs } => {
                    let vrs: Vec<u32> = vrs
                        .iter()
                        .take(MAX_LEN)
                        .map(|&v| self.vr(v, int).0)
                        .collect();
                    let mut vals = vec![0i32; vrs.len()];
                    self.check(
                        "fmi2GetInteger",
                        abi::get_integer::<M>(
                            self.c(i),
                            vrs.as_ptr(),
                            vrs.len(),
                            vals.as_mut_ptr(),
                        ),
                    );
                }
                SetBoolean { i, vars } => {
                    let (vrs, vals): (Vec<u32>, Vec<i32>) = vars
                        .iter()
                        .take(MAX_LEN)
                        .map(|&(v, x)| (self.vr(v, boolean).0, x))
                        .unzip();
                    self.check(
                        "fmi2SetBoolean",
                        abi::set_boolean::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    );
                }
                GetBoolean { i, vrs } => {
                    let vrs: Vec<u32> = vrs
                        .iter()
                        .take(MAX_LEN)
                        .map(|&v| self.vr(v, boolean).0)
                        .collect();
                    let mut vals = vec![0i32; vrs.len()];
                    self.check(
                        "fmi2GetBoolean",
                        abi::get_boolean::<M>(
                            self.c(i),
                            vrs.as_ptr(),
                            vrs.len(),
                            vals.as_mut_ptr(),
                        ),
                    );
                }
                SetString { i, vars } => {
                    let vars: Vec<_> = vars.into_iter().take(MAX_LEN).collect();
                    let vrs: Vec<u32> = vars.iter().map(|(v, _)| self.vr(*v, string).0).collect();
                    let owned: Vec<Option<CString>> =
                        vars.iter().map(|(_, s)| s.make("text")).collect();
                    let ptrs: Vec<fmi2String> = owned.iter().map(ptr_of).collect();
                    self.check(
                        "fmi2SetString",
                        abi::set_string::<M>(self.c(i), vrs.as_ptr(), vrs.len(), ptrs.as_ptr()),
                    );
                }
                GetString { i, vrs } => {
                    let vrs: Vec<u32> = vrs
                        .iter()
                        .take(MAX_LEN)
                        .map(|&v| self.vr(v, string).0)
                        .collect();
                    let mut vals = vec![ptr::null::<c_char>(); vrs.len()];
                    let s = self.check(
                        "fmi2GetString",
                        abi::get_string::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_mut_ptr()),
                    );
                    if s == OK || s == WARNING {
                        for &p in &vals {
                            assert!(!p.is_null(), "fmi2GetString returned OK and a NULL string");
                            std::hint::black_box(CStr::from_ptr(p).to_bytes().len());
                        }
                    }
                }
                DoStep {
                    i,
                    at_current,
                    t,
                    h,
                    steps,
                } => {
                    let c = self.c(i);
                    for _ in 0..=(steps % 4) {
                        let now = self.inst(i).map_or(0.0, |x| x.time);
                        let t = if at_current { now } else { t.value(now) };
                        let hv = h.value();
                        let s = self.check("fmi2DoStep", abi::do_step::<M>(c, t, hv, 1));
                        if s != OK && s != WARNING {
                            break;
                        }
                        if let Some(inst) = self.inst(i) {
                            inst.time = t + hv;
                        }
                    }
                }
                CancelStep(i) => {
                    self.check("fmi2CancelStep", abi::cancel_step::<M>(self.c(i)));
                }
                Status {
                    i,
                    which,
                    kind,
                    null,
                } => {
                    let c = self.c(i);
                    let kind = kind % 6;
                    match which % 5 {
                        0 => {
                            let mut v = 0;
                            let p = if null { ptr::null_mut() } else { &mut v };
                            self.check("fmi2GetStatus", abi::get_status::<M>(c, kind, p));
                        }
                        1 => {
                            let mut v = 0.0;
                            let p = if null { ptr::null_mut() } else { &mut v };
                            let s = self
                                .check("fmi2GetRealStatus", abi::get_real_status::<M>(c, kind, p));
                            if (s == OK || s == WARNING) && !null {
                                assert!(v.is_finite(), "fmi2GetRealStatus returned {v}");
                                if let Some(inst) = self.inst(i) {
                                    inst.time = v;
                                }
                            }
                        }
                        2 => {
                            let mut v = 0;
                            let p = if null { ptr::null_mut() } else { &mut v };
                            self.check(
                                "fmi2GetIntegerStatus",
                                abi::get_integer_status::<M>(c, kind, p),
                            );
                        }
                        3 => {
                            let mut v = 0;
                            let p = if null { ptr::null_mut() } else { &mut v };
                            self.check(
                                "fmi2GetBooleanStatus",
                                abi::get_boolean_status::<M>(c, kind, p),
                            );
                        }
                        _ => {
                            let mut v: fmi2String = ptr::null();
                            let p = if null { ptr::null_mut() } else { &mut v };
                            let s = self.check(
                                "fmi2GetStringStatus",
                                abi::get_string_status::<M>(c, kind, p),
                            );
                            if (s == OK || s == WARNING) && !v.is_null() {
                                std::hint::black_box(CStr::from_ptr(v).to_bytes().len());
                            }
                        }
                    }
                }
                GetState { i, reuse, null_ptr } => {
                    let c = self.c(i);
                    if null_ptr {
                        self.check(
                            "fmi2GetFMUstate",
                            abi::get_fmu_state::<M>(c, ptr::null_mut()),
                        );
                        return;
                    }
                    match reuse.and_then(|s| self.slot(s)) {
                        Some(k) => {
                            let mut st = self.states[k];
                            self.check("fmi2GetFMUstate", abi::get_fmu_state::<M>(c, &mut st));
                            self.states[k] = st;
                        }
                        None if self.states.len() < MAX_STATES => {
                            let mut st: fmi2FMUstate = ptr::null_mut();
                            self.check("fmi2GetFMUstate", abi::get_fmu_state::<M>(c, &mut st));
                            if !st.is_null() {
                                self.states.push(st);
                            }
                        }
                        None => {}
                    }
                    self.states.retain(|s| !s.is_null());
                }
                SetState { i, slot } => {
                    let st = self.slot(slot).map_or(ptr::null_mut(), |k| self.states[k]);
                    self.check("fmi2SetFMUstate", abi::set_fmu_state::<M>(self.c(i), st));
                    // The time is the state's now; ask for it.
                    let mut t = 0.0;
                    if abi::get_real_status::<M>(
                        self.c(i),
                        fmi2StatusKind_fmi2LastSuccessfulTime,
                        &mut t,
                    ) == OK
                    {
                        if let Some(inst) = self.inst(i) {
                            inst.time = t;
                        }
                    }
                }
                FreeState { i, slot } => {
                    let c = self.c(i);
                    match slot.and_then(|s| self.slot(s)) {
                        Some(k) => {
                            let mut st = self.states[k];
                            self.check("fmi2FreeFMUstate", abi::free_fmu_state::<M>(c, &mut st));
                            self.states[k] = st;
                            self.states.retain(|s| !s.is_null());
                        }
                        None => {
                            let mut st: fmi2FMUstate = ptr::null_mut();
                            self.check("fmi2FreeFMUstate", abi::free_fmu_state::<M>(c, &mut st));
                        }
                    }
                }
                StateSize { i, slot } => {
                    let st = self.slot(slot).map_or(ptr::null_mut(), |k| self.states[k]);
                    let mut n = 0usize;
                    self.check(
                        "fmi2SerializedFMUstateSize",
                        abi::serialized_fmu_state_size::<M>(self.c(i), st, &mut n),
                    );
                }
                Serialize {
                    i,
                    slot,
                    size_delta,
                } => {
                    let c = self.c(i);
                    let Some(k) = self.slot(slot) else { return };
                    let st = self.states[k];
                    let mut n = 0usize;
                    if self.check(
                        "fmi2SerializedFMUstateSize",
                        abi::serialized_fmu_state_size::<M>(c, st, &mut n),
                    ) != OK
                    {
                        return;
                    }
                    let size = (n as i64 + size_delta as i64 / 32).max(0) as usize;
                    let mut buf = vec![0u8; size];
                    let s = self.check(
                        "fmi2SerializeFMUstate",
                        abi::serialize_fmu_state::<M>(c, st, buf.as_mut_ptr().cast(), size),
                    );
                    if s == OK && size == n {
                        if self.blobs.len() >= MAX_BLOBS {
                            self.blobs.remove(0);
                        }
                        self.blobs.push(buf);
                    }
                }
                Deserialize { i, blob, reuse } => {
                    let c = self.c(i);
                    let bytes: Option<Vec<u8>> = match blob {
                        Blob::Stored {
                            idx,
                            flips,
                            truncate,
                            fix,
                        } => {
                            if self.blobs.is_empty() {
                                return;
                            }
                            let mut b = self.blobs[idx as usize % self.blobs.len()].clone();
                            let n = b.len();
                            let body = n.saturating_sub(8);
                            for (pos, x) in flips.iter().take(16) {
                                if body > 0 {
                                    b[*pos as usize % body] ^= *x;
                                }
                            }
                            if let Some(t) = truncate {
                                b.truncate(t as usize % (n + 1));
                            }
                            if fix && b.len() >= 8 {
                                let body = b.len() - 8;
                                let sum = model_description::hash::fnv1a64(&b[..body]);
                                b[body..].copy_from_slice(&sum.to_le_bytes());
                            }
                            Some(b)
                        }
                        Blob::Raw(b) => Some(b),
                        Blob::Null(_) => None,
                    };
                    let (p, n) = match &bytes {
                        Some(b) => (b.as_ptr().cast::<fmi2Byte>(), b.len()),
                        None => (ptr::null(), 16),
                    };
                    match reuse.and_then(|s| self.slot(s)) {
                        Some(k) => {
                            let mut st = self.states[k];
                            self.check(
                                "fmi2DeSerializeFMUstate",
                                abi::deserialize_fmu_state::<M>(c, p, n, &mut st),
                            );
                            self.states[k] = st;
                        }
                        None if self.states.len() < MAX_STATES => {
                            let mut st: fmi2FMUstate = ptr::null_mut();
                            self.check(
                                "fmi2DeSerializeFMUstate",
                                abi::deserialize_fmu_state::<M>(c, p, n, &mut st),
                            );
                            if !st.is_null() {
                                self.states.push(st);
                            }
                        }
                        None => {}
                    }
                    self.states.retain(|s| !s.is_null());
                }
                SetTime { i, t } => {
                    let now = self.inst(i).map_or(0.0, |x| x.time);
                    let t = t.value(now.max(1e-3));
                    if self.check("fmi2SetTime", abi::set_time::<M>(self.c(i), t)) == OK {
                        if let Some(inst) = self.inst(i) {
                            inst.time = t;
                        }
                    }
                }
                SetContinuousStates { i, x, n, null } => {
                    let n = n.map_or(self.info.n_states, |n| n as usize % MAX_LEN);
                    let vals: Vec<f64> = (0..n)
                        .map(|k| x.get(k).map_or(0.0, |r| r.value(0.1)))
                        .collect();
                    let p = if null { ptr::null() } else { vals.as_ptr() };
                    self.check(
                        "fmi2SetContinuousStates",
                        abi::set_continuous_states::<M>(self.c(i), p, n),
                    );
                }
                GetMeArray { i, which, n, null } => {
                    let c = self.c(i);
                    let nx = match which % 2 {
                        0 => self.info.n_states,
                        _ => self.info.n_event_indicators,
                    };
                    let n = n.map_or(nx, |n| n as usize % MAX_LEN);
                    let mut buf = vec![0.0f64; n];
                    let p = if null {
                        ptr::null_mut()
                    } else {
                        buf.as_mut_ptr()
                    };
                    match which % 4 {
                        0 => self.check("fmi2GetDerivatives", abi::get_derivatives::<M>(c, p, n)),
                        1 => self.check(
                            "fmi2GetEventIndicators",
                            abi::get_event_indicators::<M>(c, p, n),
                        ),
                        2 => self.check(
                            "fmi2GetContinuousStates",
                            abi::get_continuous_states::<M>(c, p, n),
                        ),
                        _ => self.check(
                            "fmi2GetNominalsOfContinuousStates",
                            abi::get_nominals_of_continuous_states::<M>(c, p, n),
                        ),
                    };
                }
                EnterEventMode(i) => {
                    self.check("fmi2EnterEventMode", abi::enter_event_mode::<M>(self.c(i)));
                }
                NewDiscreteStates { i, null } => {
                    let mut e: fmi2EventInfo = std::mem::zeroed();
                    let p = if null { ptr::null_mut() } else { &mut e };
                    self.check(
                        "fmi2NewDiscreteStates",
                        abi::new_discrete_states::<M>(self.c(i), p),
                    );
                }
                EnterContinuousTimeMode(i) => {
                    self.check(
                        "fmi2EnterContinuousTimeMode",
                        abi::enter_continuous_time_mode::<M>(self.c(i)),
                    );
                }
                CompletedIntegratorStep { i, null } => {
                    let (mut a, mut b) = (0, 0);
                    let (pa, pb) = if null {
                        (ptr::null_mut(), ptr::null_mut())
                    } else {
                        (&mut a as *mut i32, &mut b as *mut i32)
                    };
                    self.check(
                        "fmi2CompletedIntegratorStep",
                        abi::completed_integrator_step::<M>(self.c(i), 1, pa, pb),
                    );
                }
                DirectionalDerivative { i, unknown, known } => {
                    let u: Vec<u32> = unknown
                        .iter()
                        .take(MAX_LEN)
                        .map(|&v| self.vr(v, real).0)
                        .collect();
                    let (k, dk): (Vec<u32>, Vec<f64>) = known
                        .iter()
                        .take(MAX_LEN)
                        .map(|&(v, r)| {
                            let (vr, s) = self.vr(v, real);
                            (vr, r.value(s))
                        })
                        .unzip();
                    let mut du = vec![0.0; u.len()];
                    self.check(
                        "fmi2GetDirectionalDerivative",
                        abi::get_directional_derivative::<M>(
                            self.c(i),
                            u.as_ptr(),
                            u.len(),
                            k.as_ptr(),
                            k.len(),
                            dk.as_ptr(),
                            du.as_mut_ptr(),
                        ),
                    );
                }
                InputDerivatives { i, vars, get } => {
                    let vars: Vec<_> = vars.into_iter().take(MAX_LEN).collect();
                    let vrs: Vec<u32> = vars.iter().map(|&(v, _, _)| self.vr(v, real).0).collect();
                    let order: Vec<i32> = vars.iter().map(|&(_, o, _)| o % 4).collect();
                    let mut vals: Vec<f64> = vars.iter().map(|&(_, _, r)| r.value(1.0)).collect();
                    let c = self.c(i);
                    if get {
                        self.check(
                            "fmi2GetRealOutputDerivatives",
                            abi::get_real_output_derivatives::<M>(
                                c,
                                vrs.as_ptr(),
                                vrs.len(),
                                order.as_ptr(),
                                vals.as_mut_ptr(),
                            ),
                        );
                    } else {
                        self.check(
                            "fmi2SetRealInputDerivatives",
                            abi::set_real_input_derivatives::<M>(
                                c,
                                vrs.as_ptr(),
                                vrs.len(),
                                order.as_ptr(),
                                vals.as_ptr(),
                            ),
                        );
                    }
                }
                Platform => {
                    std::hint::black_box(CStr::from_ptr(abi::get_types_platform::<M>()));
                    std::hint::black_box(CStr::from_ptr(abi::get_version::<M>()));
                }
            }
        }
    }

    /// Free every state (through a fresh instance, whatever the others' states) and
    /// every instance, so LeakSanitizer sees only the FMU's own leaks.
    unsafe fn cleanup(&mut self) {
        unsafe {
            if !self.states.is_empty() {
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
                for mut st in self.states.drain(..) {
                    let s = abi::free_fmu_state::<M>(c, &mut st);
                    assert_eq!(s, OK, "fmi2FreeFMUstate of a live state failed");
                    assert!(
                        st.is_null(),
                        "fmi2FreeFMUstate did not set *FMUstate to NULL"
                    );
                }
                abi::free_instance::<M>(c);
            }
            for inst in self.insts.drain(..) {
                abi::free_instance::<M>(inst.c);
            }
        }
    }
}
