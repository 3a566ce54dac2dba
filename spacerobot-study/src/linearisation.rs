//! The closed loop linearised at a rest configuration: the eigenvalues of the sampled
//! loop (one communication step of both FMUs, [`crate::scenario::ClosedLoop`]) and the
//! coordinates each closed-loop mode lives in. This is how a draw of the nominal model
//! that diverges is explained (docs/CONTROLLER.md, "why the draws fail").
//!
//! The equilibrium: the plant at rest at q (σ = 0, δ = 0, q_b = 0), q_d ≡ q, the hybrid
//! state z = 0; every command is then zero, for any nominal model. The map
//! w_k = \[y_k, z_k\] ↦ w_{k+1} (26 states) is differentiated by central differences with
//! the plant integrated by fixed-step RK4 (0.1 ms substeps: a smooth map of the state).
//! Its eigenvalues μ are reported as continuous-time rates λ = ln(μ)/h (s⁻¹): Re λ > 0
//! is a mode that grows.
//!
//! The fixed-time law is not differentiable at e_r = 0 (sig(e)^a2 and sig(s)^(2a4−1) have
//! infinite slope there), so the differences use a finite perturbation `eps`: the rigid
//! modes of the sliding law depend on it (its gain grows as eps shrinks), the flexible
//! modes hardly do; [`closed_loop_modes`] takes `eps` so that this can be checked.

use crate::scenario::{ClosedLoop, Reference, Scenario};
use flexrobot::state::{COORDINATES, N_DOF, N_STATES, Q1, QM, State};
use flexrobot_control::controller::Hybrid;
use flexrobot_control::gains::ControllerError;
use flexrobot_control::lqr_design::DesignConfiguration;
use nalgebra::{Complex, DMatrix, DVector};
use numerics::integrate::Method;

/// States of the linearised loop: the plant's 20 and the hybrid generator's 6.
pub const N_LOOP: usize = N_STATES + 6;

/// The units in which [`LoopMode::shares`] compares coordinates: 1 cm of q_b, 10 mrad of
/// q and σ and e_h, 1 mm of δ (about the peaks of the nominal run after its transient).
pub const SCALE: [f64; N_DOF + 3] = [
    1e-2, 1e-2, 1e-2, 1e-2, 1e-3, 1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2,
];

/// One eigenvalue of the linearised loop.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopMode {
    /// Continuous-time rate λ = ln(μ)/h \[s⁻¹\] (Im λ ≥ 0 of a conjugate pair).
    pub lambda: Complex<f64>,
    /// Share of each coordinate in the eigenvector's positions (total 1): q_b, q0, q1, q2,
    /// δ11 … δ22, the joint deflections σ1, σ2 (in place of q_m1, q_m2) and e_h0 … e_h2,
    /// each in units of [`SCALE`].
    pub shares: [f64; N_DOF + 3],
}

impl LoopMode {
    /// The name of coordinate `i` of [`LoopMode::shares`].
    pub fn coordinate(i: usize) -> &'static str {
        const OTHERS: [&str; 5] = ["sigma1", "sigma2", "e_h0", "e_h1", "e_h2"];
        if i < QM {
            COORDINATES[i].name
        } else {
            OTHERS[i - QM]
        }
    }

    /// Frequency |Im λ| \[rad/s\].
    pub fn frequency(&self) -> f64 {
        self.lambda.im.abs()
    }
}

fn split(w: &DVector<f64>) -> (State, Hybrid) {
    (
        State::from_iterator(w.iter().take(N_STATES).copied()),
        Hybrid::from_iterator(w.iter().skip(N_STATES).copied()),
    )
}

/// The one-step map of the loop at the rest configuration q, as a function of w.
fn step_map(cl: &ClosedLoop, q: [f64; 3], h: f64, w: &DVector<f64>) -> DVector<f64> {
    let reference = Reference::Hold(q);
    let (y, z) = split(w);
    let mut cl = cl.clone();
    let next = cl
        .command(0.0, &y, &z, &reference.at(0.0))
        .and_then(|c| cl.advance(0.0, h, &y, &z, &c, &reference));
    match next {
        Ok((y1, z1)) => DVector::from_iterator(N_LOOP, y1.iter().chain(z1.iter()).copied()),
        Err(_) => DVector::from_element(N_LOOP, f64::NAN),
    }
}

/// The Jacobian of the one-step map at rest at q (central differences, step `eps` on every
/// state) for the scenario's plant, nominal model, law, gains and communication step.
pub fn one_step_jacobian(
    s: &Scenario,
    q: [f64; 3],
    eps: f64,
) -> Result<DMatrix<f64>, ControllerError> {
    let cl = ClosedLoop::new(s)?.with_plant_method(Method::Rk4 { h: 1e-4 });
    let rest = DesignConfiguration { q }.state();
    let w0 = DVector::from_iterator(
        N_LOOP,
        rest.iter().copied().chain(std::iter::repeat_n(0.0, 6)),
    );
    let mut j = DMatrix::zeros(N_LOOP, N_LOOP);
    for c in 0..N_LOOP {
        let (mut wp, mut wm) = (w0.clone(), w0.clone());
        wp[c] += eps;
        wm[c] -= eps;
        let d = (step_map(&cl, q, s.step, &wp) - step_map(&cl, q, s.step, &wm)) / (2.0 * eps);
        j.set_column(c, &d);
    }
    Ok(j)
}

