//! FMI 3.0 Co-Simulation through the `fmi3*` functions: load, instantiate (without Event
//! Mode, early return or intermediate update), initialise, get and set Float64, step,
//! directional and adjoint derivatives, free; each instance's log lines kept (FMI 3.0's logger is not variadic: no C needed).
//! What the memcheck driver (`tools/fmu-exercise`) and native FMI 3.0 masters need.

use std::ffi::{CStr, CString, c_char, c_void};
use std::path::Path;
use std::ptr;
use std::sync::{Arc, Mutex};

use fmi_sys::fmi3::{Fmi3Binding, fmi3Float64, fmi3Instance, fmi3Status, fmi3ValueReference};

use crate::{CallError, LogLine};

/// The C signature shared by `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative`.
type PartialDerivative = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;

/// The outcome of an FMI 3.0 call (its status numbers are FMI 2.0's).
fn check(function: &'static str, status: fmi3Status) -> Result<(), CallError> {
    crate::check(function, status)
}

/// A loaded shared object's FMI 3.0 interface; cheap to clone.
#[derive(Clone)]
pub struct Library3 {
    binding: Arc<Fmi3Binding>,
}

impl Library3 {
    /// Loads the shared object at `path`; an error names a function it lacks.
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading runs the library's initialisers, as in every FMI importer.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        // SAFETY: the symbols are looked up by their FMI names and typed by bindgen.
        let binding = unsafe { Fmi3Binding::from_library(lib) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let b = &binding;
        let required = [
            (
                "fmi3InstantiateCoSimulation",
                b.fmi3InstantiateCoSimulation.is_ok(),
            ),
            ("fmi3FreeInstance", b.fmi3FreeInstance.is_ok()),
            (
                "fmi3EnterInitializationMode",
                b.fmi3EnterInitializationMode.is_ok(),
            ),
            (
                "fmi3ExitInitializationMode",
                b.fmi3ExitInitializationMode.is_ok(),
            ),
            ("fmi3GetFloat64", b.fmi3GetFloat64.is_ok()),
            ("fmi3SetFloat64", b.fmi3SetFloat64.is_ok()),
            ("fmi3DoStep", b.fmi3DoStep.is_ok()),
        ];
        let missing: Vec<&str> = (required.iter())
            .filter(|(_, found)| !found)
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "{}: not an FMI 3.0 Co-Simulation library, it does not export {}",
                path.display(),
                missing.join(", ")
            ));
        }
        Ok(Self {
            binding: Arc::new(binding),
        })
    }

    /// A Co-Simulation instance named `name` for the FMU with this instantiation token
    /// (no resources, logging off: only warnings and errors are logged).
    pub fn instantiate(&self, name: &str, token: &str) -> Result<Slave3, String> {
        let c_string =
            |s: &str| CString::new(s).map_err(|e| format!("fmi3InstantiateCoSimulation: {e}"));
        let (name_c, token_c) = (c_string(name)?, c_string(token)?);
        let sink = Arc::new(Sink3 {
            instance: name.to_owned(),
            lines: Mutex::default(),
        });
        // SAFETY: valid strings; the logger's environment is `sink`, which the Slave3
        // keeps until the instance is freed.
        let c = unsafe {
            self.binding.fmi3InstantiateCoSimulation(
                name_c.as_ptr(),
                token_c.as_ptr(),
                ptr::null(),
                false,
                false,
                false,
                false,
                ptr::null(),
                0,
                Arc::as_ptr(&sink).cast_mut().cast(),
                Some(log_message),
                None,
            )
        };
        if c.is_null() {
            let lines: Vec<String> = sink.take().into_iter().map(|l| l.message).collect();
            return Err(format!(
                "fmi3InstantiateCoSimulation({name}) returned NULL: {}",
                lines.join("; ")
            ));
        }
        Ok(Slave3 {
            lib: self.clone(),
            c,
            sink,
        })
    }
}

/// The log lines of one FMI 3.0 instance (its `instanceEnvironment`).
struct Sink3 {
    instance: String,
    lines: Mutex<Vec<LogLine>>,
}

