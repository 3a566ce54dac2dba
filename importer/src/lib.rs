//! A safe *importer* of FMI 2.0 Co-Simulation shared objects: load a shared object,
//! instantiate with a resources URI and a logger that keeps each instance's lines, and
//! make every call a master makes (experiment set-up, the initialisation mode, get and set
//! of every type, steps, reset, FMU states).
//!
//! It is the one place where a master of this workspace touches the C ABI, so that the
//! `unsafe` of importing stays in this crate (as that of exporting stays in
//! `fmi2-export`): the co-simulation engine (`cosim`), the benchmarks and the cross-test
//! master are built on it. A function that the shared object does not export is a
//! [`CallError`] naming it, never a panic.

pub mod fmi3;
mod log;

pub use fmi_sys;

pub use log::{LogLine, LogSink, status_name};

use fmi_sys::fmi2::{self as f, Fmi2Binding, fmi2Component, fmi2FMUstate, fmi2Status};
use std::ffi::{CStr, CString, c_char};
use std::path::Path;
use std::ptr;
use std::sync::Arc;

/// A failed FMI call: a non-OK status, or a function the shared object lacks.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CallError {
    /// The function returned a status other than `fmi2OK`.
    #[error("{function} returned status {}", status_name(*status as i32))]
    Status {
        /// The function.
        function: &'static str,
        /// The status it returned.
        status: fmi2Status,
    },
    /// The shared object does not export the function.
    #[error("the FMU does not export {function}")]
    Missing {
        /// The function.
        function: &'static str,
    },
    /// An argument cannot be passed to C (a string with a NUL byte).
    #[error("{function}: {reason}")]
    Argument {
        /// The function.
        function: &'static str,
        /// What is wrong.
        reason: String,
    },
}

impl CallError {
    /// The FMI function that failed.
    pub fn function(&self) -> &'static str {
        match self {
            Self::Status { function, .. }
            | Self::Missing { function }
            | Self::Argument { function, .. } => function,
        }
    }

    /// The status it returned (`fmi2Error` for a missing function or a bad argument).
    pub fn status(&self) -> fmi2Status {
        match self {
            Self::Status { status, .. } => *status,
            _ => f::fmi2Status_fmi2Error,
        }
    }
}

pub(crate) fn check(function: &'static str, status: fmi2Status) -> Result<(), CallError> {
    if status == f::fmi2Status_fmi2OK {
        Ok(())
    } else {
        Err(CallError::Status { function, status })
    }
}

/// The functions every FMI 2.0 Co-Simulation FMU exports (FMI 2.0, 2.1 and 4.2).
const REQUIRED: [&str; 22] = [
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
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetBooleanStatus",
];

/// Checks that `$b.$name` was found, else returns [`CallError::Missing`].
macro_rules! require {
    ($b:expr, $name:ident) => {
        if $b.$name.is_err() {
            return Err(CallError::Missing {
                function: stringify!($name),
            });
        }
    };
}

/// A loaded FMU shared object; cheap to clone (its instances share it).
#[derive(Clone)]
pub struct Library {
    binding: Arc<Fmi2Binding>,
}

/// How to instantiate (the arguments of `fmi2Instantiate` besides the callbacks).
#[derive(Clone, Debug)]
pub struct Instantiation<'a> {
    /// `instanceName`.
    pub name: &'a str,
    /// `fmuGUID`, from the model description.
    pub guid: &'a str,
    /// `fmuResourceLocation`: a `file://` URI of the FMU's `resources` folder.
    pub resources_uri: &'a str,
    /// `loggingOn`.
    pub logging_on: bool,
    /// Where its log lines go (several instances may share one sink, which keeps the
    /// order of their lines); `None`: a sink of its own.
    pub sink: Option<Arc<LogSink>>,
}

impl Library {
    /// Loads the shared object at `path`; an error names a required FMI function it lacks.
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading runs the library's initialisers, as in every FMI importer; the
        // caller chooses the FMU.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        // SAFETY: the symbols are looked up by their FMI names and typed by bindgen.
        let binding = unsafe { Fmi2Binding::from_library(lib) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let lib = Self {
            binding: Arc::new(binding),
        };
        let missing: Vec<&str> = REQUIRED
            .into_iter()
            .filter(|name| !lib.exports(name))
            .collect();
        if missing.is_empty() {
            Ok(lib)
        } else {
            Err(format!(
                "{}: not an FMI 2.0 Co-Simulation library, it does not export {}",
                path.display(),
                missing.join(", ")
            ))
        }
    }

