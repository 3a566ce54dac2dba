//! The equations of motion linearised at a point: exact directional derivatives of
//! ẏ = f(y, u) (Eq. (9)–(11)) and of the energy (Eq. (6)–(7)), for the plant FMU's
//! `fmi2GetDirectionalDerivative` / `fmi3GetDirectionalDerivative` and for linearisations.
//!
//! Differentiating Eq. (9), D(x) ẍ = F(y, u) − h(x, ẋ), along a direction (δy, δu):
//!
//! ```text
//! D δẍ = F(δy, δu) − δh − δD ẍ
//! ```
//!
//! F (the elastic, joint and applied forces) is linear in (y, u); δD and δh are the
//! directional derivatives of the generated D and h, written out by sympy from the same
//! polynomial entries ([`crate::generated::lagrangian_tangent`]); δẍ is solved with the
//! same Cholesky solve as ẍ. The rotors' δq̈_m = (δτ_m + δd_m − K_m δσ)/J_m (Eq. (10)–(11))
//! are linear too. Nothing is a difference quotient: the result is exact up to rounding.
//!
//! [`Tangent`] evaluates D, ẍ and ẏ once; every direction ([`Tangent::apply`]) then costs
//! one tangent of D and h, one product δD ẍ and one solve; δE ([`Tangent::energy`]) one
//! tangent of D and two products. (Both from one tangent of D made a column that asks for
//! δẏ alone dearer: docs/PERFORMANCE.md, "tried and dropped".)

use crate::dynamics::{DynamicsError, Inputs, Robot};
use crate::generated::{lagrangian_tangent, mass_solve};
use crate::state::{DELTA, Mat8, N_DOF, N_X, QB, QM, State, Vec8, joint_deflection, split};
use numerics::finite::first_non_finite;

/// The model at one state and input: what every directional derivative there needs.
#[derive(Clone, Copy, Debug)]
pub struct Tangent<'a> {
    robot: &'a Robot,
    y: State,
    /// D(x).
    d: Mat8,
    /// ẏ = f(y, u).
    dy: State,
}

impl Robot {
    /// The linearisation at (y, u): D(x) and ẏ evaluated once (the same checks and errors
    /// as [`Robot::derivative`]). D is evaluated again here rather than handed out by
    /// `derivative`: returning it would cost every integration step a copy
    /// (docs/PERFORMANCE.md, "tried and dropped").
    pub fn tangent(&self, y: &State, u: &Inputs) -> Result<Tangent<'_>, DynamicsError> {
        let dy = self.derivative(y, u)?;
        let (x, x_dot) = split(y);
        let (d, _) = self.mass_and_bias(&x, &x_dot);
        Ok(Tangent {
            robot: self,
            y: *y,
            d,
            dy,
        })
    }
}

