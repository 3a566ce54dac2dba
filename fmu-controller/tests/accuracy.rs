//! The paper's 10 s IFSM closed loop at the FMUs' default settings against the same loop
//! with the plant integrated at tolerance 1e-12 (`fmi2SetupExperiment`; issue:
//! performance, the speed-ups must not change the result): every position stays within
//! 1e-6 rad or m over the whole run.

#[path = "native_master/mod.rs"]
mod native_master;

use fmi2_export::importer::Wires;
use native_master::{STEP, closed_loop, libraries};

#[test]
fn default_tolerance_loop_matches_a_tolerance_1e_12_loop() {
    let libs = libraries();
    let mut default = closed_loop(&libs, None, &[]);
    let mut tight = closed_loop(&libs, Some(1e-12), &[]);
    // The measured state: the plant outputs the controller reads.
    let states = Wires::by_name(
        fmu_plant::variables::info(),
        fmu_controller::variables::info(),
    )
    .from;
    let (mut a, mut b) = (vec![0.0; states.len()], vec![0.0; states.len()]);
    // Worst difference over the coordinates of D (q_b, q0..q2, δ) and the motor rotors.
    let info = fmu_plant::variables::info();
    let [motors_from, rates_from] = ["qm1", "q_b_dot"].map(|n| info.vr(n).expect("a plant state"));
    let (mut x, mut motors) = (0.0f64, 0.0f64);
    for k in 0..10_000 {
        default.step(k as f64 * STEP, STEP).unwrap();
        tight.step(k as f64 * STEP, STEP).unwrap();
        default.plant.get_real(&states, &mut a).unwrap();
        tight.plant.get_real(&states, &mut b).unwrap();
        for ((&r, a), b) in states.iter().zip(&a).zip(&b) {
            let worst = if r < motors_from {
                &mut x
            } else if r < rates_from {
                &mut motors
            } else {
                continue;
            };
            *worst = worst.max((a - b).abs());
        }
    }
    println!(
        "10 s IFSM loop, max |default - tolerance 1e-12|: q_b, q0..q2, delta {x:.2e}; \
         qm1, qm2 {motors:.2e}"
    );
    assert!(x.max(motors) <= 1e-6, "{x:e}, {motors:e}");
    assert!(x > 0.0, "the two loops must integrate differently");
}
