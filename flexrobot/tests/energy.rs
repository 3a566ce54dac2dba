//! Energy conservation, power balance and the base-attitude momentum, integrated with
//! the default Dormand–Prince 5(4) at tight tolerances (issue: physics tests).

use flexrobot::state::split;
use flexrobot::state::{N_DOF, N_STATES, Q0, initial_state};
use flexrobot::{Inputs, Params, Robot, State};
use nalgebra::SVector;
use numerics::integrate::{Integrator, Method, Tolerances};

/// The paper's configuration with every kind of elasticity deflected and some motion.
fn deflected_start() -> State {
    let mut y = initial_state();
    y[0] = 0.005; // q_b
    y[4] = 0.01; // δ11
    y[5] = -0.002; // δ12
    y[6] = 0.008; // δ21
    y[8] += 0.05; // qm1: σ1 = 0.05 rad
    y[N_DOF + 1] = 0.2; // q̇0
    y[N_DOF + 3] = -0.3; // q̇2
    y
}

fn dp45(rtol: f64) -> Integrator<N_STATES> {
    Integrator::new(
        Method::DormandPrince45,
        Tolerances::new(rtol, rtol * 1e-2).unwrap(),
    )
    .unwrap()
}

#[test]
fn energy_is_conserved_in_free_motion() {
    let robot = Robot::new(Params::default()).unwrap();
    let mut integ = dp45(1e-10);
    let mut y = deflected_start();
    let e0 = robot.energy(&y);
    let mut worst = 0.0f64;
    for i in 0..1000 {
        let (t0, t1) = (i as f64 * 0.01, (i + 1) as f64 * 0.01);
        y = integ
            .advance(|_, y| robot.derivative(y, &Inputs::default()), t0, &y, t1)
            .unwrap()
            .0;
        worst = worst.max((robot.energy(&y) - e0).abs() / e0);
    }
    println!("E0 = {e0:.6} J, worst relative energy drift over 10 s: {worst:.2e}");
    assert!(worst <= 1e-8, "energy drift {worst:e}");
}

#[test]
fn generated_dynamics_drift_no_more_than_the_reference_sums() {
    // 10 s of free motion in 1 ms calls at the FMU's default tolerances (rtol 1e-8,
    // atol 1e-10): D and h by the generated code vs by the generalised-particle sums.
    let robot = Robot::new(Params::default()).unwrap();
    let drift = |f: fn(&Robot, &State, &Inputs) -> Result<State, flexrobot::DynamicsError>| {
        let mut integ: Integrator<N_STATES> = Integrator::default();
        let mut y = deflected_start();
        let e0 = robot.energy(&y);
        let mut worst = 0.0f64;
        for i in 0..10_000 {
            let (t0, t1) = (i as f64 * 1e-3, (i + 1) as f64 * 1e-3);
            y = integ
                .advance(|_, y| f(&robot, y, &Inputs::default()), t0, &y, t1)
                .unwrap()
                .0;
            worst = worst.max((robot.energy(&y) - e0).abs() / e0);
        }
        worst
    };
    let (generated, reference) = (
        drift(Robot::derivative),
        drift(Robot::derivative_by_particles),
    );
    println!(
        "worst relative energy drift over 10 s at rtol 1e-8: generated {generated:.3e}, \
         generalised-particle sums {reference:.3e}"
    );
    assert!(
        generated <= 1.05 * reference,
        "{generated:e} vs {reference:e}"
    );
}

#[test]
fn energy_change_equals_work_of_constant_inputs() {
    // Augmented state [y, W]: Ẇ = input power, so ΔE = W to integration accuracy.
    let robot = Robot::new(Params::default()).unwrap();
    let u = Inputs {
        tau0: 2.0,
        tau_m: [0.5, -0.3],
        d: [0.1, 0.2, -0.1],
    };
    let rhs = |_: f64, z: &SVector<f64, 21>| {
        let y = State::from_fn(|i, _| z[i]);
        let dy = robot.derivative(&y, &u)?;
        Ok::<_, flexrobot::DynamicsError>(SVector::<f64, 21>::from_fn(|i, _| {
            if i < 20 {
                dy[i]
            } else {
                robot.input_power(&y, &u)
            }
        }))
    };
    let mut integ: Integrator<21> = Integrator::new(
        Method::DormandPrince45,
        Tolerances::new(1e-10, 1e-12).unwrap(),
    )
    .unwrap();
    let y0 = deflected_start();
    let mut z = SVector::<f64, 21>::from_fn(|i, _| if i < 20 { y0[i] } else { 0.0 });
    let e0 = robot.energy(&y0);
    for i in 0..20 {
        z = integ
            .advance(rhs, i as f64 * 0.1, &z, (i + 1) as f64 * 0.1)
            .unwrap()
            .0;
    }
    let y = State::from_fn(|i, _| z[i]);
    let (de, w) = (robot.energy(&y) - e0, z[20]);
    println!("2 s of constant torques: ΔE = {de:.9} J, work = {w:.9} J");
    assert!(w.abs() > 1.0, "the inputs must do substantial work ({w})");
    assert!(
        (de - w).abs() <= 1e-7 * w.abs().max(e0),
        "ΔE {de} vs work {w}"
    );
}

#[test]
fn base_attitude_momentum_follows_the_base_torque() {
    // D does not depend on q0 (rotation invariance), so p0 = (D ẋ)_q0 obeys ṗ0 = τ0 + d0.
    let robot = Robot::new(Params::default()).unwrap();
    let u = Inputs {
        tau0: 1.5,
        tau_m: [0.7, 0.4],
        d: [0.25, 0.0, 0.0],
    };
    let p0 = |y: &State| {
        let (x, x_dot) = split(y);
        (robot.mass_matrix(&x) * x_dot)[Q0]
    };
    let mut y = deflected_start();
    let start = p0(&y);
    y = dp45(1e-11)
        .advance(|_, y| robot.derivative(y, &u), 0.0, &y, 3.0)
        .unwrap()
        .0;
    let expected = start + (u.tau0 + u.d[0]) * 3.0;
    assert!(
        (p0(&y) - expected).abs() <= 1e-7 * expected.abs(),
        "{} vs {expected}",
        p0(&y)
    );
}

#[test]
fn paper_rk4_step_damps_the_fastest_mode_but_a_fine_step_does_not() {
    // docs/PAPER.md: RK4 at h = 0.01 s is stable for the 221 rad/s mode but dissipates.
    let robot = Robot::new(Params::default()).unwrap();
    let run = |h: f64| {
        let mut integ: Integrator<N_STATES> =
            Integrator::new(Method::Rk4 { h }, Tolerances::default()).unwrap();
        let y0 = deflected_start();
        let y = integ
            .advance(
                |_, y| robot.derivative(y, &Inputs::default()),
                0.0,
                &y0,
                5.0,
            )
            .unwrap()
            .0;
        (robot.energy(&y) - robot.energy(&y0)) / robot.energy(&y0)
    };
    let (coarse, fine) = (run(0.01), run(0.001));
    println!("RK4 relative energy change in 5 s: h = 0.01 s {coarse:.3e}, h = 0.001 s {fine:.3e}");
    assert!(coarse < -1e-4, "h = 0.01 s should lose energy: {coarse:e}");
    assert!(
        fine.abs() < 1e-4 && fine.abs() < coarse.abs() / 100.0,
        "h = 0.001 s: {fine:e}"
    );
}
