//! Singular-perturbation decomposition (paper Sec. 3, Eq. (12)–(19)) into the slow
//! subsystem (rigid motion q = [q0, q1, q2] and link modes δ) and the fast subsystem
//! (base spring q_b and joint deflections σ).
//!
//! All functions take the *controller's nominal* [`Robot`], never the plant's.

use flexrobot::Robot;
use flexrobot::state::{DELTA, Mat8, Q0, QB, Vec8};
use nalgebra::{Matrix2, Matrix3, Matrix4, SMatrix, Vector3, Vector4};

/// Rigid coordinates q = [q0, q1, q2] and modal coordinates δ, as 3 + 4 blocks of x.
const NQ: usize = 3;

/// The slow subsystem at one configuration (Eq. (17)–(18)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slow {
    /// M = R11 − R12 R22⁻¹ R21, the rigid subsystem's inertia (Eq. (18)).
    pub m: Matrix3<f64>,
    /// C q̇ + c1 = h_q − R12 R22⁻¹ (h_δ + K_δ δ), Eq. (18): only the vector is needed
    /// (the factorisation of h into H ẋ is not unique).
    pub n: Vector3<f64>,
    /// Its elastic part −R12 R22⁻¹ K_δ δ: the links' modal stiffness force as the rigid
    /// coordinates feel it (the part of c1 that a wrong nominal EI_k or l_k gets wrong).
    pub elastic: Vector3<f64>,
    /// R22⁻¹ R21: how rigid accelerations drive the link modes, δ̈ = −R22⁻¹(R21 q̈ + h_δ + K_δ δ).
    pub r22_inv_r21: SMatrix<f64, 4, 3>,
    /// R22⁻¹ K_δ: the link modes' stiffness per modal inertia.
    pub r22_inv_k: Matrix4<f64>,
}

/// (I + K_c)⁻¹ J_m: the motor inertia seen by the slow subsystem through the flexible
/// compensation τ_m = (I + K_c) τ_n − K_c τ (Eq. (12), (14)).
fn reflected_motor_inertia(robot: &Robot, kc: &Matrix2<f64>) -> Option<Matrix2<f64>> {
    let jm = Matrix2::from_diagonal(&robot.params().jm.into());
    (Matrix2::identity() + kc).try_inverse().map(|inv| inv * jm)
}

/// Eq. (17)–(18) on the slow manifold (q_b = 0, q̇_b = 0, σ̈ = 0, so q̈_m = q̈_j) at the
/// configuration x, ẋ (the q_b components are ignored). `None` if R22 or I + K_c is
/// singular (not for valid parameters and a positive definite K_c).
pub fn slow_subsystem(robot: &Robot, kc: &Matrix2<f64>, x: &Vec8, x_dot: &Vec8) -> Option<Slow> {
    let (mut x, mut x_dot) = (*x, *x_dot);
    x[QB] = 0.0;
    x_dot[QB] = 0.0;
    let (d, h) = robot.mass_and_bias(&x, &x_dot);
    // R = D_aa + blockdiag(0, (I + K_c)⁻¹ J_m, 0₄) over a = [q0, q1, q2, δ].
    let mut r = d.fixed_view::<7, 7>(Q0, Q0).into_owned();
    let jr = reflected_motor_inertia(robot, kc)?;
    let mut joint = r.fixed_view_mut::<2, 2>(1, 1);
    joint += jr;
    let r11 = r.fixed_view::<3, 3>(0, 0).into_owned();
    let r12 = r.fixed_view::<3, 4>(0, NQ).into_owned();
    let r21 = r.fixed_view::<4, 3>(NQ, 0).into_owned();
    let r22_inv = r
        .fixed_view::<4, 4>(NQ, NQ)
        .into_owned()
        .cholesky()?
        .inverse();
    // K_δ is diagonal: K_δ δ and R22⁻¹ K_δ scale components and columns.
    let k = Vector4::from(robot.modal_stiffness());
    let delta = x.fixed_rows::<4>(DELTA).into_owned();
    let h_q = h.fixed_rows::<3>(Q0).into_owned();
    let h_d = h.fixed_rows::<4>(DELTA).into_owned();
    let r22_inv_r21 = r22_inv * r21;
    Some(Slow {
        m: r11 - r12 * r22_inv_r21,
        n: h_q - r12 * (r22_inv * (h_d + k.component_mul(&delta))),
        elastic: -(r12 * (r22_inv * k.component_mul(&delta))),
        r22_inv_r21,
        r22_inv_k: Matrix4::from_fn(|i, j| r22_inv[(i, j)] * k[j]),
    })
}

