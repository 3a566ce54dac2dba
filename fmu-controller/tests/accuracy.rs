//! The paper's 10 s IFSM closed loop at the FMUs' default settings against the same loop
//! with the plant integrated at tolerance 1e-12 (`fmi2SetupExperiment`; issue:
//! performance, the speed-ups must not change the result): every position stays within
//! 1e-6 rad or m over the whole run.

#[path = "native_master/mod.rs"]
mod native_master;

use native_master::{STEP, closed_loop};

#[test]
fn default_tolerance_loop_matches_a_tolerance_1e_12_loop() {
    let mut default = closed_loop(None);
    let mut tight = closed_loop(Some(1e-12));
    // Worst difference over the coordinates of D (q_b, q0..q2, δ) and the motor rotors.
    let coordinates = [
        "q_b", "q0", "q1", "q2", "delta11", "delta12", "delta21", "delta22",
    ];
    let motors = ["qm1", "qm2"];
    let (mut x, mut m) = (0.0f64, 0.0f64);
    let worst = |names: &[&str], w: &mut f64, a: &mut cosim::System, b: &mut cosim::System| {
        for n in names {
            let name = format!("plant.{n}");
            let (va, vb) = (a.get(&name).unwrap(), b.get(&name).unwrap());
            *w = w.max((va.as_f64().unwrap() - vb.as_f64().unwrap()).abs());
        }
    };
    for _ in 0..10_000 {
        default.step(STEP).unwrap();
        tight.step(STEP).unwrap();
        worst(&coordinates, &mut x, &mut default, &mut tight);
        worst(&motors, &mut m, &mut default, &mut tight);
    }
    println!(
        "10 s IFSM loop, max |default - tolerance 1e-12|: q_b, q0..q2, delta {x:.2e}; \
         qm1, qm2 {m:.2e}"
    );
    assert!(x.max(m) <= 1e-6, "{x:e}, {m:e}");
    assert!(x > 0.0, "the two loops must integrate differently");
}
