//! Tests of the Riccati solver: known solutions, random systems, refinement, failures.

use super::*;

/// SplitMix64 with Box–Muller normals: deterministic, dependency-free test data.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
    fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
    fn mat(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.normal())
    }
    fn orthogonal(&mut self, n: usize) -> DMatrix<f64> {
        self.mat(n, n).qr().q()
    }
    /// SPD matrix with eigenvalues log-uniform in [lo, hi].
    fn spd(&mut self, n: usize, lo: f64, hi: f64) -> DMatrix<f64> {
        let u = self.orthogonal(n);
        let d = DMatrix::from_diagonal(&DVector::from_fn(n, |_, _| {
            (lo.ln() + (hi.ln() - lo.ln()) * self.uniform()).exp()
        }));
        symmetrised(&(&u * d * u.transpose()))
    }
}

fn dm(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

/// Solves and checks everything a stabilising solution must satisfy; returns the
/// solution and its relative residual.
fn solve_checked(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> CareSolution {
    let sol = solve_care_with(a, b, q, r, &CareOptions::default())
        .unwrap_or_else(|e| panic!("solve failed: {e}"));
    let res = relative_residual(a, b, q, r, &sol.p);
    assert!(res <= 1e-9, "relative residual {res:e}");
    assert!((res - sol.relative_residual).abs() <= 1e-3 * res.max(1e-300) + 1e-15);
    assert_eq!(sol.p, sol.p.transpose(), "P not symmetric");
    let eig = symmetric_eigenvalues(&sol.p).unwrap();
    assert!(
        eig.min() >= -1e-9 * eig.amax().max(1e-300),
        "P not PSD: {}",
        eig.min()
    );
    let k = Cholesky::new(symmetrised(r))
        .unwrap()
        .solve(&(b.transpose() * &sol.p));
    assert!((&k - &sol.k).norm() <= 1e-12 * k.norm().max(1e-300));
    let alpha = spectral_abscissa(&(a - b * &sol.k)).expect("closed-loop eigenvalues");
    assert!(alpha < 0.0, "closed loop not Hurwitz: {alpha}");
    assert!(lyapunov_stable(&(a - b * &sol.k)));
    sol
}

#[test]
fn scalar_matches_closed_form() {
    for &(a, b, q, r) in &[
        (1.0f64, 1.0f64, 1.0f64, 1.0f64),
        (-2.0, 0.5, 3.0, 0.25),
        (0.0, 2.0, 1e4, 1.0),
        (5.0, 1e-2, 1e-3, 10.0),
        (-1.0, 1.0, 0.0, 1.0),
        (3.0, 1.0, 0.0, 2.0),
    ] {
        // 2aP − b²P²/r + q = 0, stabilising root.
        let exact: f64 = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        let sol = solve_checked(
            &dm(1, 1, &[a]),
            &dm(1, 1, &[b]),
            &dm(1, 1, &[q]),
            &dm(1, 1, &[r]),
        );
        let p = sol.p[(0, 0)];
        assert!(
            (p - exact).abs() <= 1e-13 * exact.abs() + 1e-15,
            "a={a} b={b} q={q} r={r}: P={p} exact={exact}"
        );
        let k_exact = b * exact / r;
        assert!((sol.k[(0, 0)] - k_exact).abs() <= 1e-12 * k_exact.abs() + 1e-15);
    }
}

#[test]
fn double_integrator_matches_analytic_solution() {
    for &(q1, q2, r) in &[
        (1.0, 1.0, 1.0),
        (1e4, 1.0, 1.0),
        (1.0, 1e-4, 1e-2),
        (3.0, 0.0, 7.0),
    ] {
        let a = dm(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = dm(2, 1, &[0.0, 1.0]);
        let q = dm(2, 2, &[q1, 0.0, 0.0, q2]);
        let rr = dm(1, 1, &[r]);
        let p12 = (q1 * r).sqrt();
        let p22 = (r * (q2 + 2.0 * p12)).sqrt();
        let p11 = p12 * p22 / r;
        let exact = dm(2, 2, &[p11, p12, p12, p22]);
        let sol = solve_checked(&a, &b, &q, &rr);
        assert!(
            (&sol.p - &exact).norm() <= 1e-12 * exact.norm(),
            "{} vs {}",
            sol.p,
            exact
        );
        let k_exact = dm(1, 2, &[p12 / r, p22 / r]);
        assert!((&sol.k - k_exact).norm() <= 1e-12 * sol.k.norm());
    }
}

/// Fast subsystem: states [q_b, q̇_b, σ1, σ2, σ̇1, σ̇2], lightly coupled undamped
/// oscillators (500 N/m on 40 kg, 50 N·m/rad on 0.1 kg·m²), two inputs.
fn fast_subsystem(rng: &mut Rng) -> (DMatrix<f64>, DMatrix<f64>) {
    let coupled = |rng: &mut Rng, diag: [f64; 3], eps: f64| {
        let s = symmetrised(&rng.mat(3, 3)) * eps;
        let c = DMatrix::identity(3, 3) + s;
        let d = DMatrix::from_diagonal(&DVector::from_fn(3, |i, _| diag[i].sqrt()));
        symmetrised(&(&d * c * &d))
    };
    let mass = coupled(rng, [40.0, 0.1, 0.1], 0.05);
    let stiff = coupled(rng, [500.0, 50.0, 50.0], 0.05);
    let force = rng.mat(3, 2);
    let minv = mass.clone().try_inverse().unwrap();
    let mk = &minv * stiff;
    let mf = &minv * force;
    // Standard order [q_b, σ1, σ2, q̇_b, σ̇1, σ̇2] → paper order.
    let perm = [0, 3, 1, 2, 4, 5];
    let a_std = DMatrix::from_fn(6, 6, |i, j| {
        if i < 3 {
            if j == i + 3 { 1.0 } else { 0.0 }
        } else if j < 3 {
            -mk[(i - 3, j)]
        } else {
            0.0
        }
    });
    let b_std = DMatrix::from_fn(6, 2, |i, j| if i < 3 { 0.0 } else { mf[(i - 3, j)] });
    let a = DMatrix::from_fn(6, 6, |i, j| a_std[(perm[i], perm[j])]);
    let b = DMatrix::from_fn(6, 2, |i, j| b_std[(perm[i], j)]);
    (a, b)
}

#[test]
fn fast_subsystem_6x6() {
    let mut rng = Rng(0x6666);
    let mut worst: f64 = 0.0;
    for case in 0..20 {
        let (a, b) = fast_subsystem(&mut rng);
        // Open loop: purely imaginary eigenvalues near ±3.5i and ±22i.
        let eig = complex_eigenvalues(&a).unwrap();
        assert!(eig.iter().all(|z| z.re.abs() < 1e-8 * z.im.abs()));
        let mut w: Vec<f64> = eig.iter().map(|z| z.im.abs()).collect();
        w.sort_by(f64::total_cmp);
        assert!(
            (3.0..4.2).contains(&w[0]) && (18.0..27.0).contains(&w[5]),
            "{w:?}"
        );
        let q = match case % 4 {
            0 => DMatrix::identity(6, 6),
            1 => DMatrix::from_diagonal(&DVector::from_row_slice(&[1e4, 1.0, 1e4, 1e4, 1.0, 1.0])),
            2 => {
                DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, 1e-3, 1.0, 1.0, 1e-3, 1e-3]))
            }
            _ => {
                // Rank-deficient weight on positions only: detectable through A.
                let c = DMatrix::from_fn(3, 6, |i, j| if [0, 2, 3][i] == j { 1e2 } else { 0.0 });
                c.transpose() * c
            }
        };
        let r = if case % 2 == 0 {
            DMatrix::identity(2, 2)
        } else {
            rng.spd(2, 1e-3, 1e-1)
        };
        let sol = solve_checked(&a, &b, &q, &r);
        worst = worst.max(sol.relative_residual);
    }
    eprintln!("6x6 worst relative residual {worst:e}");
}