impl Tangent<'_> {
    /// ẏ at the point.
    pub fn derivative(&self) -> &State {
        &self.dy
    }

    /// δẏ: the derivative of ẏ along the state direction `dy` and the input direction `du`.
    pub fn apply(&self, dy: &State, du: &Inputs) -> Result<State, DynamicsError> {
        if first_non_finite(dy).is_some() {
            return Err(DynamicsError::NonFinite {
                what: "the state direction",
            });
        }
        if !du.is_finite() {
            return Err(DynamicsError::NonFinite {
                what: "the input direction",
            });
        }
        let r = self.robot;
        let (x, x_dot) = split(&self.y);
        let (dx, dx_dot) = split(dy);
        let (dd, dh) =
            lagrangian_tangent::mass_and_bias_tangent(&r.coefficients, &x, &x_dot, &dx, &dx_dot);
        let x_ddot: Vec8 = self.dy.fixed_rows::<N_X>(N_DOF).into_owned();
        let rhs = r.forces(dy, du) - dh - dd * x_ddot;
        let dx_ddot =
            mass_solve::solve(&self.d, &rhs).ok_or(DynamicsError::MassMatrixNotPositiveDefinite)?;
        Ok(r.assemble(dy, du, &dx_ddot))
    }

    /// δE: the derivative of the energy [`Robot::energy`] along the state direction `dy`,
    /// δE = ẋᵀ D δẋ + ½ ẋᵀ δD ẋ + Σ J_m q̇_m δq̇_m + k_b q_b δq_b + Σ k_δ δ δδ + Σ K_m σ δσ.
    pub fn energy(&self, dy: &State) -> f64 {
        let r = self.robot;
        let p = r.params();
        let (x, x_dot) = split(&self.y);
        let (dx, dx_dot) = split(dy);
        let (dd, _) =
            lagrangian_tangent::mass_and_bias_tangent(&r.coefficients, &x, &x_dot, &dx, &dx_dot);
        let (sigma, _) = joint_deflection(&self.y);
        let (d_sigma, _) = joint_deflection(dy);
        let k_delta = r.modal_stiffness();
        let kinetic = x_dot.dot(&(self.d * dx_dot))
            + 0.5 * x_dot.dot(&(dd * x_dot))
            + (0..2)
                .map(|k| p.jm[k] * self.y[N_DOF + QM + k] * dy[N_DOF + QM + k])
                .sum::<f64>();
        let potential = p.k_b * self.y[QB] * dy[QB]
            + (0..4)
                .map(|i| k_delta[i] * self.y[DELTA + i] * dy[DELTA + i])
                .sum::<f64>()
            + (0..2).map(|k| p.km[k] * sigma[k] * d_sigma[k]).sum::<f64>();
        kinetic + potential
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;
    use crate::state::{N_DOF, N_STATES, initial_state};

    /// A reproducible pseudo-random sequence in [-1, 1) (SplitMix64).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// A state in the model's working range: any angles, modal amplitudes and q_b of a
    /// few cm, rates of order 1.
    fn random_state(rng: &mut Rng) -> State {
        let mut y = initial_state();
        for i in 0..N_STATES {
            let scale = match i {
                QB | 4..=7 => 0.05,
                1..=3 | 8 | 9 => std::f64::consts::PI,
                _ => 1.0,
            };
            y[i] = scale * rng.next();
        }
        y
    }

    fn random_inputs(rng: &mut Rng) -> Inputs {
        Inputs {
            tau0: 5.0 * rng.next(),
            tau_m: [5.0 * rng.next(), 5.0 * rng.next()],
            d: [rng.next(), rng.next(), rng.next()],
        }
    }

    /// Unit direction j of the 26 knowns: the 20 states, then τ0, τ_m1, τ_m2, d0, d1, d2.
    fn unit(j: usize) -> (State, Inputs) {
        let mut dy = State::zeros();
        let mut du = [0.0; 6];
        if j < N_STATES {
            dy[j] = 1.0;
        } else {
            du[j - N_STATES] = 1.0;
        }
        (dy, Inputs::from_array(du))
    }

    /// a + s b, component by component.
    fn sum(a: &Inputs, b: &Inputs, s: f64) -> Inputs {
        let (a, b) = (a.to_array(), b.to_array());
        Inputs::from_array(std::array::from_fn(|i| a[i] + s * b[i]))
    }

    fn shifted(y: &State, u: &Inputs, j: usize, h: f64) -> (State, Inputs) {
        let (dy, du) = unit(j);
        (y + dy * h, sum(u, &du, h))
    }

    /// Every column of ∂ẏ/∂(y, u) and of ∂E/∂y equals fourth-order central differences to
    /// 1e-6 relative to the column's norm, at 1,000 random states and inputs, with the
    /// paper's parameters and with others.
    #[test]
    fn tangent_matches_central_differences_at_random_points() {
        let mut rng = Rng(18);
        let other = Params {
            k_b: 2000.0,
            l0: 0.3,
            rho: [2.0, 1.5],
            ..Params::default()
        };
        let robots = [
            Robot::new(Params::default()).unwrap(),
            Robot::new(other).unwrap(),
        ];
        let mut worst: f64 = 0.0;
        for n in 0..1000 {
            let robot = &robots[n % 2];
            let (y, u) = (random_state(&mut rng), random_inputs(&mut rng));
            let t = robot.tangent(&y, &u).unwrap();
            assert_eq!(t.derivative(), &robot.derivative(&y, &u).unwrap());
            for j in 0..N_STATES + 6 {
                let scale = if j < N_STATES {
                    y[j].abs().max(1.0)
                } else {
                    1.0
                };
                let h = 1e-3 * scale;
                let f = |k: f64| {
                    let (ys, us) = shifted(&y, &u, j, k * h);
                    (robot.derivative(&ys, &us).unwrap(), robot.energy(&ys))
                };
                let (p1, p2, m1, m2) = (f(1.0), f(2.0), f(-1.0), f(-2.0));
                let fd = (8.0 * (p1.0 - m1.0) - (p2.0 - m2.0)) / (12.0 * h);
                let (dy, du) = unit(j);
                let exact = t.apply(&dy, &du).unwrap();
                let error = (exact - fd).norm() / exact.norm().max(1e-12);
                worst = worst.max(error);
                assert!(error < 1e-6, "point {n}, column {j}: {error:e}");
                if j < N_STATES {
                    let fd_e = (8.0 * (p1.1 - m1.1) - (p2.1 - m2.1)) / (12.0 * h);
                    let e = t.energy(&dy);
                    let error = (e - fd_e).abs() / e.abs().max(1e-9);
                    assert!(error < 1e-6, "point {n}, energy column {j}: {error:e}");
                }
            }
        }
        eprintln!("worst relative column error against central differences: {worst:e}");
    }

    /// The tangent is linear in the direction: the tangent along the sum of two directions
    /// is the sum of their tangents (a check of the assembly, independent of differences).
    #[test]
    fn tangent_is_linear_in_the_direction() {
        let robot = Robot::new(Params::default()).unwrap();
        let mut rng = Rng(3);
        let (y, u) = (random_state(&mut rng), random_inputs(&mut rng));
        let t = robot.tangent(&y, &u).unwrap();
        let (a, b) = (random_state(&mut rng), random_state(&mut rng));
        let (ua, ub) = (random_inputs(&mut rng), random_inputs(&mut rng));
        let apply = |dy: &State, du: &Inputs| t.apply(dy, du).unwrap();
        let lhs = apply(&(a + b), &sum(&ua, &ub, 1.0));
        let rhs = apply(&a, &ua) + apply(&b, &ub);
        assert!((lhs - rhs).norm() <= 1e-12 * rhs.norm());
    }

    /// At rest at the paper's initial configuration the Jacobian is [[0, I], [−M⁻¹K, 0]]
    /// with `modes::natural_frequencies`' M and K: its eigenvalues are ±iω with that
    /// function's ω (docs/MODEL.md's table).
    #[test]
    fn jacobian_at_rest_is_the_modes_linearisation() {
        let robot = Robot::new(Params::default()).unwrap();
        let y0 = initial_state();
        let t = robot.tangent(&y0, &Inputs::default()).unwrap();
        let mut a = nalgebra::SMatrix::<f64, N_STATES, N_STATES>::zeros();
        for j in 0..N_STATES {
            let (dy, du) = unit(j);
            a.set_column(j, &t.apply(&dy, &du).unwrap());
        }
        let identity = nalgebra::SMatrix::<f64, N_DOF, N_DOF>::identity();
        assert_eq!(a.fixed_view::<N_DOF, N_DOF>(0, N_DOF), identity);
        assert_eq!(a.fixed_view::<N_DOF, N_DOF>(0, 0).norm(), 0.0);
        assert!(a.fixed_view::<N_DOF, N_DOF>(N_DOF, N_DOF).norm() <= 1e-12);
        let stiffness = -a.fixed_view::<N_DOF, N_DOF>(N_DOF, 0).into_owned();
        let mut w: Vec<f64> = stiffness
            .complex_eigenvalues()
            .iter()
            .map(|e| e.re.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        let (x0, _) = split(&y0);
        let expected = crate::modes::natural_frequencies(&robot, &x0).unwrap();
        for (got, want) in w.iter().zip(expected) {
            // the rigid modes' zeros are the square roots of rounding noise
            let tolerance = if want < 1e-3 { 1e-4 } else { 1e-9 * want };
            assert!((got - want).abs() <= tolerance, "{got} vs {want}");
        }
    }

    #[test]
    fn non_finite_directions_are_refused() {
        let robot = Robot::new(Params::default()).unwrap();
        let t = robot.tangent(&initial_state(), &Inputs::default()).unwrap();
        let mut dy = State::zeros();
        dy[3] = f64::NAN;
        let err = t.apply(&dy, &Inputs::default()).unwrap_err();
        assert_eq!(err.to_string(), "the state direction is not finite");
        let du = Inputs {
            tau0: f64::INFINITY,
            ..Inputs::default()
        };
        let err = t.apply(&State::zeros(), &du).unwrap_err();
        assert_eq!(err.to_string(), "the input direction is not finite");
    }
}
