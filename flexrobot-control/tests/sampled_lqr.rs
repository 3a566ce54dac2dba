//! The two continuous-time LQR designs (Eq. (41)–(45)) in the loop a host samples: the
//! linear design model ẋ = Ax + Bu with u = −K x̂ held over each step h (zero-order hold:
//! x_{k+1} = Φ x_k + Γ u_k, Φ = e^{Ah}, Γ = ∫₀ʰ e^{As} ds B), x̂ the state the law is
//! evaluated on: as sampled, or predicted h/2 ahead by the measured rates as the
//! controller does (`flexrobot_control::hold`). At the design configuration with the
//! default gains, every eigenvalue of Φ − Γ K T is inside the unit circle at every step up
//! to the controller's `largest_step` (and beyond, to 15 ms), with or without the
//! prediction: the LQR designs hold as designed at the host's rate, so no discrete-time
//! (DARE) redesign is needed; the spectral radii are printed (docs/CONTROLLER.md, "The
//! host's step").

use flexrobot::{Params, Robot};
use flexrobot_control::controller::{Controller, Mode};
use flexrobot_control::gains::ControllerGains;
use flexrobot_control::hold;
use flexrobot_control::lqr_design::{DesignConfiguration, LqrProblem, design, lqr_problems};
use nalgebra::DMatrix;

/// Φ = e^{Ah} and Γ, from the exponential of \[\[A, B\], \[0, 0\]\] h.
fn zero_order_hold(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut augmented = DMatrix::<f64>::zeros(n + m, n + m);
    augmented.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    augmented.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = augmented.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// The spectral radius of the sampled loop; `rates`: (coordinate, its rate) in x.
fn spectral_radius(
    p: &LqrProblem,
    k: &DMatrix<f64>,
    h: f64,
    lead: f64,
    rates: &[(usize, usize)],
) -> f64 {
    let (phi, gamma) = zero_order_hold(&p.a, &p.b, h);
    let mut predict = DMatrix::<f64>::identity(p.a.nrows(), p.a.nrows());
    for &(x, rate) in rates {
        predict[(x, rate)] += lead;
    }
    let closed = &phi - &gamma * k * &predict;
    closed
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_lqr_designs_hold_in_the_sampled_loop_up_to_the_largest_step() {
    let (robot, gains, at) = (
        Robot::new(Params::default()).unwrap(),
        ControllerGains::default(),
        DesignConfiguration::default(),
    );
    let [slow, fast] = lqr_problems(&robot, &gains, &at).unwrap();
    let k = design(&robot, &gains, &at).unwrap();
    let largest = Controller::new(Mode::Ifsm, robot, gains, &at)
        .unwrap()
        .largest_step();
    // The virtual-force state q_s = [δ (4), e (3), δ̇ (4), ė (3)]; the fast one
    // q_f = [q_b, q̇_b, σ − σ̄ (2), σ̇ (2)].
    let designs = [
        (
            "virtual force",
            &slow,
            DMatrix::from_column_slice(3, 14, k.ks.as_slice()),
            (0..7).map(|i| (i, 7 + i)).collect::<Vec<_>>(),
        ),
        (
            "fast subsystem",
            &fast,
            DMatrix::from_column_slice(2, 6, k.kf.as_slice()),
            vec![(0, 1), (2, 4), (3, 5)],
        ),
    ];
    for (name, p, k, rates) in &designs {
        for h in [0.5e-3, 1e-3, 2e-3, 4e-3, 5e-3, 8e-3, 10e-3, largest, 15e-3] {
            let held = spectral_radius(p, k, h, 0.0, rates);
            let predicted = spectral_radius(p, k, h, hold::lead(h), rates);
            println!(
                "{name}: h = {:.2} ms, spectral radius {held:.4} (law on the state as sampled), {predicted:.4} (predicted h/2 ahead)",
                h * 1e3
            );
            assert!(
                held < 1.0 && predicted < 1.0,
                "{name} at h = {h}: {held}, {predicted}"
            );
        }
    }
}