/// Slow subsystem: states [δ (4), e (3), δ̇ (4), ė (3)], modal frequencies up to
/// 220 rad/s and three double integrators, coupled through a 7 × 7 mass matrix.
fn slow_subsystem(rng: &mut Rng) -> (DMatrix<f64>, DMatrix<f64>) {
    let mass = rng.spd(7, 0.5, 5.0);
    let kd = rng.spd(4, 1.0, 1e4);
    let mut stiff = DMatrix::zeros(7, 7);
    stiff.view_mut((0, 0), (4, 4)).copy_from(&kd);
    // Rescale so that the largest natural frequency is 220 rad/s.
    let l = Cholesky::new(mass.clone()).unwrap().l();
    let linv = l.clone().try_inverse().unwrap();
    let w2 = symmetric_eigenvalues(&symmetrised(&(&linv * &stiff * linv.transpose()))).unwrap();
    stiff *= 220.0f64.powi(2) / w2.max();
    let minv = mass.try_inverse().unwrap();
    let mk = &minv * stiff;
    let mf = &minv * rng.mat(7, 3);
    let a = DMatrix::from_fn(14, 14, |i, j| {
        if i < 7 {
            if j == i + 7 { 1.0 } else { 0.0 }
        } else if j < 7 {
            -mk[(i - 7, j)]
        } else {
            0.0
        }
    });
    let b = DMatrix::from_fn(14, 3, |i, j| if i < 7 { 0.0 } else { mf[(i - 7, j)] });
    (a, b)
}