    /// Whether the library exports the FMI function `name`.
    pub fn exports(&self, name: &str) -> bool {
        let b = &*self.binding;
        match name {
            "fmi2GetTypesPlatform" => b.fmi2GetTypesPlatform.is_ok(),
            "fmi2GetVersion" => b.fmi2GetVersion.is_ok(),
            "fmi2SetDebugLogging" => b.fmi2SetDebugLogging.is_ok(),
            "fmi2Instantiate" => b.fmi2Instantiate.is_ok(),
            "fmi2FreeInstance" => b.fmi2FreeInstance.is_ok(),
            "fmi2SetupExperiment" => b.fmi2SetupExperiment.is_ok(),
            "fmi2EnterInitializationMode" => b.fmi2EnterInitializationMode.is_ok(),
            "fmi2ExitInitializationMode" => b.fmi2ExitInitializationMode.is_ok(),
            "fmi2Terminate" => b.fmi2Terminate.is_ok(),
            "fmi2Reset" => b.fmi2Reset.is_ok(),
            "fmi2GetReal" => b.fmi2GetReal.is_ok(),
            "fmi2GetInteger" => b.fmi2GetInteger.is_ok(),
            "fmi2GetBoolean" => b.fmi2GetBoolean.is_ok(),
            "fmi2GetString" => b.fmi2GetString.is_ok(),
            "fmi2SetReal" => b.fmi2SetReal.is_ok(),
            "fmi2SetInteger" => b.fmi2SetInteger.is_ok(),
            "fmi2SetBoolean" => b.fmi2SetBoolean.is_ok(),
            "fmi2SetString" => b.fmi2SetString.is_ok(),
            "fmi2DoStep" => b.fmi2DoStep.is_ok(),
            "fmi2CancelStep" => b.fmi2CancelStep.is_ok(),
            "fmi2GetStatus" => b.fmi2GetStatus.is_ok(),
            "fmi2GetBooleanStatus" => b.fmi2GetBooleanStatus.is_ok(),
            "fmi2GetFMUstate" => b.fmi2GetFMUstate.is_ok(),
            "fmi2SetFMUstate" => b.fmi2SetFMUstate.is_ok(),
            "fmi2FreeFMUstate" => b.fmi2FreeFMUstate.is_ok(),
            _ => false,
        }
    }

    /// A Co-Simulation instance named `name` for the FMU with this GUID, logging off,
    /// with a resources URI that names no folder (for FMUs that read no resources).
    pub fn instantiate(&self, name: &str, guid: &str) -> Result<Slave, String> {
        self.instantiate_with(&Instantiation {
            name,
            guid,
            resources_uri: "file:///nonexistent/resources",
            logging_on: false,
            sink: None,
        })
    }

    /// A Co-Simulation instance; its log lines are kept in the instance
    /// ([`Slave::take_log`]). An error carries the lines the FMU logged before failing.
    pub fn instantiate_with(&self, how: &Instantiation) -> Result<Slave, String> {
        let c_string = |s: &str| CString::new(s).map_err(|e| format!("fmi2Instantiate: {e}"));
        let (name_c, guid_c, uri_c) = (
            c_string(how.name)?,
            c_string(how.guid)?,
            c_string(how.resources_uri)?,
        );
        let sink = how.sink.clone().unwrap_or_default();
        let callbacks = f::fmi2CallbackFunctions {
            logger: Some(log::importer_logger_of_fmi2_export),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: Arc::as_ptr(&sink) as *mut std::ffi::c_void,
        };
        // SAFETY: valid NUL-terminated strings and callbacks that live as long as the
        // instance (the logger's environment is `sink`, moved into the Slave).
        let c = unsafe {
            self.binding.fmi2Instantiate(
                name_c.as_ptr(),
                f::fmi2Type_fmi2CoSimulation,
                guid_c.as_ptr(),
                uri_c.as_ptr(),
                &callbacks,
                0,
                i32::from(how.logging_on),
            )
        };
        if c.is_null() {
            let lines: Vec<String> = sink.take().into_iter().map(|l| l.message).collect();
            Err(format!(
                "fmi2Instantiate({}) returned NULL{}",
                how.name,
                if lines.is_empty() {
                    String::new()
                } else {
                    format!(": {}", lines.join("; "))
                }
            ))
        } else {
            Ok(Slave {
                lib: self.clone(),
                c,
                sink,
                states: Vec::new(),
            })
        }
    }
}

/// The importer's `allocateMemory` (the C library's calloc).
extern "C" fn calloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: calloc with any arguments is defined (NULL on failure).
    unsafe { libc_calloc(n, size) }
}

