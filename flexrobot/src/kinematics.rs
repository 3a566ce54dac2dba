//! Kinematics of the links as "generalised particles" (paper Eq. (1)–(5)).
//!
//! A point at abscissa s of link k, relative to the base centre of mass r0, is
//!
//! ```text
//! u1(s) = (l0 + q_b) e0 + s e1 + v1(s) n1
//! u2(s) = (l0 + q_b) e0 + l1 e1 + s e2 + v2(s) n2,      v_k(s) = Σ_j φ_kj(s) δ_kj
//! ```
//!
//! with e_k = (cos θ_k, sin θ_k), n_k = e_k rotated by +90°, θ0 = q0, θ1 = q0 + q1,
//! θ2 = q0 + q1 + q2 (q1, q2 relative joint angles). Each u_k is a combination
//! Σ_a f_a(s) g_a(x) of the shape functions f = [1, s, φ_k1, φ_k2] with vectors g_a
//! that depend on the coordinates only. The kinetic energy of link k is therefore
//! ½ Σ_ab M_ab ġ_a·ġ_b with the constant modal integrals M_ab = ρ_k ∫ f_a f_b ds
//! ([`LinkIntegrals`]), which makes D and h exact (no quadrature).
//!
//! For each g_a this module gives its Jacobian G_a = ∂g_a/∂x (2×8) and the velocity-
//! product acceleration Ġ_a ẋ (the part of g̈_a that does not contain ẍ).

use crate::state::{DELTA, N_X, Q0, Q1, Q2, QB};
use nalgebra::{SMatrix, SVector, Vector2};
use std::f64::consts::PI;

/// Number of shape functions per link: 1, s, φ_k1, φ_k2.
pub const N_SHAPES: usize = 4;

/// A vector g(x) with its Jacobian and velocity-product acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kin {
    /// g(x).
    pub pos: Vector2<f64>,
    /// ∂g/∂x (2×8).
    pub jac: SMatrix<f64, 2, N_X>,
    /// Ġ ẋ = g̈ − G ẍ.
    pub acc: Vector2<f64>,
}

impl std::ops::Add for Kin {
    type Output = Kin;
    fn add(self, o: Kin) -> Kin {
        Kin {
            pos: self.pos + o.pos,
            jac: self.jac + o.jac,
            acc: self.acc + o.acc,
        }
    }
}

/// An absolute angle θ = Σ of some coordinates, with its rate.
#[derive(Clone, Copy, Debug)]
struct Angle {
    theta: f64,
    rate: f64,
    /// ∂θ/∂x.
    grad: SVector<f64, N_X>,
}

impl Angle {
    /// θ_k = q0 + … + q_k (k = 0, 1, 2).
    fn link(k: usize, x: &SVector<f64, N_X>, x_dot: &SVector<f64, N_X>) -> Self {
        let idx = &[Q0, Q1, Q2][..=k];
        let mut grad = SVector::zeros();
        idx.iter().for_each(|&i| grad[i] = 1.0);
        Self {
            theta: idx.iter().map(|&i| x[i]).sum(),
            rate: idx.iter().map(|&i| x_dot[i]).sum(),
            grad,
        }
    }
}

/// Direction of a term: along e(θ) or along n(θ) = e(θ + π/2).
#[derive(Clone, Copy, Debug)]
enum Dir {
    E,
    N,
}

/// The term c · u(θ) where c = c0 + x[i] (or the constant c0 when `i` is `None`) and
/// u = e or n. With u' = du/dθ (e' = n, n' = −e) and c linear in x:
/// ∂/∂x = u ∂c/∂x + c u' ∂θ/∂x,  Ġẋ = 2 ċ θ̇ u' − c θ̇² u.
fn term(
    c0: f64,
    i: Option<usize>,
    x: &SVector<f64, N_X>,
    x_dot: &SVector<f64, N_X>,
    a: &Angle,
    dir: Dir,
) -> Kin {
    let (s, co) = a.theta.sin_cos();
    let e = Vector2::new(co, s);
    let n = Vector2::new(-s, co);
    let (u, du) = match dir {
        Dir::E => (e, n),
        Dir::N => (n, -e),
    };
    let (c, cd) = match i {
        Some(i) => (c0 + x[i], x_dot[i]),
        None => (c0, 0.0),
    };
    let mut jac = (du * c) * a.grad.transpose();
    if let Some(i) = i {
        jac.set_column(i, &(jac.column(i) + u));
    }
    Kin {
        pos: u * c,
        jac,
        acc: du * (2.0 * cd * a.rate) - u * (c * a.rate * a.rate),
    }
}