fn slow_weights(small: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let q = DMatrix::from_diagonal(&DVector::from_fn(14, |i, _| match i {
        0..4 => 1e4,
        4..7 => 1.0,
        _ => small,
    }));
    (q, DMatrix::identity(3, 3))
}

#[test]
fn slow_subsystem_14x14() {
    let mut rng = Rng(0x1414);
    let mut worst: f64 = 0.0;
    for case in 0..12 {
        let (a, b) = slow_subsystem(&mut rng);
        let small = [1e-2, 1e-4, 1e-6, 0.0][case % 4];
        let (q, r) = slow_weights(small);
        let sol = solve_checked(&a, &b, &q, &r);
        worst = worst.max(sol.relative_residual);
        // Without balancing the answer must be the same (a robustness check of both).
        let unbalanced = solve_care_with(
            &a,
            &b,
            &q,
            &r,
            &CareOptions {
                balance: false,
                ..CareOptions::default()
            },
        )
        .unwrap();
        assert!((&unbalanced.p - &sol.p).norm() <= 1e-8 * sol.p.norm());
    }
    eprintln!("14x14 worst relative residual {worst:e}");
}

#[test]
fn badly_scaled_units_are_handled() {
    // The 14×14 system with positions in mm-like units (×1e3) and velocities ×1e-2:
    // a state transformation that must carry over to P exactly.
    let mut rng = Rng(0xBAD);
    let (a, b) = slow_subsystem(&mut rng);
    let (q, r) = slow_weights(1e-4);
    let p = solve_checked(&a, &b, &q, &r).p;
    let t = DMatrix::from_diagonal(&DVector::from_fn(14, |i, _| if i < 7 { 1e3 } else { 1e-2 }));
    let tinv = t.clone().try_inverse().unwrap();
    let a2 = &t * &a * &tinv;
    let b2 = &t * &b;
    let q2 = tinv.transpose() * &q * &tinv;
    let p2 = solve_checked(&a2, &b2, &q2, &r).p;
    let p2_back = t.transpose() * p2 * &t;
    assert!((&p2_back - &p).norm() <= 1e-8 * p.norm());
}

#[test]
fn random_stabilisable_systems() {
    let mut rng = Rng(0xC0FFEE);
    let mut worst: f64 = 0.0;
    let mut unstable = 0;
    for case in 0..100 {
        let n = rng.int(1, 12);
        let m = rng.int(1, 4);
        let scale = 10f64.powf(rng.range(-1.0, 2.0));
        let mut a = rng.mat(n, n) * scale;
        // A third shifted right (many unstable modes), a third shifted left so that A is
        // stable, a third as drawn (about half the modes unstable).
        let shift = match case % 3 {
            0 => scale,
            1 => -(spectral_abscissa(&a).unwrap() + 0.1 * scale),
            _ => 0.0,
        };
        for i in 0..n {
            a[(i, i)] += shift;
        }
        let b = rng.mat(n, m) * 10f64.powf(rng.range(-1.0, 1.0));
        let q = match case % 4 {
            0 => rng.spd(n, 1e-2, 1e4),
            1 => {
                let rows = rng.int(1, n);
                let c = rng.mat(rows, n);
                c.transpose() * c
            }
            2 => DMatrix::identity(n, n),
            _ => rng.spd(n, 1.0, 10.0),
        };
        let r = rng.spd(m, 1e-2, 1e2);
        if spectral_abscissa(&a).unwrap() > 0.0 {
            unstable += 1;
        }
        let sol = solve_checked(&a, &b, &q, &r);
        worst = worst.max(sol.relative_residual);
    }
    assert!((40..=80).contains(&unstable), "{unstable} unstable systems");
    eprintln!("random set: worst relative residual {worst:e}, {unstable} open-loop unstable");
}