/// The importer's `freeMemory` (the C library's free).
extern "C" fn free(p: *mut std::ffi::c_void) {
    // SAFETY: the FMU frees only what `calloc` gave it (FMI 2.0, 2.1.5).
    unsafe { libc_free(p) }
}

unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut std::ffi::c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut std::ffi::c_void);
}

/// An FMU state taken by [`Slave::get_state`]: an index into the instance's own list, so
/// that no pointer of the FMU's leaves this crate. Freed with [`Slave::free_state`] or
/// with the instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateId(usize);

/// A Co-Simulation instance; freed on drop (its FMU states first).
pub struct Slave {
    lib: Library,
    c: fmi2Component,
    sink: Arc<LogSink>,
    states: Vec<fmi2FMUstate>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls are not
// concurrent (FMI 2.0, 2.1.3: "the same instance ... not in parallel"), which `&mut self`
// ensures; the sink is a Mutex.
unsafe impl Send for Slave {}

impl Slave {
    /// The lines logged into this instance's sink since they were last taken (with a
    /// shared sink, the lines of every instance that shares it).
    pub fn take_log(&self) -> Vec<LogLine> {
        self.sink.take()
    }

    /// The sink its log lines go to.
    pub fn sink(&self) -> &Arc<LogSink> {
        &self.sink
    }

    /// `fmi2SetupExperiment(tolerance, start, stop)`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        // SAFETY: `self.c` is a live instance of this library.
        check("fmi2SetupExperiment", unsafe {
            self.lib.binding.fmi2SetupExperiment(
                self.c,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `self.c` is live.
        check("fmi2EnterInitializationMode", unsafe {
            self.lib.binding.fmi2EnterInitializationMode(self.c)
        })
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `self.c` is live.
        check("fmi2ExitInitializationMode", unsafe {
            self.lib.binding.fmi2ExitInitializationMode(self.c)
        })
    }

    /// setupExperiment(tolerance, 0, no stop time), the given Real start values, then
    /// enter and exit initialisation mode.
    pub fn initialize(
        &mut self,
        tolerance: Option<f64>,
        start: &[(u32, f64)],
    ) -> Result<(), CallError> {
        self.setup_experiment(tolerance, 0.0, None)?;
        for &(vr, v) in start {
            self.set_real(&[vr], &[v])?;
        }
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2SetReal", unsafe {
            self.lib
                .binding
                .fmi2SetReal(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// fmi2GetReal into `values`.
    pub fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2GetReal", unsafe {
            self.lib
                .binding
                .fmi2GetReal(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// fmi2SetInteger (also for Enumerations).
    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2SetInteger", unsafe {
            self.lib
                .binding
                .fmi2SetInteger(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// fmi2GetInteger into `values`.
    pub fn get_integer(&mut self, vr: &[u32], values: &mut [i32]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2GetInteger", unsafe {
            self.lib
                .binding
                .fmi2GetInteger(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vr: &[u32], values: &[bool]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        let ints: Vec<f::fmi2Boolean> = values.iter().map(|&b| i32::from(b)).collect();
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2SetBoolean", unsafe {
            self.lib
                .binding
                .fmi2SetBoolean(self.c, vr.as_ptr(), vr.len(), ints.as_ptr())
        })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vr: &[u32]) -> Result<Vec<bool>, CallError> {
        let mut ints = vec![0; vr.len()];
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2GetBoolean", unsafe {
            self.lib
                .binding
                .fmi2GetBoolean(self.c, vr.as_ptr(), vr.len(), ints.as_mut_ptr())
        })?;
        Ok(ints.into_iter().map(|b| b != 0).collect())
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vr: &[u32], values: &[&str]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        let owned = values
            .iter()
            .map(|s| CString::new(*s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| CallError::Argument {
                function: "fmi2SetString",
                reason: e.to_string(),
            })?;
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: both arrays have `vr.len()` elements; the strings outlive the call.
        check("fmi2SetString", unsafe {
            self.lib
                .binding
                .fmi2SetString(self.c, vr.as_ptr(), vr.len(), ptrs.as_ptr())
        })
    }

    /// fmi2GetString (copied out before the next call, as FMI 2.0 requires).
    pub fn get_string(&mut self, vr: &[u32]) -> Result<Vec<String>, CallError> {
        let mut ptrs: Vec<*const c_char> = vec![ptr::null(); vr.len()];
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi2GetString", unsafe {
            self.lib
                .binding
                .fmi2GetString(self.c, vr.as_ptr(), vr.len(), ptrs.as_mut_ptr())
        })?;
        Ok(ptrs
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: the FMU returns NUL-terminated strings valid until its next call.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect())
    }

    /// fmi2DoStep(t, h), with `noSetFMUStatePriorToCurrentPoint` true.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        // SAFETY: `self.c` is a live instance.
        check("fmi2DoStep", unsafe {
            self.lib.binding.fmi2DoStep(self.c, t, h, 1)
        })
    }

    /// fmi2Reset.
    pub fn reset(&mut self) -> Result<(), CallError> {
        // SAFETY: `self.c` is live.
        check("fmi2Reset", unsafe { self.lib.binding.fmi2Reset(self.c) })
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), CallError> {
        // SAFETY: `self.c` is live.
        check("fmi2Terminate", unsafe {
            self.lib.binding.fmi2Terminate(self.c)
        })
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): whether the FMU wants the simulation ended.
    pub fn terminated(&mut self) -> Result<bool, CallError> {
        let mut value = 0;
        // SAFETY: `self.c` is live; one fmi2Boolean is written.
        check("fmi2GetBooleanStatus", unsafe {
            self.lib.binding.fmi2GetBooleanStatus(
                self.c,
                f::fmi2StatusKind_fmi2Terminated,
                &mut value,
            )
        })?;
        Ok(value != 0)
    }

    /// `fmi2GetDirectionalDerivative` (FMI 2.0 section 2.1.9): `dv_unknown[i]` = Σ_j
    /// ∂`unknowns[i]`/∂`knowns[j]` · `dv_known[j]`, for Real value references
    /// (`dv_known.len()` = `knowns.len()`, `dv_unknown.len()` = `unknowns.len()`).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), CallError> {
        require!(self.lib.binding, fmi2GetDirectionalDerivative);
        assert_eq!(knowns.len(), dv_known.len());
        assert_eq!(unknowns.len(), dv_unknown.len());
        // SAFETY: `self.c` is live; every array has the length passed with it.
        check("fmi2GetDirectionalDerivative", unsafe {
            self.lib.binding.fmi2GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        })
    }

