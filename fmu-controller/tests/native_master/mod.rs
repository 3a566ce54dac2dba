//! A native co-simulation master of the two FMUs through the C ABI of their built shared
//! objects (`target/<profile>/libfmu_*.so`), wired by equal names: the plant's outputs
//! feed the controller's inputs and the controller's command feeds the plant, 1 ms zero-
//! order hold, the order of `spacerobot.cosim` (`fmi2_export::importer::ClosedLoop`). Shared by `benches/closed_loop.rs`
//! and the tests `instruction_budget.rs`, `accuracy.rs` and `allocations.rs` (each includes it
//! by path).

#![allow(dead_code)] // each includer uses its part

use fmi2_export::importer::{ClosedLoop, Library};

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

/// The paper's IFSM loop of both FMUs at their defaults, wired by name
/// (`fmi2_export::importer::ClosedLoop`); `plant_tolerance` is handed to the plant's
/// `fmi2SetupExperiment` (None: its default rtol), `plant_start` are start values of the
/// plant. Step it with `step(k as f64 * STEP, STEP)`.
pub fn closed_loop(
    (pl, cl): &(Library, Library),
    plant_tolerance: Option<f64>,
    plant_start: &[(u32, f64)],
) -> ClosedLoop {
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
    ClosedLoop::new((plant, pi), (ctl, ci))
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
        .initialize(
            None,
            &[(
                fmu_plant::variables::info().vr("delta11").expect("delta11"),
                0.01,
            )],
        )
        .unwrap();
    for i in 0..n {
        plant.do_step(i as f64 * STEP, STEP).unwrap();
    }
}