#[test]
fn stable_system_with_zero_weight_gives_zero() {
    let a = dm(2, 2, &[-1.0, 2.0, 0.0, -3.0]);
    let b = dm(2, 1, &[1.0, 1.0]);
    let sol = solve_checked(&a, &b, &DMatrix::zeros(2, 2), &dm(1, 1, &[1.0]));
    assert!(sol.p.norm() <= 1e-14, "{}", sol.p);
}

fn assert_no_stabilising(res: Result<CareSolution, CareError>) -> String {
    match res {
        Err(CareError::NoStabilisingSolution { reason }) => reason,
        other => panic!("expected NoStabilisingSolution, got {other:?}"),
    }
}

#[test]
fn unstabilisable_systems_are_rejected() {
    let opts = CareOptions::default();
    // Decoupled: mode +1 not reachable from B; the message names the mode.
    let a = dm(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let b = dm(2, 1, &[0.0, 1.0]);
    let r = dm(1, 1, &[1.0]);
    for q in [DMatrix::identity(2, 2), dm(2, 2, &[0.0, 0.0, 0.0, 1.0])] {
        let reason = assert_no_stabilising(solve_care_with(&a, &b, &q, &r, &opts));
        assert!(
            reason.contains("λ = 1 ") && reason.contains("not controllable"),
            "{reason}"
        );
    }
    // Hidden in a random basis, with a complex unstable pair, and larger.
    let mut rng = Rng(0x5AB);
    for _ in 0..10 {
        let n = 6;
        let mut a0 = rng.mat(n, n);
        let mut b0 = rng.mat(n, 2);
        // States 0,1 form an uncontrollable unstable oscillation 0.3 ± 2i.
        for j in 0..n {
            for i in 0..2 {
                if j >= 2 {
                    a0[(i, j)] = 0.0;
                }
            }
        }
        a0[(0, 0)] = 0.3;
        a0[(0, 1)] = 2.0;
        a0[(1, 0)] = -2.0;
        a0[(1, 1)] = 0.3;
        b0[(0, 0)] = 0.0;
        b0[(0, 1)] = 0.0;
        b0[(1, 0)] = 0.0;
        b0[(1, 1)] = 0.0;
        let t = rng.mat(n, n) + DMatrix::identity(n, n) * 3.0;
        let tinv = t.clone().try_inverse().unwrap();
        let a = &t * a0 * &tinv;
        let b = &t * b0;
        let q = rng.spd(n, 0.1, 10.0);
        let r = DMatrix::identity(2, 2);
        let reason = assert_no_stabilising(solve_care_with(&a, &b, &q, &r, &opts));
        assert!(
            reason.contains("λ = 0.3") && reason.contains("not controllable"),
            "{reason}"
        );
    }
}

#[test]
fn unobservable_imaginary_axis_modes_are_rejected() {
    let opts = CareOptions::default();
    let r = dm(1, 1, &[1.0]);
    // Undamped oscillator, controllable, but Q = 0: Hamiltonian eigenvalues ±i.
    let a = dm(2, 2, &[0.0, 1.0, -1.0, 0.0]);
    let b = dm(2, 1, &[0.0, 1.0]);
    let reason = assert_no_stabilising(solve_care_with(&a, &b, &DMatrix::zeros(2, 2), &r, &opts));
    assert!(
        reason.contains("imaginary axis") && reason.contains("1i"),
        "{reason}"
    );
    // Double integrator with Q = 0: Hamiltonian eigenvalue 0 (fourfold).
    let a = dm(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let reason = assert_no_stabilising(solve_care_with(&a, &b, &DMatrix::zeros(2, 2), &r, &opts));
    assert!(reason.contains("imaginary axis"), "{reason}");
    // A decoupled 6×6 fast subsystem with Q weighting only the base states: the joint
    // modes at ±22.4i are controllable but unobserved.
    let mut a = DMatrix::zeros(6, 6);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -500.0 / 40.0;
    for i in [2, 3] {
        a[(i, i + 2)] = 1.0;
        a[(i + 2, i)] = -50.0 / 0.1;
    }
    let b = dm(
        6,
        2,
        &[
            0.0, 0.0, 0.025, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 3.0, -2.0, 10.0,
        ],
    );
    let q = DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]));
    let reason =
        assert_no_stabilising(solve_care_with(&a, &b, &q, &DMatrix::identity(2, 2), &opts));
    assert!(
        reason.contains("imaginary axis") && reason.contains("22.36"),
        "{reason}"
    );
    // The coupled 6×6 fast subsystem with Q = 0 (all open-loop modes on the axis).
    let (a, b) = fast_subsystem(&mut Rng(7));
    let reason = assert_no_stabilising(solve_care_with(
        &a,
        &b,
        &DMatrix::zeros(6, 6),
        &DMatrix::identity(2, 2),
        &opts,
    ));
    assert!(reason.contains("imaginary axis"), "{reason}");
}

