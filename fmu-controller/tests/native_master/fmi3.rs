//! The paper's closed loop through the FMI 3.0 functions of the same shared objects, for
//! the instruction budget of FMI 3.0: the calls of `cosim`'s Gauss–Seidel step (plant
//! outputs read, controller inputs set, controller outputs read, plant inputs set, then
//! both `fmi3DoStep`), wired by equal names with the value references of FMI 3.0
//! (`ModelInfo::fmi3_vr`). A minimal master: no checks beyond the statuses.

use std::ffi::CString;
use std::ptr;

use fmi2_export::fmi_sys::fmi3::{Fmi3Binding, fmi3Instance, fmi3Status_fmi3OK};
use model_description::{Causality, Kind, ModelInfo};

use super::STEP;

/// One instance of an FMU's FMI 3.0 interface.
struct Member {
    b: Fmi3Binding,
    c: fmi3Instance,
}

impl Member {
    /// `target/<profile>/lib<library>.so`, instantiated for Co-Simulation and initialised.
    fn new(library: &str, info: &ModelInfo) -> Self {
        let path = super::library_path(library);
        // SAFETY: an FMU of this workspace; its initialisers are Rust's.
        let b = unsafe { Fmi3Binding::from_library(libloading::Library::new(&path).unwrap()) }
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let name = CString::new(library).unwrap();
        let token = CString::new(model_description::guid(info)).unwrap();
        // SAFETY: valid strings; no callbacks (a NULL logger is allowed in FMI 3.0).
        let c = unsafe {
            b.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                false,
                false,
                false,
                ptr::null(),
                0,
                ptr::null_mut(),
                None,
                None,
            )
        };
        assert!(!c.is_null(), "fmi3InstantiateCoSimulation of {library}");
        let m = Self { b, c };
        // SAFETY: a live instance.
        unsafe {
            m.ok(m
                .b
                .fmi3EnterInitializationMode(m.c, false, 0.0, 0.0, false, 0.0));
            m.ok(m.b.fmi3ExitInitializationMode(m.c));
        }
        m
    }

    fn ok(&self, status: u32) {
        assert_eq!(status, fmi3Status_fmi3OK);
    }

    fn get(&self, vrs: &[u32], values: &mut [f64]) {
        // SAFETY: buffers of the stated lengths.
        let s = unsafe {
            self.b.fmi3GetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        };
        self.ok(s);
    }

    fn set(&self, vrs: &[u32], values: &[f64]) {
        // SAFETY: buffers of the stated lengths.
        let s = unsafe {
            self.b.fmi3SetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.ok(s);
    }

    fn do_step(&self, t: f64, h: f64) {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: valid output arguments.
        let s = unsafe {
            self.b.fmi3DoStep(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.ok(s);
    }
}

impl Drop for Member {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { self.b.fmi3FreeInstance(self.c) }
    }
}

/// The FMI 3.0 value references `(from, to)` of the Real outputs of `from` that are
/// inputs of `to`, by name.
fn wires(from: &ModelInfo, to: &ModelInfo) -> (Vec<u32>, Vec<u32>) {
    from.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .filter_map(|out| {
            let input = to.variable(out.name)?;
            (input.causality == Causality::Input).then(|| (from.fmi3_vr(out), to.fmi3_vr(input)))
        })
        .unzip()
}

/// The plant and the IFSM controller at their defaults, initialised, through FMI 3.0.
pub struct Loop {
    plant: Member,
    controller: Member,
    to_controller: (Vec<u32>, Vec<u32>),
    to_plant: (Vec<u32>, Vec<u32>),
    buffer: Vec<f64>,
    t: f64,
}

impl Loop {
    pub fn new() -> Self {
        let (p, c) = (
            fmu_plant::variables::info(),
            fmu_controller::variables::info(),
        );
        let to_controller = wires(p, c);
        let to_plant = wires(c, p);
        assert!(to_controller.0.len() >= 20 && to_plant.0.len() == 3);
        let n = to_controller.0.len().max(to_plant.0.len());
        Self {
            plant: Member::new("fmu_plant", p),
            controller: Member::new("fmu_controller", c),
            to_controller,
            to_plant,
            buffer: vec![0.0; n],
            t: 0.0,
        }
    }

    /// One communication step of [`STEP`]: the exchange, then both steps.
    pub fn step(&mut self) {
        let (from, to) = &self.to_controller;
        let values = &mut self.buffer[..from.len()];
        self.plant.get(from, values);
        self.controller.set(to, values);
        let (from, to) = &self.to_plant;
        let values = &mut self.buffer[..from.len()];
        self.controller.get(from, values);
        self.plant.set(to, values);
        self.plant.do_step(self.t, STEP);
        self.controller.do_step(self.t, STEP);
        self.t += STEP;
    }
}
