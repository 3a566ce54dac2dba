//! The two FMUs' built shared objects (`target/<profile>/libfmu_*.so`) in the
//! co-simulation engine (`cosim`), with the model descriptions of their variable tables:
//! the paper's closed loop wired by equal names, Gauss–Seidel from the plant, 1 ms
//! zero-order hold, as `spacerobot.cosim` runs it. Shared by `benches/closed_loop.rs` and
//! the tests `instruction_budget.rs` and `accuracy.rs` (each includes it by path).

#![allow(dead_code)] // each includer uses its part

pub mod fmi3;

use cosim::{Experiment, Fmu, RunSpec, System, Value};
use model_description::ModelInfo;

/// The communication step of the paper's scenario [s].
pub const STEP: f64 = 1e-3;

/// `target/<profile>/lib<library>.so`, next to the executable's `deps/`.
fn library_path(library: &str) -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("executable path");
    exe.parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .join(format!("lib{library}.so"))
}

/// The member `name` from [`library_path`], described by its table.
fn member(name: &str, library: &str, info: &ModelInfo) -> (String, Fmu) {
    let path = library_path(library);
    let fmu = Fmu::from_table(&path, info).unwrap_or_else(|e| {
        panic!(
            "{e}: build it first with `cargo build --release --lib -p fmu-plant -p fmu-controller`"
        )
    });
    (name.to_owned(), fmu)
}

/// The plant and the controller, wired by name.
pub fn system() -> System {
    System::new(vec![
        member("plant", "fmu_plant", fmu_plant::variables::info()),
        member(
            "controller",
            "fmu_controller",
            fmu_controller::variables::info(),
        ),
    ])
    .expect("a system")
}

/// The plant alone.
pub fn plant_alone() -> System {
    System::new(vec![member(
        "plant",
        "fmu_plant",
        fmu_plant::variables::info(),
    )])
    .expect("a system")
}

/// What `init` is given: the tolerance and the plant's start values (by name).
pub fn spec(tolerance: Option<f64>, plant_start: &[(&str, f64)]) -> RunSpec {
    RunSpec {
        experiment: Experiment {
            start_time: 0.0,
            stop_time: None,
            tolerance,
        },
        step: STEP,
        start_values: plant_start
            .iter()
            .map(|&(n, v)| (0, n.to_owned(), Value::Real(v)))
            .collect(),
        signals: Vec::new(),
        record: Vec::new(),
        bounds: Vec::new(),
        decimate: 1,
        logging_on: false,
        keep: false,
        timeout: None,
    }
}

/// The paper's IFSM loop of both FMUs at their defaults, initialised; `tolerance` is
/// handed to `fmi2SetupExperiment` (None: the plant's default rtol). Step it with
/// `step(STEP)`.
pub fn closed_loop(tolerance: Option<f64>) -> System {
    let mut s = system();
    s.init(spec(tolerance, &[])).expect("initialised");
    s
}

/// The plant alone in free vibration (the paper's configuration with link B1 bent by
/// 1 cm, no inputs), stepped `n` times at [`STEP`].
pub fn free_vibration(n: usize) {
    let mut s = plant_alone();
    s.init(spec(None, &[("delta11", 0.01)]))
        .expect("initialised");
    for _ in 0..n {
        s.step(STEP).expect("a step");
    }
}