/// The vectors g_a (a = 0..4, for f = 1, s, φ_k1, φ_k2) of link k (0 or 1).
pub fn link_vectors(
    k: usize,
    l0: f64,
    l1: f64,
    x: &SVector<f64, N_X>,
    x_dot: &SVector<f64, N_X>,
) -> [Kin; N_SHAPES] {
    let th0 = Angle::link(0, x, x_dot);
    let th = Angle::link(k + 1, x, x_dot);
    let base = term(l0, Some(QB), x, x_dot, &th0, Dir::E);
    let hinge = if k == 0 {
        base
    } else {
        base + term(l1, None, x, x_dot, &Angle::link(1, x, x_dot), Dir::E)
    };
    let d = DELTA + 2 * k;
    [
        hinge,
        term(1.0, None, x, x_dot, &th, Dir::E),
        term(0.0, Some(d), x, x_dot, &th, Dir::N),
        term(0.0, Some(d + 1), x, x_dot, &th, Dir::N),
    ]
}

/// The constant modal integrals of one link (ρ, l), for f = [1, s, sin(πs/l), sin(2πs/l)].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkIntegrals {
    /// M_ab = ρ ∫₀ˡ f_a f_b ds.
    pub mass: SMatrix<f64, N_SHAPES, N_SHAPES>,
    /// m_a = ρ ∫₀ˡ f_a ds (first moments; m_0 is the link mass).
    pub moment: SVector<f64, N_SHAPES>,
}

impl LinkIntegrals {
    /// Closed-form integrals: ∫φ_j = l(1 − (−1)ʲ)/(jπ), ∫sφ_j = (−1)ʲ⁺¹ l²/(jπ),
    /// ∫φ_iφ_j = δ_ij l/2.
    pub fn new(rho: f64, l: f64) -> Self {
        let sign = |j: i32| if j % 2 == 0 { 1.0 } else { -1.0 }; // (−1)^j
        let int_phi = |j: i32| l * (1.0 - sign(j)) / (j as f64 * PI);
        let int_s_phi = |j: i32| -sign(j) * l * l / (j as f64 * PI);
        let moment = SVector::<f64, N_SHAPES>::new(l, l * l / 2.0, int_phi(1), int_phi(2));
        let mut mass = SMatrix::<f64, N_SHAPES, N_SHAPES>::zeros();
        mass[(0, 0)] = l;
        mass[(0, 1)] = l * l / 2.0;
        mass[(1, 1)] = l * l * l / 3.0;
        for j in 1..=2 {
            let a = 1 + j as usize;
            mass[(0, a)] = int_phi(j);
            mass[(1, a)] = int_s_phi(j);
            mass[(a, a)] = l / 2.0;
        }
        let mass = SMatrix::from_fn(|i, j| if i <= j { mass[(i, j)] } else { mass[(j, i)] });
        Self {
            mass: mass * rho,
            moment: moment * rho,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_modes_are_orthogonal_and_the_second_has_no_net_moment() {
        // The generated D and h (tools/codegen) rely on these exact zeros and on m_a = M_0a.
        for (rho, l) in [(3.5, 1.5), (1.1, 1.5), (2.1, 1.1)] {
            let li = LinkIntegrals::new(rho, l);
            assert_eq!(
                (li.mass[(2, 3)], li.mass[(3, 2)], li.moment[3]),
                (0.0, 0.0, 0.0)
            );
            assert_eq!(li.mass.row(0).transpose(), li.moment);
        }
    }
}
