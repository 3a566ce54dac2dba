//! D and h against a second, independent computation (issue: physics tests).
//!
//! The reference kinetic energy is computed from absolute material-point velocities:
//! every point of each link is placed in the inertial frame (base position from the
//! centre-of-mass condition, Eq. (3)), velocities come from forward-mode dual numbers,
//! link integrals from 20-point Gauss–Legendre quadrature. D is read off T (its
//! Jacobian form Σ ρ w JᵢᵀJⱼ), and h from the Euler–Lagrange equations
//! h = Ḋ ẋ − ∂T/∂x with central differences of that reference D. Nothing here uses
//! the generalised-particle algebra of `flexrobot::kinematics`.

use flexrobot::state::{Mat8, Vec8};
use flexrobot::{Params, Robot};
use nalgebra::SMatrix;
use std::ops::{Add, Mul, Sub};

#[derive(Clone, Copy, Debug)]
struct Dual {
    v: f64,
    d: f64,
}

impl Dual {
    fn c(v: f64) -> Self {
        Self { v, d: 0.0 }
    }
    fn sin(self) -> Self {
        Self {
            v: self.v.sin(),
            d: self.d * self.v.cos(),
        }
    }
    fn cos(self) -> Self {
        Self {
            v: self.v.cos(),
            d: -self.d * self.v.sin(),
        }
    }
}
impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}
impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}
impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}
impl Mul<f64> for Dual {
    type Output = Dual;
    fn mul(self, o: f64) -> Dual {
        Dual {
            v: self.v * o,
            d: self.d * o,
        }
    }
}

type P = [Dual; 2];
fn padd(a: P, b: P) -> P {
    [a[0] + b[0], a[1] + b[1]]
}
fn pscale(a: P, s: Dual) -> P {
    [a[0] * s, a[1] * s]
}

/// Gauss–Legendre nodes and weights on [0, l] (Newton iteration on P_n).
fn gauss_legendre(n: usize, l: f64) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            (0.5 * l * (1.0 + x), 0.5 * l * w)
        })
        .collect()
}

/// Reference model: absolute velocities of the base and of every quadrature point.
struct Reference {
    p: Params,
    nodes: [Vec<(f64, f64)>; 2],
}

impl Reference {
    fn new(p: Params) -> Self {
        Self {
            nodes: [gauss_legendre(20, p.l[0]), gauss_legendre(20, p.l[1])],
            p,
        }
    }

    /// Position of link point (k, s) relative to the base centre of mass, Eq. (1).
    fn relative(&self, k: usize, s: f64, q: &[Dual; 8]) -> P {
        let p = &self.p;
        let unit = |th: Dual| [th.cos(), th.sin()];
        let normal = |th: Dual| [th.sin() * -1.0, th.cos()];
        let th = [q[1], q[1] + q[2], q[1] + q[2] + q[3]];
        let hinge1 = pscale(unit(th[0]), Dual::c(p.l0) + q[0]);
        let pi = std::f64::consts::PI;
        let (l, d) = (p.l[k], &q[4 + 2 * k..6 + 2 * k]);
        let v = d[0] * (pi * s / l).sin() + d[1] * (2.0 * pi * s / l).sin();
        let along = padd(
            pscale(unit(th[k + 1]), Dual::c(s)),
            pscale(normal(th[k + 1]), v),
        );
        match k {
            0 => padd(hinge1, along),
            _ => padd(padd(hinge1, pscale(unit(th[1]), Dual::c(p.l[0]))), along),
        }
    }

    /// Velocities for generalised velocity `x_dot`: (base, [(weight·ρ, point)]).
    fn velocities(&self, x: &Vec8, x_dot: &Vec8) -> ([f64; 2], Vec<(f64, [f64; 2])>) {
        let q: [Dual; 8] = std::array::from_fn(|i| Dual {
            v: x[i],
            d: x_dot[i],
        });
        let m = self.p.total_mass();
        let mut rel = Vec::new();
        let mut u = [Dual::c(0.0); 2];
        for k in 0..2 {
            for &(s, w) in &self.nodes[k] {
                let r = self.relative(k, s, &q);
                let wr = w * self.p.rho[k];
                u = padd(u, pscale(r, Dual::c(wr)));
                rel.push((wr, r));
            }
        }
        let r0 = [u[0].d * (-1.0 / m), u[1].d * (-1.0 / m)]; // m r0 + Σ∫ρ r = 0, Eq. (3)
        let pts = rel
            .into_iter()
            .map(|(w, r)| (w, [r0[0] + r[0].d, r0[1] + r[1].d]))
            .collect();
        (r0, pts)
    }

    /// D from T = ½ m0|ṙ0|² + ½ J0 q̇0² + ½ Σ ρ∫|ṙ|², Eq. (6).
    fn mass_matrix(&self, x: &Vec8) -> Mat8 {
        let cols: Vec<_> = (0..8)
            .map(|i| self.velocities(x, &Vec8::from_fn(|j, _| (i == j) as u8 as f64)))
            .collect();
        let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let mut d = Mat8::from_fn(|i, j| {
            let (ref bi, ref pi) = cols[i];
            let (ref bj, ref pj) = cols[j];
            self.p.m0 * dot(*bi, *bj)
                + pi.iter()
                    .zip(pj)
                    .map(|(a, b)| a.0 * dot(a.1, b.1))
                    .sum::<f64>()
        });
        d[(1, 1)] += self.p.j0;
        d
    }

