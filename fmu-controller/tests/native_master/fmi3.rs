//! The paper's closed loop through the FMI 3.0 functions of the same shared objects, for
//! the instruction budget of FMI 3.0: the calls of `cosim`'s Gauss–Seidel step (plant
//! outputs read, controller inputs set, controller outputs read, plant inputs set, then
//! both `fmi3DoStep`), wired by equal names with the value references of FMI 3.0
//! (`ModelInfo::fmi3_vr`), through the importer's FMI 3.0 slave (`fmi_import::fmi3`).

use fmi_import::fmi3::{Library3, Slave3};
use model_description::{Causality, Kind, ModelInfo};

use super::STEP;

/// `target/<profile>/lib<library>.so`, instantiated for Co-Simulation and initialised.
fn member(library: &str, info: &ModelInfo) -> Slave3 {
    let path = super::library_path(library);
    let lib = Library3::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut slave = lib
        .instantiate(library, &model_description::guid(info))
        .unwrap_or_else(|e| panic!("{e}"));
    slave.initialize(None, &[]).expect("initialised");
    slave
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
    plant: Slave3,
    controller: Slave3,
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
            plant: member("fmu_plant", p),
            controller: member("fmu_controller", c),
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
        self.plant.get_float64(from, values).unwrap();
        self.controller.set_float64(to, values).unwrap();
        let (from, to) = &self.to_plant;
        let values = &mut self.buffer[..from.len()];
        self.controller.get_float64(from, values).unwrap();
        self.plant.set_float64(to, values).unwrap();
        self.plant.do_step(self.t, STEP).unwrap();
        self.controller.do_step(self.t, STEP).unwrap();
        self.t += STEP;
    }
}
