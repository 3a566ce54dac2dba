//! FMI 2.0 and FMI 3.0 conformance of the IfsmController shared object (`target/<profile>/
//! libfmu_controller.so`, which `cargo test -p fmu-controller` builds): every function in
//! every reachable Co-Simulation state against the standard's table, recovery from
//! errors, panic safety (with the `fault-injection` build in `target/fault-injection`),
//! and argument validation. The checks are shared with the plant:
//! the `fmi-conformance` crate.

use fmi_conformance::conformance_tests;
use fmi_conformance::fmi2::Spec;
use fmu_controller::variables;
use std::sync::OnceLock;

fn spec() -> &'static Spec {
    static SPEC: OnceLock<Spec> = OnceLock::new();
    let vr = |name| variables::info().vr(name).expect("a controller variable");
    SPEC.get_or_init(|| Spec {
        package: "fmu-controller",
        lib: "fmu_controller",
        info: variables::info(),
        // (no Integer or Boolean has its value reference)
        input: vr("qm2_dot"),
        output: vr("tau0"),
        // No input makes its step fail (q0 = 1e300 still steps): stepFailed unreachable.
        diverge: None,
        step: 1e-3,
        fixed_parameter: Some(vr("nominal_l0")),
        calculated_parameter: Some(vr("T_fixed")),
    })
}

conformance_tests!(spec);
// The same checks through the fmi3* functions of the same shared object (test names end
// in 3).
fmi_conformance::conformance3_tests!(spec);
