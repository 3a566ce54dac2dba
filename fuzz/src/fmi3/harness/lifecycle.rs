//! Instantiation (Co-Simulation, Model Exchange, Scheduled Execution), initialisation,
//! reset, debug logging.

use super::*;
use crate::Guid;
use crate::harness::{categories, guid_arg};
use std::ffi::c_char;

/// The arguments every `fmi3Instantiate*` takes.
struct Common {
    name: *const c_char,
    token: *const c_char,
    resource: *const c_char,
    visible: bool,
    logging_on: bool,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
}

/// Callbacks the FMU must never call (it provides neither intermediate updates nor
/// Scheduled Execution); harmless if it did.
unsafe extern "C" fn intermediate_update(
    _: fmi3InstanceEnvironment,
    _: f64,
    _: bool,
    _: bool,
    _: bool,
    _: bool,
    _: *mut bool,
    _: *mut f64,
) {
}
unsafe extern "C" fn clock_update(_: fmi3InstanceEnvironment) {}
unsafe extern "C" fn preemption() {}

impl<M: Model> Harness<M> {
    pub(super) unsafe fn instantiate(&mut self, a: InstantiateArgs) {
        if self.insts.0.len() >= MAX_INSTANCES {
            return;
        }
        let name = a.name.make("fuzz");
        let token = guid_arg(a.token, &self.token, &self.other_token);
        let resource = a.resource.make("/tmp/fmu resources/");
        let common = Common {
            name: ptr_of(&name),
            token: ptr_of(&token),
            resource: ptr_of(&resource),
            visible: a.visible,
            logging_on: a.logging_on,
            env: if a.env {
                (&raw const ENV).cast_mut().cast()
            } else {
                ptr::null_mut()
            },
            log: (!a.no_logger).then_some(log_message as _),
        };
        // SAFETY: NUL-terminated strings or NULL, alive during the call.
        let (f, c, must_fail) = unsafe {
            match &a.kind {
                InstanceKind::Cs(cs) => self.instantiate_cs(&common, cs),
                InstanceKind::Me => self.instantiate_me(&common),
                InstanceKind::Scheduled(callbacks) => self.instantiate_se(&common, *callbacks),
            }
        };
        drop((name, token, resource));
        if self.trace {
            eprintln!("trace: {f} -> {c:?}");
        }
        // The token must match exactly (a mangled one differs in one byte).
        if must_fail || !matches!(a.token, Guid::Right) {
            assert!(c.is_null(), "{f} returned an instance: {a:?}");
        }
        if !c.is_null() {
            self.insts.0.push(Inst { c, time: 0.0 });
        }
    }

    /// `fmi3InstantiateCoSimulation`; it must fail if the importer asks for Event Mode
    /// or intermediate variables, which this FMU does not provide.
    unsafe fn instantiate_cs(&self, a: &Common, cs: &CsArgs) -> (&'static str, fmi3Instance, bool) {
        let owned = match &cs.required {
            Some((vrs, false, _)) => self.vrs(vrs, any),
            _ => Vec::new(),
        };
        let (p, n) = match &cs.required {
            None => (ptr::null(), 0),
            Some((_, true, n)) => (ptr::null(), *n as usize % MAX_LEN),
            Some((_, false, _)) => (owned.as_ptr(), owned.len()),
        };
        let update = cs.intermediate_update.then_some(intermediate_update as _);
        // SAFETY: the caller's strings, `n` value references at `p` (or NULL).
        let c = unsafe {
            abi::instantiate_co_simulation::<M>(
                a.name,
                a.token,
                a.resource,
                a.visible,
                a.logging_on,
                cs.event_mode_used,
                cs.early_return_allowed,
                p,
                n,
                a.env,
                a.log,
                update,
            )
        };
        let must_fail = cs.event_mode_used || n > 0;
        ("fmi3InstantiateCoSimulation", c, must_fail)
    }

    unsafe fn instantiate_me(&self, a: &Common) -> (&'static str, fmi3Instance, bool) {
        // SAFETY: the caller's strings.
        let c = unsafe {
            abi::instantiate_model_exchange::<M>(
                a.name,
                a.token,
                a.resource,
                a.visible,
                a.logging_on,
                a.env,
                a.log,
            )
        };
        let must_fail = !self.info.model_exchange;
        ("fmi3InstantiateModelExchange", c, must_fail)
    }

    /// `fmi3InstantiateScheduledExecution`: not provided, it must fail.
    unsafe fn instantiate_se(
        &self,
        a: &Common,
        callbacks: bool,
    ) -> (&'static str, fmi3Instance, bool) {
        let (clock, lock) = match callbacks {
            true => (Some(clock_update as _), Some(preemption as _)),
            false => (None, None),
        };
        // SAFETY: the caller's strings.
        let c = unsafe {
            abi::instantiate_scheduled_execution::<M>(
                a.name,
                a.token,
                a.resource,
                a.visible,
                a.logging_on,
                a.env,
                a.log,
                clock,
                lock,
                lock,
            )
        };
        ("fmi3InstantiateScheduledExecution", c, true)
    }

    /// enterInitializationMode (start time `start`, 0 if `None`) + exitInitializationMode.
    pub(super) unsafe fn boot(&mut self, i: u8, start: Option<Real>) {
        let c = self.c(i);
        let t0 = start.map_or(0.0, |r| r.value(0.0));
        // SAFETY: `c` is a live instance or NULL.
        unsafe {
            let s = abi::enter_initialization_mode::<M>(c, false, 0.0, t0, false, 0.0);
            if self.check("fmi3EnterInitializationMode", s) == OK {
                self.insts.set_time(i, t0);
            }
            let s = abi::exit_initialization_mode::<M>(c);
            self.check("fmi3ExitInitializationMode", s);
        }
    }

    /// fmi3EnterInitializationMode with a random experiment.
    pub(super) unsafe fn enter_initialization_mode(&mut self, a: SetupArgs) {
        let t0 = a.start.value(0.0);
        // SAFETY: a live instance or NULL.
        let s = unsafe {
            abi::enter_initialization_mode::<M>(
                self.c(a.i),
                a.tol_defined,
                a.tol.value(1e-6),
                t0,
                a.stop_defined,
                a.stop.value(10.0),
            )
        };
        if self.check("fmi3EnterInitializationMode", s) == OK {
            self.insts.set_time(a.i, t0);
        }
    }

    pub(super) unsafe fn reset(&mut self, i: u8) {
        // SAFETY: a live instance or NULL.
        let s = unsafe { abi::reset::<M>(self.c(i)) };
        if self.check("fmi3Reset", s) == OK {
            self.insts.set_time(i, 0.0);
        }
    }

    pub(super) unsafe fn set_debug_logging(&mut self, i: u8, on: bool, cats: &[Str], null: bool) {
        let owned = categories(cats);
        let ptrs: Vec<fmi3String> = owned.iter().map(ptr_of).collect();
        let p = if null { ptr::null() } else { ptrs.as_ptr() };
        // SAFETY: `ptrs.len()` strings (NUL-terminated or NULL) or a NULL array.
        let s = unsafe { abi::set_debug_logging::<M>(self.c(i), on, ptrs.len(), p) };
        self.check("fmi3SetDebugLogging", s);
    }
}
