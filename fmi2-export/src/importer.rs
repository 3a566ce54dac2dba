//! A minimal safe *importer* of FMI 2.0 Co-Simulation shared objects (feature
//! `importer`): load a built `.so`, instantiate, initialise, set/get Reals, step.
//!
//! It exists so that benchmarks and native Rust masters drive our FMUs through the very
//! C ABI an FMI tool uses, while `unsafe` stays in this crate. Log messages go to the
//! `log` crate (through fmi-sys's printf-style C logger). [`ClosedLoop`] couples two
//! instances wired by name, as the benchmarks and `tools/closed-loop` do.

use crate::fmi_sys::fmi2::{self as f, Fmi2Binding, fmi2Component, fmi2Status};
use model_description::{Causality, Kind, ModelInfo};
use std::ffi::{CString, c_char};
use std::path::Path;
use std::ptr;

/// A non-OK status of an FMI call.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{function} returned status {status}")]
pub struct CallError {
    /// The function.
    pub function: &'static str,
    /// The status it returned.
    pub status: fmi2Status,
}

fn check(function: &'static str, status: fmi2Status) -> Result<(), CallError> {
    if status == f::fmi2Status_fmi2OK {
        Ok(())
    } else {
        Err(CallError { function, status })
    }
}

/// A loaded FMU shared object.
pub struct Library {
    binding: Fmi2Binding,
}

impl Library {
    /// Loads the shared object at `path`.
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading runs the library's initialisers; callers load FMU binaries
        // built from this workspace (Rust, no custom initialisers).
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        // SAFETY: the symbols are looked up by their FMI names and typed by bindgen.
        let binding = unsafe { Fmi2Binding::from_library(lib) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Self { binding })
    }

    /// A Co-Simulation instance named `name` for the FMU with this GUID.
    pub fn instantiate(&self, name: &str, guid: &str) -> Result<Slave<'_>, String> {
        let name_c = CString::new(name).map_err(|e| e.to_string())?;
        let guid_c = CString::new(guid).map_err(|e| e.to_string())?;
        let callbacks = f::fmi2CallbackFunctions {
            logger: Some(f::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        };
        // SAFETY: valid NUL-terminated strings and callbacks; the FMU copies what it keeps.
        let c = unsafe {
            self.binding.fmi2Instantiate(
                name_c.as_ptr(),
                f::fmi2Type_fmi2CoSimulation,
                guid_c.as_ptr(),
                c"file:///nonexistent/resources".as_ptr() as *const c_char,
                &callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            Err(format!("fmi2Instantiate({name}) returned NULL"))
        } else {
            Ok(Slave { lib: self, c })
        }
    }
}

/// A Co-Simulation instance; freed on drop.
pub struct Slave<'a> {
    lib: &'a Library,
    c: fmi2Component,
}

impl Slave<'_> {
    /// setupExperiment(tolerance, 0, no stop time), then the given start values, then
    /// enter and exit initialisation mode.
    pub fn initialize(
        &mut self,
        tolerance: Option<f64>,
        start: &[(u32, f64)],
    ) -> Result<(), CallError> {
        let b = &self.lib.binding;
        // SAFETY: `self.c` is a live instance of this library.
        unsafe {
            check(
                "fmi2SetupExperiment",
                b.fmi2SetupExperiment(
                    self.c,
                    tolerance.is_some() as i32,
                    tolerance.unwrap_or(0.0),
                    0.0,
                    0,
                    0.0,
                ),
            )?;
        }
        for &(vr, v) in start {
            self.set_real(&[vr], &[v])?;
        }
        // SAFETY: as above.
        unsafe {
            check(
                "fmi2EnterInitializationMode",
                b.fmi2EnterInitializationMode(self.c),
            )?;
            check(
                "fmi2ExitInitializationMode",
                b.fmi2ExitInitializationMode(self.c),
            )
        }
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

    /// fmi2DoStep(t, h).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        // SAFETY: `self.c` is a live instance.
        check("fmi2DoStep", unsafe {
            self.lib.binding.fmi2DoStep(self.c, t, h, 1)
        })
    }
}

impl Drop for Slave<'_> {
    fn drop(&mut self) {
        // SAFETY: `self.c` is live and freed exactly once.
        unsafe { self.lib.binding.fmi2FreeInstance(self.c) }
    }
}

/// Value references wired from one FMU's outputs to another's inputs of the same name.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Wires {
    /// Output value references of the source FMU.
    pub from: Vec<u32>,
    /// The input value references they feed, in the same order.
    pub to: Vec<u32>,
}

impl Wires {
    /// Every Real output of `from` that is an input of `to` by name.
    pub fn by_name(from: &ModelInfo, to: &ModelInfo) -> Self {
        let (from_vr, to_vr) = from
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
            .filter_map(|o| {
                to.variables
                    .iter()
                    .find(|i| i.causality == Causality::Input && i.name == o.name)
                    .map(|i| (o.vr, i.vr))
            })
            .unzip();
        Self {
            from: from_vr,
            to: to_vr,
        }
    }
}

/// A plant and a controller wired by name and stepped as our reference master does
/// (`python/spacerobot/cosim.py`): at each communication point, plant outputs → controller
/// inputs, controller outputs (direct feedthrough) → plant inputs, then both step.
pub struct ClosedLoop<'a> {
    /// The plant instance.
    pub plant: Slave<'a>,
    /// The controller instance.
    pub controller: Slave<'a>,
    to_controller: Wires,
    to_plant: Wires,
    buffer: Vec<f64>,
}

impl<'a> ClosedLoop<'a> {
    /// Wires two initialised instances by the names in their variable tables.
    pub fn new(plant: (Slave<'a>, &ModelInfo), controller: (Slave<'a>, &ModelInfo)) -> Self {
        let to_controller = Wires::by_name(plant.1, controller.1);
        let to_plant = Wires::by_name(controller.1, plant.1);
        let n = to_controller.from.len().max(to_plant.from.len());
        Self {
            plant: plant.0,
            controller: controller.0,
            to_controller,
            to_plant,
            buffer: vec![0.0; n],
        }
    }

    /// One communication step over [t, t + h].
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        copy(
            &mut self.plant,
            &mut self.controller,
            &self.to_controller,
            &mut self.buffer,
        )?;
        copy(
            &mut self.controller,
            &mut self.plant,
            &self.to_plant,
            &mut self.buffer,
        )?;
        self.plant.do_step(t, h)?;
        self.controller.do_step(t, h)
    }
}

/// `wires.from` of `source` into `wires.to` of `target`.
fn copy(
    source: &mut Slave,
    target: &mut Slave,
    wires: &Wires,
    buffer: &mut [f64],
) -> Result<(), CallError> {
    let values = &mut buffer[..wires.from.len()];
    source.get_real(&wires.from, values)?;
    target.set_real(&wires.to, values)
}
