//! A native co-simulation master of the two FMUs through the C ABI of their built shared
//! objects (`target/<profile>/libfmu_*.so`), wired by equal names: the plant's outputs
//! feed the controller's inputs and the controller's command feeds the plant, 1 ms zero-
//! order hold, Jacobi order as in `tests/cosim.py`. Shared by `benches/closed_loop.rs`
//! and the tests `instruction_budget.rs`, `accuracy.rs` and `allocations.rs` (each includes it
//! by path).

#![allow(dead_code)] // each includer uses its part

use fmi2_export::importer::{Library, Slave};
use model_description::{Causality, ModelInfo};

/// The communication step of the paper's scenario [s].
pub const STEP: f64 = 1e-3;

/// `target/<profile>/lib<name>.so`, next to the executable's `deps/`.
pub fn library(name: &str) -> Library {
    let exe = std::env::current_exe().expect("executable path");
    let path = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .join(format!("lib{name}.so"));
    Library::load(&path).unwrap_or_else(|e| {
        panic!(
            "{e}: build it first with `cargo build --release --lib -p fmu-plant -p fmu-controller`"
        )
    })
}

/// The plant's and the controller's shared objects.
pub fn libraries() -> (Library, Library) {
    (library("fmu_plant"), library("fmu_controller"))
}

/// (from, to) value-reference pairs: every output of `a` that is an input of `b` by name.
pub fn wires(a: &ModelInfo, b: &ModelInfo) -> (Vec<u32>, Vec<u32>) {
    a.variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .filter_map(|o| {
            b.variables
                .iter()
                .find(|i| i.causality == Causality::Input && i.name == o.name)
                .map(|i| (o.vr, i.vr))
        })
        .unzip()
}

/// Both FMUs instantiated, initialised and wired.
pub struct ClosedLoop<'a> {
    /// The plant instance.
    pub plant: Slave<'a>,
    /// The controller instance.
    pub ctl: Slave<'a>,
    p2c: (Vec<u32>, Vec<u32>),
    c2p: (Vec<u32>, Vec<u32>),
    y: Vec<f64>,
    u: Vec<f64>,
    step: usize,
}

impl<'a> ClosedLoop<'a> {
    /// The paper's IFSM loop at the FMUs' defaults; `plant_tolerance` is handed to the
    /// plant's `fmi2SetupExperiment` (None: its default rtol), `plant_start` are start
    /// values of the plant.
    pub fn new(
        (pl, cl): &'a (Library, Library),
        plant_tolerance: Option<f64>,
        plant_start: &[(u32, f64)],
    ) -> Self {
        let (pi, ci) = (
            fmu_plant::variables::info(),
            fmu_controller::variables::info(),
        );
        let mut plant = pl
            .instantiate("plant", &model_description::guid(pi))
            .unwrap();
        let mut ctl = cl
            .instantiate("controller", &model_description::guid(ci))
            .unwrap();
        plant.initialize(plant_tolerance, plant_start).unwrap();
        ctl.initialize(None, &[]).unwrap();
        let (p2c, c2p) = (wires(pi, ci), wires(ci, pi));
        let (y, u) = (vec![0.0; p2c.0.len()], vec![0.0; c2p.0.len()]);
        Self {
            plant,
            ctl,
            p2c,
            c2p,
            y,
            u,
            step: 0,
        }
    }

    /// One communication step: exchange, then step both FMUs from t to t + h.
    pub fn step(&mut self) {
        let t = self.step as f64 * STEP;
        self.plant.get_real(&self.p2c.0, &mut self.y).unwrap();
        self.ctl.set_real(&self.p2c.1, &self.y).unwrap();
        self.ctl.get_real(&self.c2p.0, &mut self.u).unwrap();
        self.plant.set_real(&self.c2p.1, &self.u).unwrap();
        self.plant.do_step(t, STEP).unwrap();
        self.ctl.do_step(t, STEP).unwrap();
        self.step += 1;
    }

    /// The plant outputs sent to the controller at the last exchange (the measured
    /// state), as (plant value reference, value).
    pub fn measured(&self) -> impl Iterator<Item = (u32, f64)> + '_ {
        self.p2c.0.iter().copied().zip(self.y.iter().copied())
    }
}

/// The plant alone in free vibration (the paper's configuration with link B1 bent by
/// 1 cm, no inputs), stepped `n` times at [`STEP`].
pub fn free_vibration(pl: &Library, n: usize) {
    let mut plant = pl
        .instantiate(
            "plant",
            &model_description::guid(fmu_plant::variables::info()),
        )
        .unwrap();
    plant
        .initialize(None, &[(fmu_plant::variables::info().vr("delta11").expect("delta11"), 0.01)])
        .unwrap();
    for i in 0..n {
        plant.do_step(i as f64 * STEP, STEP).unwrap();
    }
}