/// Eigenvector of `j` for the eigenvalue `mu` by inverse iteration (complex LU).
fn eigenvector(j: &DMatrix<f64>, mu: Complex<f64>) -> DVector<Complex<f64>> {
    let n = j.nrows();
    let shift = mu + Complex::new(1e-10 * mu.norm().max(1.0), 0.0);
    let a = j.map(|x| Complex::new(x, 0.0)) - DMatrix::identity(n, n) * shift;
    let lu = a.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        if let Some(next) = lu.solve(&v) {
            let norm = next.norm();
            if norm > 0.0 && norm.is_finite() {
                v = next / Complex::new(norm, 0.0);
            }
        }
    }
    v
}

/// The modes of the loop linearised at rest at q, most unstable first (conjugate pairs
/// listed once).
pub fn closed_loop_modes(
    s: &Scenario,
    q: [f64; 3],
    eps: f64,
) -> Result<Vec<LoopMode>, ControllerError> {
    let j = one_step_jacobian(s, q, eps)?;
    let h = s.step;
    let mut modes: Vec<LoopMode> = j
        .complex_eigenvalues()
        .iter()
        .filter(|mu| mu.im >= 0.0)
        .map(|mu| {
            let v = eigenvector(&j, *mu);
            let mut shares = [0.0; N_DOF + 3];
            for (c, share) in shares.iter_mut().enumerate() {
                let x = match c {
                    _ if c < QM => v[c],
                    _ if c < N_DOF => v[c] - v[Q1 + c - QM],
                    _ => v[N_STATES + c - N_DOF],
                };
                *share = (x / Complex::new(SCALE[c], 0.0)).norm_sqr();
            }
            let total: f64 = shares.iter().sum();
            shares.iter_mut().for_each(|x| *x /= total);
            LoopMode {
                lambda: Complex::new(mu.norm().ln(), mu.im.atan2(mu.re)) / h,
                shares,
            }
        })
        .collect();
    modes.sort_by(|a, b| b.lambda.re.total_cmp(&a.lambda.re));
    Ok(modes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slow modes (below 60 rad/s) of ISM (linear inside its boundary layer) with the
    /// paper's law, linearised at rest with the links folded, q = (0, 0.3, −1) rad.
    fn slow_modes(
        nominal: flexrobot::Params,
        gains: flexrobot_control::gains::ControllerGains,
    ) -> Vec<LoopMode> {
        let s = Scenario {
            mode: flexrobot_control::controller::Mode::Ism,
            nominal,
            gains,
            ..Scenario::default()
        };
        closed_loop_modes(&s, [0.0, 0.3, -1.0], 1e-6)
            .unwrap()
            .into_iter()
            .filter(|m| m.frequency() < 60.0)
            .collect()
    }

    #[test]
    fn a_too_stiff_nominal_link_2_destabilises_a_slow_mode_that_the_robust_compensation_keeps_stable()
     {
        let paper = flexrobot_control::gains::ControllerGains::paper_law();
        let stiff = {
            let mut p = flexrobot::Params::default();
            p.ei[1] *= 1.2;
            p
        };
        let nominal = slow_modes(flexrobot::Params::default(), paper);
        assert!(
            nominal.iter().all(|m| m.lambda.re < 0.0),
            "{:?}",
            nominal[0]
        );
        let worst = &slow_modes(stiff, paper)[0];
        assert!(worst.lambda.re > 0.5, "{worst:?}");
        assert!((worst.frequency() - 29.3).abs() < 1.0, "{worst:?}");
        let joints = worst.shares[QM] + worst.shares[QM + 1];
        assert!(joints > 0.5, "{worst:?}");
        let robust = flexrobot_control::gains::ControllerGains {
            elastic_compensation: 0.8,
            ..paper
        };
        let modes = slow_modes(stiff, robust);
        assert!(modes.iter().all(|m| m.lambda.re < 0.0), "{:?}", modes[0]);
    }

    #[test]
    fn the_rest_configuration_is_an_equilibrium_and_shares_are_normalised() {
        let s = Scenario::default();
        let q = DesignConfiguration::default().q;
        let cl = ClosedLoop::new(&s)
            .unwrap()
            .with_plant_method(Method::Rk4 { h: 1e-4 });
        let rest = DesignConfiguration { q }.state();
        let w0 = DVector::from_iterator(
            N_LOOP,
            rest.iter().copied().chain(std::iter::repeat_n(0.0, 6)),
        );
        assert!((step_map(&cl, q, s.step, &w0) - &w0).norm() < 1e-15);
        for m in closed_loop_modes(&s, q, 1e-6).unwrap() {
            assert!((m.shares.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }
}
