//! The desired trajectory of the rigid coordinates q = [q0, q1, q2] (paper Sec. 5).

use nalgebra::Vector3;
use std::f64::consts::PI;

/// A desired trajectory sample: q_d, q̇_d, q̈_d for [q0, q1, q2].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Desired {
    /// q_d.
    pub q: Vector3<f64>,
    /// q̇_d.
    pub q_dot: Vector3<f64>,
    /// q̈_d.
    pub q_ddot: Vector3<f64>,
}

/// The desired trajectory of Sec. 5: q_d0 = cos(πt/5) − 1, q_d1 = sin(πt/5),
/// q_d2 = cos(πt/5).
pub fn paper_trajectory(t: f64) -> Desired {
    let w = PI / 5.0;
    let (s, c) = (w * t).sin_cos();
    Desired {
        q: Vector3::new(c - 1.0, s, c),
        q_dot: Vector3::new(-w * s, w * c, -w * s),
        q_ddot: Vector3::new(-w * w * c, -w * w * s, -w * w * c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_trajectory_derivatives_are_consistent() {
        let h = 1e-6;
        for t in [0.0, 1.3, 7.7] {
            let (a, b, c) = (
                paper_trajectory(t - h),
                paper_trajectory(t),
                paper_trajectory(t + h),
            );
            assert!(((c.q - a.q) / (2.0 * h) - b.q_dot).norm() < 1e-8);
            assert!(((c.q_dot - a.q_dot) / (2.0 * h) - b.q_ddot).norm() < 1e-8);
        }
        assert_eq!(paper_trajectory(0.0).q, Vector3::new(0.0, 0.0, 1.0));
    }
}