/// The fast subsystem (Eq. (19)) in ordinary time, state q_f = [q_b, q̇_b, σ − σ̄, σ̇]
/// (σ̄ = K_m⁻¹ τ_ns), input τ_nf:
///
/// ```text
/// A_f = [ 0           1  0                 0 ]    B_f = [ 0              ]
///       [ −N̄11 k_b    0  N12 K_m           0 ]          [ 0              ]
///       [ 0           0  0                 I ]          [ 0              ]
///       [ 0           0  −J_m⁻¹(I+K_c)K_m  0 ]          [ J_m⁻¹(I + K_c) ]
/// ```
///
/// with N = D⁻¹ at x (N̄11 its q_b–q_b entry, N12 its q_b–(q1, q2) entries). The fast
/// time scale t_f = t/μ only rescales the LQR weights (docs/PAPER.md).
/// `None` if D is singular.
pub fn fast_subsystem(
    robot: &Robot,
    kc: &Matrix2<f64>,
    x: &Vec8,
) -> Option<(SMatrix<f64, 6, 6>, SMatrix<f64, 6, 2>)> {
    let p = robot.params();
    let n: Mat8 = robot.mass_matrix(x).cholesky()?.inverse();
    let km = Matrix2::from_diagonal(&p.km.into());
    let jm_inv = Matrix2::from_diagonal(&p.jm.map(|j| 1.0 / j).into());
    let drive = jm_inv * (Matrix2::identity() + kc);
    let mut a = SMatrix::<f64, 6, 6>::zeros();
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -n[(QB, QB)] * p.k_b;
    let n12 = nalgebra::RowVector2::new(n[(QB, Q0 + 1)], n[(QB, Q0 + 2)]);
    a.fixed_view_mut::<1, 2>(1, 2).copy_from(&(n12 * km));
    a.fixed_view_mut::<2, 2>(2, 4)
        .copy_from(&Matrix2::identity());
    a.fixed_view_mut::<2, 2>(4, 2).copy_from(&(-drive * km));
    let mut b = SMatrix::<f64, 6, 2>::zeros();
    b.fixed_view_mut::<2, 2>(4, 0).copy_from(&drive);
    Some((a, b))
}

/// The linear slow model for the virtual force (Eq. (39)–(41)), state
/// q_s = [δ, e, δ̇, ė] (14), input F (3). With the generator closed
/// (ë = −K1 ė − K2 e + F, Eq. (40) with G ≈ 0) and δ̈ = −R22⁻¹(K_δ δ + R21 (q̈_d + ë))
/// linearised about the configuration of `slow` (the q̈_d term is the known L_s):
///
/// ```text
/// A_s = [ 0          0            I  0          ]    B_s = [ 0          ]
///       [ 0          0            0  I          ]          [ 0          ]
///       [ −R22⁻¹K_δ  R22⁻¹R21 K2  0  R22⁻¹R21 K1 ]          [ −R22⁻¹R21  ]
///       [ 0          −K2          0  −K1        ]          [ I          ]
/// ```
pub fn virtual_force_system(
    slow: &Slow,
    k1: &Matrix3<f64>,
    k2: &Matrix3<f64>,
) -> (SMatrix<f64, 14, 14>, SMatrix<f64, 14, 3>) {
    let mut a = SMatrix::<f64, 14, 14>::zeros();
    a.fixed_view_mut::<4, 4>(0, 7)
        .copy_from(&Matrix4::identity());
    a.fixed_view_mut::<3, 3>(4, 11)
        .copy_from(&Matrix3::identity());
    a.fixed_view_mut::<4, 4>(7, 0).copy_from(&(-slow.r22_inv_k));
    a.fixed_view_mut::<4, 3>(7, 4)
        .copy_from(&(slow.r22_inv_r21 * k2));
    a.fixed_view_mut::<4, 3>(7, 11)
        .copy_from(&(slow.r22_inv_r21 * k1));
    a.fixed_view_mut::<3, 3>(11, 4).copy_from(&(-k2));
    a.fixed_view_mut::<3, 3>(11, 11).copy_from(&(-k1));
    let mut b = SMatrix::<f64, 14, 3>::zeros();
    b.fixed_view_mut::<4, 3>(7, 0)
        .copy_from(&(-slow.r22_inv_r21));
    b.fixed_view_mut::<3, 3>(11, 0)
        .copy_from(&Matrix3::identity());
    (a, b)
}