#[test]
fn invalid_weights_are_rejected() {
    let a = dm(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = dm(2, 2, &[0.0, 1.0, 1.0, 0.0]);
    let q = DMatrix::identity(2, 2);
    let r_indef = dm(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    assert!(matches!(
        solve_care(&a, &b, &q, &r_indef),
        Err(CareError::RNotPositiveDefinite { .. })
    ));
    let r_sing = dm(2, 2, &[1.0, 1.0, 1.0, 1.0]);
    assert!(matches!(
        solve_care(&a, &b, &q, &r_sing),
        Err(CareError::RNotPositiveDefinite { .. })
    ));
    let r_asym = dm(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    assert!(matches!(
        solve_care(&a, &b, &q, &r_asym),
        Err(CareError::RNotSymmetric { .. })
    ));
    let r = DMatrix::identity(2, 2);
    let q_indef = dm(2, 2, &[1.0, 0.0, 0.0, -1e-3]);
    assert!(matches!(
        solve_care(&a, &b, &q_indef, &r),
        Err(CareError::QNotPositiveSemidefinite { .. })
    ));
    let q_asym = dm(2, 2, &[1.0, 1e-3, 0.0, 1.0]);
    assert!(matches!(
        solve_care(&a, &b, &q_asym, &r),
        Err(CareError::QNotSymmetric { .. })
    ));
    // Rounding-level asymmetry and negativity are accepted.
    let q_ok = dm(2, 2, &[1.0, 1e-17, 0.0, -1e-17]);
    assert!(solve_care(&a, &b, &q_ok, &r).is_ok());
}

#[test]
fn mismatched_dimensions_are_rejected() {
    let a = DMatrix::<f64>::identity(3, 3);
    let b = DMatrix::<f64>::from_element(3, 2, 1.0);
    let q = DMatrix::<f64>::identity(3, 3);
    let r = DMatrix::<f64>::identity(2, 2);
    let which = |res: Result<DMatrix<f64>, CareError>| match res {
        Err(CareError::DimensionMismatch { matrix, .. }) => matrix,
        other => panic!("expected DimensionMismatch, got {other:?}"),
    };
    assert_eq!(which(solve_care(&DMatrix::identity(3, 2), &b, &q, &r)), "A");
    assert_eq!(
        which(solve_care(
            &DMatrix::zeros(0, 0),
            &DMatrix::zeros(0, 1),
            &DMatrix::zeros(0, 0),
            &r
        )),
        "A"
    );
    assert_eq!(
        which(solve_care(&a, &DMatrix::from_element(2, 2, 1.0), &q, &r)),
        "B"
    );
    assert_eq!(
        which(solve_care(
            &a,
            &DMatrix::zeros(3, 0),
            &q,
            &DMatrix::zeros(0, 0)
        )),
        "B"
    );
    assert_eq!(which(solve_care(&a, &b, &DMatrix::identity(2, 2), &r)), "Q");
    assert_eq!(which(solve_care(&a, &b, &q, &DMatrix::identity(3, 3))), "R");
    let msg = solve_care(&a, &b, &q, &DMatrix::identity(3, 3))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("R is 3×3") && msg.contains("2×2"), "{msg}");
    assert!(relative_residual(&a, &b, &q, &DMatrix::identity(3, 3), &q).is_nan());
}

#[test]
fn non_finite_entries_are_rejected() {
    let a = DMatrix::<f64>::identity(2, 2);
    let b = DMatrix::<f64>::identity(2, 2);
    let q = DMatrix::<f64>::identity(2, 2);
    let r = DMatrix::<f64>::identity(2, 2);
    for (idx, name) in ["A", "B", "Q", "R"].iter().enumerate() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut mats = [a.clone(), b.clone(), q.clone(), r.clone()];
            mats[idx][(1, 0)] = bad;
            match solve_care(&mats[0], &mats[1], &mats[2], &mats[3]) {
                Err(CareError::NonFinite {
                    matrix, row, col, ..
                }) => {
                    assert_eq!((matrix, row, col), (*name, 1, 0));
                }
                other => panic!("expected NonFinite for {name}, got {other:?}"),
            }
        }
    }
}