impl Sink3 {
    fn take(&self) -> Vec<LogLine> {
        std::mem::take(&mut *self.lines.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// The `fmi3LogMessageCallback`: a line into the instance's [`Sink3`].
extern "C" fn log_message(
    environment: *mut c_void,
    status: fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        // SAFETY: the FMU passes NUL-terminated strings (or NULL).
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    };
    // SAFETY: `environment` is the Sink3 this importer passed, alive while the instance is.
    let Some(sink) = (unsafe { environment.cast::<Sink3>().as_ref() }) else {
        return;
    };
    let line = LogLine {
        instance: sink.instance.clone(),
        status: status as i32,
        category: text(category).unwrap_or_default(),
        message: text(message).unwrap_or_default(),
    };
    if let Ok(mut lines) = sink.lines.lock() {
        lines.push(line);
    }
}

/// An FMI 3.0 Co-Simulation instance; freed on drop.
pub struct Slave3 {
    lib: Library3,
    c: fmi3Instance,
    sink: Arc<Sink3>,
}

// SAFETY: as for the FMI 2.0 `Slave`: calls on one instance are never concurrent
// (`&mut self`); the sink is a Mutex.
unsafe impl Send for Slave3 {}

impl Slave3 {
    /// The lines logged since they were last taken.
    pub fn take_log(&self) -> Vec<LogLine> {
        self.sink.take()
    }

    /// `fmi3EnterInitializationMode(tolerance, 0, no stop)`, the Float64 start values,
    /// then `fmi3ExitInitializationMode`.
    pub fn initialize(
        &mut self,
        tolerance: Option<f64>,
        start: &[(u32, f64)],
    ) -> Result<(), CallError> {
        for &(vr, v) in start {
            self.set_float64(&[vr], &[v])?;
        }
        let b = &self.lib.binding;
        // SAFETY: `self.c` is a live instance of this library.
        check("fmi3EnterInitializationMode", unsafe {
            b.fmi3EnterInitializationMode(
                self.c,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                0.0,
                false,
                0.0,
            )
        })?;
        // SAFETY: as above.
        check("fmi3ExitInitializationMode", unsafe {
            b.fmi3ExitInitializationMode(self.c)
        })
    }

    /// `fmi3SetFloat64`.
    pub fn set_float64(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        let b = &self.lib.binding;
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi3SetFloat64", unsafe {
            b.fmi3SetFloat64(self.c, vr.as_ptr(), vr.len(), values.as_ptr(), values.len())
        })
    }

    /// `fmi3GetFloat64` into `values`.
    pub fn get_float64(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        assert_eq!(vr.len(), values.len());
        let b = &self.lib.binding;
        // SAFETY: both arrays have `vr.len()` elements.
        check("fmi3GetFloat64", unsafe {
            b.fmi3GetFloat64(
                self.c,
                vr.as_ptr(),
                vr.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        })
    }

    /// `fmi3GetDirectionalDerivative` (FMI 3.0 section 2.2.11): `sensitivity[i]` = Σ_j
    /// ∂`unknowns[i]`/∂`knowns[j]` · `seed[j]`, for scalar Float64 value references
    /// (`seed.len()` = `knowns.len()`, `sensitivity.len()` = `unknowns.len()`).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), CallError> {
        assert_eq!(knowns.len(), seed.len());
        assert_eq!(unknowns.len(), sensitivity.len());
        let f = self
            .lib
            .binding
            .fmi3GetDirectionalDerivative
            .as_ref()
            .ok()
            .copied();
        self.partial(
            "fmi3GetDirectionalDerivative",
            f,
            unknowns,
            knowns,
            seed,
            sensitivity,
        )
    }

    /// `fmi3GetAdjointDerivative` (FMI 3.0 section 2.2.11): `sensitivity[j]` = Σ_i
    /// `seed[i]` · ∂`unknowns[i]`/∂`knowns[j]`, for scalar Float64 value references
    /// (`seed.len()` = `unknowns.len()`, `sensitivity.len()` = `knowns.len()`).
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), CallError> {
        assert_eq!(unknowns.len(), seed.len());
        assert_eq!(knowns.len(), sensitivity.len());
        let f = self
            .lib
            .binding
            .fmi3GetAdjointDerivative
            .as_ref()
            .ok()
            .copied();
        self.partial(
            "fmi3GetAdjointDerivative",
            f,
            unknowns,
            knowns,
            seed,
            sensitivity,
        )
    }

    /// One of the two partial-derivative functions, which share their C signature.
    fn partial(
        &mut self,
        function: &'static str,
        f: Option<PartialDerivative>,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), CallError> {
        let f = f.ok_or(CallError::Missing { function })?;
        // SAFETY: `self.c` is live; every array has the length passed with it.
        check(function, unsafe {
            f(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                sensitivity.as_mut_ptr(),
                sensitivity.len(),
            )
        })
    }

    /// `fmi3DoStep(t, h)`; a step that asks to terminate the simulation is an error.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        let b = &self.lib.binding;
        // SAFETY: valid output arguments.
        check("fmi3DoStep", unsafe {
            b.fmi3DoStep(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        })
    }
}

impl Drop for Slave3 {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { self.lib.binding.fmi3FreeInstance(self.c) }
    }
}
