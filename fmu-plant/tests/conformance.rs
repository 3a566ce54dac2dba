//! FMI 2.0 and FMI 3.0 conformance of the FlexibleSpaceRobot shared object (`target/<profile>/
//! libfmu_plant.so`, which `cargo test -p fmu-plant` builds): every function in every
//! reachable state of CS and ME against the standard's tables, recovery from errors,
//! panic safety (with the `fault-injection` build in `target/fault-injection`), and
//! argument validation. The checks are shared with the controller:
//! the `fmi-conformance` crate.

use fmi_conformance::conformance_tests;
use fmi_conformance::fmi2::Spec;
use fmu_plant::variables;
use std::sync::OnceLock;

fn spec() -> &'static Spec {
    static SPEC: OnceLock<Spec> = OnceLock::new();
    let vr = |name| variables::info().vr(name).expect("a plant variable");
    SPEC.get_or_init(|| Spec {
        package: "fmu-plant",
        lib: "fmu_plant",
        info: variables::info(),
        input: vr("tau0"),
        // an output with initial="exact"
        output: vr("q0"),
        diverge: Some((vr("tau_m2"), 1e7)),
        step: 1e-3,
        fixed_parameter: Some(vr("l0")),
        calculated_parameter: None,
    })
}

conformance_tests!(spec);
// The same checks through the fmi3* functions of the same shared object (test names end
// in 3).
fmi_conformance::conformance3_tests!(spec);