    /// fmi2GetFMUstate: a new state of the instance.
    pub fn get_state(&mut self) -> Result<StateId, CallError> {
        require!(self.lib.binding, fmi2GetFMUstate);
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: `self.c` is live; a NULL state asks the FMU for a new one.
        check("fmi2GetFMUstate", unsafe {
            self.lib.binding.fmi2GetFMUstate(self.c, &mut state)
        })?;
        self.states.push(state);
        Ok(StateId(self.states.len() - 1))
    }

    /// fmi2SetFMUstate of a state this instance took.
    pub fn set_state(&mut self, id: StateId) -> Result<(), CallError> {
        require!(self.lib.binding, fmi2SetFMUstate);
        let state = self.state(id, "fmi2SetFMUstate")?;
        // SAFETY: `state` was returned by this instance's fmi2GetFMUstate and not freed.
        check("fmi2SetFMUstate", unsafe {
            self.lib.binding.fmi2SetFMUstate(self.c, state)
        })
    }

    /// fmi2FreeFMUstate of a state this instance took.
    pub fn free_state(&mut self, id: StateId) -> Result<(), CallError> {
        require!(self.lib.binding, fmi2FreeFMUstate);
        let mut state = self.state(id, "fmi2FreeFMUstate")?;
        self.states[id.0] = ptr::null_mut();
        // SAFETY: as in `set_state`; it is forgotten here, so freed once.
        check("fmi2FreeFMUstate", unsafe {
            self.lib.binding.fmi2FreeFMUstate(self.c, &mut state)
        })
    }

    fn state(&self, id: StateId, function: &'static str) -> Result<fmi2FMUstate, CallError> {
        match self.states.get(id.0) {
            Some(&s) if !s.is_null() => Ok(s),
            _ => Err(CallError::Argument {
                function,
                reason: format!("no FMU state {} of this instance", id.0),
            }),
        }
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        if self.lib.binding.fmi2FreeFMUstate.is_ok() {
            for state in &mut self.states {
                if !state.is_null() {
                    // SAFETY: a live state of this instance, freed once.
                    unsafe { self.lib.binding.fmi2FreeFMUstate(self.c, state) };
                }
            }
        }
        // SAFETY: `self.c` is live and freed exactly once; the sink outlives the call.
        unsafe { self.lib.binding.fmi2FreeInstance(self.c) }
    }
}
