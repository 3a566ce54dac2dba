//! The paper's 10 s IFSM closed loop at the FMUs' default settings against the same loop
//! with the plant integrated at tolerance 1e-12 (`fmi2SetupExperiment`; issue:
//! performance, the speed-ups must not change the result): every coordinate of D stays
//! within 1e-6 rad or m over the whole run, the motor rotors within 1e-4 rad. The rotors
//! carry the fixed-time law's chattering (sig(s)^(2 a4 - 1) has an infinite slope at
//! s = 0), which the law's half-step prediction from the measured rates
//! (`flexrobot_control::hold`) feeds: their difference is the same against plant
//! tolerances of 1e-8 and 1e-10 (docs/CONTROLLER.md, "The host's step"), so it is the
//! loop's sensitivity to any difference, not the default tolerance's integration error.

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
    assert!(x <= 1e-6 && m <= 1e-4, "{x:e}, {m:e}");
    assert!(x > 0.0, "the two loops must integrate differently");
}