    /// h = Ḋẋ − ∂T/∂x (Euler–Lagrange with ẍ = 0), central differences of D.
    fn bias(&self, x: &Vec8, x_dot: &Vec8) -> Vec8 {
        let eps = 1e-5;
        let dd = (self.mass_matrix(&(x + x_dot * eps)) - self.mass_matrix(&(x - x_dot * eps)))
            / (2.0 * eps);
        let dt_dx = Vec8::from_fn(|k, _| {
            let e = Vec8::from_fn(|j, _| if j == k { eps } else { 0.0 });
            let dk = (self.mass_matrix(&(x + e)) - self.mass_matrix(&(x - e))) / (2.0 * eps);
            0.5 * x_dot.dot(&(dk * x_dot))
        });
        dd * x_dot - dt_dx
    }
}

/// Deterministic pseudo-random numbers (xorshift64*), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11;
        2.0 * (u as f64 / (1u64 << 53) as f64) - 1.0
    }
    fn state(&mut self) -> (Vec8, Vec8) {
        let scale = [0.1, 3.2, 3.2, 3.2, 0.1, 0.05, 0.1, 0.05];
        let x = Vec8::from_fn(|i, _| scale[i] * self.next());
        let x_dot = Vec8::from_fn(|_, _| 2.0 * self.next());
        (x, x_dot)
    }
}

fn rel_err<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_at_random_states() {
    let robot = Robot::new(Params::default()).unwrap();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for _ in 0..200 {
        let (x, _) = rng.state();
        let d = robot.mass_matrix(&x);
        assert!((d - d.transpose()).norm() <= 1e-14 * d.norm());
        let min_eig = d.symmetric_eigenvalues().min();
        assert!(
            min_eig > 0.0,
            "D not positive definite at {x}: λmin = {min_eig}"
        );
    }
}

#[test]
fn mass_matrix_and_bias_match_independent_lagrangian() {
    // Non-default parameters so that no coincidence of the paper's values hides an error.
    let p = Params {
        l0: 1.2,
        rho: [3.5, 2.1],
        l: [1.5, 1.1],
        j0: 25.0,
        ..Params::default()
    };
    let robot = Robot::new(p).unwrap();
    let reference = Reference::new(p);
    let mut rng = Rng(42);
    let (mut worst_d, mut worst_h) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let (x, x_dot) = rng.state();
        let (d, h) = robot.mass_and_bias(&x, &x_dot);
        worst_d = worst_d.max(rel_err(&d, &reference.mass_matrix(&x)));
        worst_h = worst_h.max(rel_err(&h, &reference.bias(&x, &x_dot)));
    }
    println!("worst relative difference: D {worst_d:.2e}, h {worst_h:.2e}");
    assert!(
        worst_d <= 1e-12,
        "D differs from the reference by {worst_d:e}"
    );
    assert!(
        worst_h <= 1e-8,
        "h differs from the Euler-Lagrange reference by {worst_h:e}"
    );
}

#[test]
fn generated_mass_matrix_and_bias_match_the_generalised_particle_sums() {
    // The straight-line code of tools/codegen against the term-by-term sums it replaces,
    // at the paper's and at non-default parameters.
    let other = Params {
        l0: 1.2,
        rho: [3.5, 2.1],
        l: [1.5, 1.1],
        j0: 25.0,
        m0: 31.0,
        ..Params::default()
    };
    let mut rng = Rng(7);
    let (mut worst_d, mut worst_h) = (0.0f64, 0.0f64);
    for p in [Params::default(), other] {
        let robot = Robot::new(p).unwrap();
        for _ in 0..1000 {
            let (x, x_dot) = rng.state();
            let (d, h) = robot.mass_and_bias(&x, &x_dot);
            let (d_ref, h_ref) = robot.mass_and_bias_by_particles(&x, &x_dot);
            worst_d = worst_d.max(rel_err(&d, &d_ref));
            worst_h = worst_h.max(rel_err(&h, &h_ref));
        }
    }
    println!(
        "generated vs generalised particles, worst relative difference: D {worst_d:.2e}, h {worst_h:.2e}"
    );
    assert!(
        worst_d <= 1e-13 && worst_h <= 1e-13,
        "D {worst_d:e}, h {worst_h:e}"
    );
}

#[test]
fn sparse_solve_matches_a_dense_cholesky() {
    let robot = Robot::new(Params::default()).unwrap();
    let mut rng = Rng(11);
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        let (x, b) = rng.state();
        let d = robot.mass_matrix(&x);
        let ours = flexrobot::generated::mass_solve::solve(&d, &b).unwrap();
        let dense = d.cholesky().unwrap().solve(&b);
        worst = worst.max(rel_err(&ours, &dense));
    }
    println!("sparse vs dense Cholesky solve, worst relative difference {worst:.2e}");
    assert!(worst <= 1e-13, "{worst:e}");
    let not_definite = -Mat8::identity();
    assert_eq!(
        flexrobot::generated::mass_solve::solve(&not_definite, &Vec8::zeros()),
        None
    );
}

#[test]
fn linearised_frequencies_match_the_prototype() {
    // Undamped, motors free, about the paper's initial configuration (docs/PAPER.md).
    let robot = Robot::new(Params::default()).unwrap();
    let y0 = flexrobot::state::initial_state();
    let (x0, _) = flexrobot::state::split(&y0);
    let w = flexrobot::modes::natural_frequencies(&robot, &x0).unwrap();
    println!("linearised frequencies [rad/s]: {w:.3?}");
    assert!(
        w[..3].iter().all(|&x| x < 1e-5),
        "three rigid modes expected: {w:?}"
    );
    let expected = [10.0, 22.6, 23.5, 31.9, 68.7, 103.8, 221.4];
    for (got, want) in w[3..].iter().zip(expected) {
        assert!(
            (got - want).abs() <= 0.005 * want,
            "frequency {got} vs {want}"
        );
    }
}
