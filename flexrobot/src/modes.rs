//! The natural frequencies of the robot linearised about a configuration: undamped, the
//! motors free, M = blockdiag(D(x), J_m) (Eq. (10)) and K the Hessian of the potential
//! energy (the base spring k_b, the links' modal stiffnesses, the joint springs k_m
//! between each link and its rotor). docs/MODEL.md gives them at the paper's initial
//! configuration; the controller's sampled-data limit is set by the fastest
//! (`flexrobot_control::hold`).

use crate::Robot;
use crate::state::{DELTA, N_DOF, N_X, Q1, QM, Vec8};
use nalgebra::SMatrix;

/// The N_DOF natural frequencies ω \[rad/s\] about the configuration `x` (coordinates of
/// D), ascending; the three rigid modes (the base rotation and each rotor turning with
/// its link) are the zeros. `None` if the mass matrix is not positive definite there.
pub fn natural_frequencies(robot: &Robot, x: &Vec8) -> Option<[f64; N_DOF]> {
    let p = robot.params();
    let mut m = SMatrix::<f64, N_DOF, N_DOF>::zeros();
    m.fixed_view_mut::<N_X, N_X>(0, 0)
        .copy_from(&robot.mass_matrix(x));
    let mut k = SMatrix::<f64, N_DOF, N_DOF>::zeros();
    k[(0, 0)] = p.k_b;
    for (i, kd) in robot.modal_stiffness().iter().enumerate() {
        k[(DELTA + i, DELTA + i)] = *kd;
    }
    for j in 0..2 {
        m[(QM + j, QM + j)] = p.jm[j];
        let (q, qm) = (Q1 + j, QM + j);
        k[(q, q)] += p.km[j];
        k[(qm, qm)] += p.km[j];
        k[(q, qm)] -= p.km[j];
        k[(qm, q)] -= p.km[j];
    }
    let li = m.cholesky()?.l().try_inverse()?;
    let a = li * k * li.transpose();
    let mut w = [0.0; N_DOF];
    for (wi, e) in w
        .iter_mut()
        .zip(a.symmetric_part().symmetric_eigenvalues().iter())
    {
        *wi = e.max(0.0).sqrt();
    }
    w.sort_by(f64::total_cmp);
    Some(w)
}
