//! Instantiation, free, setup, initialisation, termination, reset, debug logging.

use super::*;

impl<M: Model> Harness<M> {
    pub(super) unsafe fn instantiate(&mut self, a: InstantiateArgs) {
        if self.insts.0.len() >= MAX_INSTANCES {
            return;
        }
        let name = a.name.make("fuzz");
        let resource = a.resource.make("file:///tmp/fmu%20resources");
        let guid = guid_arg(a.guid, &self.guid, &self.other_guid);
        let fmu_type = match a.fmu_type {
            FmuType::Cs => fmi2Type_fmi2CoSimulation,
            FmuType::Me => fmi2Type_fmi2ModelExchange,
            FmuType::Raw(k) => k,
        };
        let callbacks = fmi2CallbackFunctions {
            logger: if a.no_logger {
                None
            } else {
                Some(logger::callback_logger_handler)
            },
            allocateMemory: a
                .alloc
                .then_some(alloc_cb as unsafe extern "C" fn(usize, usize) -> *mut c_void),
            freeMemory: a
                .alloc
                .then_some(free_cb as unsafe extern "C" fn(*mut c_void)),
            stepFinished: None,
            componentEnvironment: if a.env {
                (&raw const ENV) as *mut c_void
            } else {
                ptr::null_mut()
            },
        };
        let cb: *const fmi2CallbackFunctions = if a.no_callbacks {
            ptr::null()
        } else {
            &callbacks
        };
        // SAFETY: NUL-terminated strings or NULL, callbacks alive during the call.
        let c = unsafe {
            abi::instantiate::<M>(
                ptr_of(&name),
                fmu_type,
                ptr_of(&guid),
                ptr_of(&resource),
                cb,
                a.visible as i32,
                a.logging_on as i32,
            )
        };
        drop((name, resource, guid, callbacks));
        if !c.is_null() {
            self.insts.0.push(Inst { c, time: 0.0 });
        }
    }

    pub(super) unsafe fn free(&mut self, i: u8) {
        let c = self.insts.remove(i);
        // SAFETY: a live instance (now forgotten by the harness) or NULL.
        unsafe { abi::free_instance::<M>(c) };
    }

    /// setupExperiment (start time `start`, 0 if `None`) + enter/exit initialisation.
    pub(super) unsafe fn boot(&mut self, i: u8, start: Option<Real>) {
        let c = self.c(i);
        let t0 = start.map_or(0.0, |r| r.value(0.0));
        // SAFETY: `c` is a live instance or NULL.
        unsafe {
            let s = abi::setup_experiment::<M>(c, 0, 0.0, t0, 0, 0.0);
            if self.check("fmi2SetupExperiment", s) == OK {
                self.set_time_of(i, t0);
            }
            let s = abi::enter_initialization_mode::<M>(c);
            self.check("fmi2EnterInitializationMode", s);
            let s = abi::exit_initialization_mode::<M>(c);
            self.check("fmi2ExitInitializationMode", s);
        }
    }

    pub(super) unsafe fn setup_experiment(&mut self, a: SetupArgs) {
        let t0 = a.start.value(0.0);
        // SAFETY: a live instance or NULL.
        let s = unsafe {
            abi::setup_experiment::<M>(
                self.c(a.i),
                a.tol_defined as i32,
                a.tol.value(1e-6),
                t0,
                a.stop_defined as i32,
                a.stop.value(10.0),
            )
        };
        if self.check("fmi2SetupExperiment", s) == OK {
            self.set_time_of(a.i, t0);
        }
    }

    pub(super) unsafe fn reset(&mut self, i: u8) {
        // SAFETY: a live instance or NULL.
        let s = unsafe { abi::reset::<M>(self.c(i)) };
        if self.check("fmi2Reset", s) == OK {
            self.set_time_of(i, 0.0);
        }
    }

    pub(super) unsafe fn set_debug_logging(&mut self, i: u8, on: bool, cats: &[Str], null: bool) {
        let owned = categories(cats);
        let ptrs: Vec<fmi2String> = owned.iter().map(ptr_of).collect();
        let p = if null { ptr::null() } else { ptrs.as_ptr() };
        // SAFETY: `ptrs.len()` strings (NUL-terminated or NULL) or a NULL array.
        let s = unsafe { abi::set_debug_logging::<M>(self.c(i), on as i32, ptrs.len(), p) };
        self.check("fmi2SetDebugLogging", s);
    }
}

/// The GUID (FMI 3.0: instantiation token) argument, `right` being the model's and
/// `other` that of a model with the same variables under another name.
pub(crate) fn guid_arg(guid: Guid, right: &CString, other: &CString) -> Option<CString> {
    match guid {
        Guid::Right => Some(right.clone()),
        Guid::OtherModel => Some(other.clone()),
        Guid::Wrong => Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap()),
        Guid::Null => None,
        Guid::Mangled(k) => {
            let mut mangled = right.as_bytes().to_vec();
            let n = mangled.len();
            mangled[k as usize % n] ^= 0x20;
            mangled.retain(|&b| b != 0);
            Some(CString::new(mangled).unwrap())
        }
    }
}

/// The log categories of a setDebugLogging call (FMI 2.0 and 3.0 have the same ones):
/// the `k`-th a real category name or another string, at most `MAX_LEN`.
pub(crate) fn categories(cats: &[Str]) -> Vec<Option<CString>> {
    let names = [
        "logEvents",
        "logStatusWarning",
        "logStatusDiscard",
        "logStatusError",
        "logStatusFatal",
        "logAll",
    ];
    cats.iter()
        .take(MAX_LEN)
        .enumerate()
        .map(|(k, s)| s.make(names[k % names.len()]))
        .collect()
}