#[test]
fn fixed_size_wrappers_agree_with_dynamic() {
    let (a, b) = fast_subsystem(&mut Rng(42));
    let q = DMatrix::<f64>::identity(6, 6);
    let r = DMatrix::<f64>::identity(2, 2);
    let (k, p) = lqr_gain(&a, &b, &q, &r).unwrap();
    let a_s = SMatrix::<f64, 6, 6>::from_column_slice(a.as_slice());
    let b_s = SMatrix::<f64, 6, 2>::from_column_slice(b.as_slice());
    let q_s = SMatrix::<f64, 6, 6>::identity();
    let r_s = SMatrix::<f64, 2, 2>::identity();
    let (k_s, p_s): (SMatrix<f64, 2, 6>, SMatrix<f64, 6, 6>) =
        lqr_gain_fixed(&a_s, &b_s, &q_s, &r_s).unwrap();
    assert_eq!(k_s.as_slice(), k.as_slice());
    assert_eq!(p_s.as_slice(), p.as_slice());
    assert_eq!(solve_care_fixed(&a_s, &b_s, &q_s, &r_s).unwrap(), p_s);
    assert_eq!(solve_care(&a, &b, &q, &r).unwrap(), p);
}

#[test]
fn residual_detects_wrong_solutions() {
    let a = dm(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = dm(2, 1, &[0.0, 1.0]);
    let q = DMatrix::identity(2, 2);
    let r = dm(1, 1, &[1.0]);
    let s3 = 3f64.sqrt();
    let exact = dm(2, 2, &[s3, 1.0, 1.0, s3]);
    assert!(relative_residual(&a, &b, &q, &r, &exact) < 1e-15);
    let wrong = dm(2, 2, &[s3, 1.0, 1.0, s3 * (1.0 + 1e-6)]);
    assert!(relative_residual(&a, &b, &q, &r, &wrong) > 1e-7);
    // The anti-stabilising solution also satisfies the equation: only the Hurwitz test
    // tells it apart, which is why solve_care checks both.
    let anti = dm(2, 2, &[-s3, 1.0, 1.0, -s3]);
    assert!(relative_residual(&a, &b, &q, &r, &anti) < 1e-15);
    assert!(spectral_abscissa(&(&a - &b * (b.transpose() * &anti))).unwrap() > 0.0);
}

#[test]
fn hurwitz_check_rejects_unstable_and_marginal_matrices() {
    let stable = dm(3, 3, &[-1.0, 5.0, 0.0, -5.0, -1.0, 2.0, 0.0, 0.0, -1e-3]);
    let alpha = check_hurwitz(&stable).unwrap().unwrap();
    assert!((alpha + 1e-3).abs() < 1e-12, "{alpha}");
    assert!(lyapunov_stable(&stable));
    for bad in [
        dm(2, 2, &[-1.0, 0.0, 0.0, 1e-6]),
        dm(2, 2, &[0.0, 1.0, -1.0, 0.0]),
        dm(2, 2, &[0.1, 3.0, -3.0, 0.1]),
        dm(1, 1, &[0.0]),
    ] {
        match check_hurwitz(&bad) {
            Err(CareError::ClosedLoopNotHurwitz {
                max_real_part: Some(re),
            }) => assert!(re >= -1e-12, "{re}"),
            other => panic!("expected ClosedLoopNotHurwitz, got {other:?}"),
        }
        assert!(!lyapunov_stable(&bad), "{bad}");
    }
}

#[test]
fn error_messages_are_readable() {
    let errs = [
        CareError::NoStabilisingSolution {
            reason: "x".to_owned(),
        },
        CareError::InaccurateSolution {
            relative_residual: 1e-3,
            tolerance: 1e-9,
        },
        CareError::ClosedLoopNotHurwitz {
            max_real_part: Some(0.5),
        },
        CareError::ClosedLoopNotHurwitz {
            max_real_part: None,
        },
        CareError::NotConverged {
            method: "m",
            iterations: 3,
        },
    ];
    for e in errs {
        let s = e.to_string();
        assert!(
            s.starts_with("LQR/Riccati equation: ") && s.len() > 40,
            "{s}"
        );
    }
}
