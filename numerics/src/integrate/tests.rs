//! Tests of the steppers (order, step-size control, failures, configuration).

use super::dormand_prince::{Trial, dp_trial};
use super::*;
use core::fmt;
use nalgebra::{Vector1, Vector2};
use std::cell::Cell;
use std::convert::Infallible;
use std::f64::consts::PI;

type Never = Infallible;

/// y' = λ y.
fn decay(lambda: f64) -> impl FnMut(f64, &Vector1<f64>) -> Result<Vector1<f64>, Never> {
    move |_, y| Ok(*y * lambda)
}

/// x'' = −x as (x, v); exact solution (cos t, −sin t) from (1, 0).
fn oscillator(_t: f64, y: &Vector2<f64>) -> Result<Vector2<f64>, Never> {
    Ok(Vector2::new(y[1], -y[0]))
}

fn dp(rtol: f64, atol: f64) -> Integrator<2> {
    Integrator::new(
        Method::DormandPrince45,
        Tolerances::new(rtol, atol).unwrap(),
    )
    .unwrap()
}

/// Fixed-step DP5 (no error control) via the private trial step.
fn dp_fixed(h: f64, n: usize) -> Vector2<f64> {
    let mut f = oscillator;
    let tol = Tolerances::default();
    let mut y = Vector2::new(1.0, 0.0);
    let mut k1 = oscillator(0.0, &y).unwrap();
    let mut ev = 0;
    for k in 0..n {
        let t = k as f64 * h;
        match dp_trial(&mut f, t, &y, &k1, h, t + h, &tol, &mut ev).unwrap() {
            Trial::Finite { y: y1, k7, .. } => {
                y = y1;
                k1 = k7;
            }
            Trial::NonFinite { .. } => panic!("non-finite"),
        }
    }
    y
}

fn osc_error(y: &Vector2<f64>, t: f64) -> f64 {
    (y - Vector2::new(t.cos(), -t.sin())).norm()
}

#[test]
fn rk4_order_is_four() {
    let t1 = 2.0 * PI;
    let y0 = Vector2::new(1.0, 0.0);
    let errs: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|&h| {
            let mut int = Integrator::<2>::new(Method::Rk4 { h }, Tolerances::default()).unwrap();
            let (y, stats) = int.advance(oscillator, 0.0, &y0, t1).unwrap();
            assert_eq!(stats.steps, (t1 / h).ceil() as u64);
            assert_eq!(stats.evaluations, 4 * stats.steps);
            osc_error(&y, t1)
        })
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.8..4.2).contains(&order),
            "RK4 order {order}, errors {errs:?}"
        );
    }
}

#[test]
fn dp5_order_is_five() {
    let t1 = 2.0 * PI;
    let errs: Vec<f64> = [32usize, 64, 128]
        .iter()
        .map(|&n| osc_error(&dp_fixed(t1 / n as f64, n), t1))
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (4.8..5.3).contains(&order),
            "DP5 order {order}, errors {errs:?}"
        );
    }
}

#[test]
fn dp5_decay_matches_exponential() {
    let mut int = Integrator::<1>::default();
    let (y, stats) = int
        .advance(decay(-1.0), 0.0, &Vector1::new(1.0), 5.0)
        .unwrap();
    let exact = (-5.0f64).exp();
    assert!((y[0] - exact).abs() < 1e-8 * 10.0, "{} vs {exact}", y[0]);
    assert!(stats.steps > 5 && stats.rejected < stats.steps);
}

#[test]
fn global_error_scales_with_rtol() {
    let t1 = 20.0 * PI; // 10 periods
    let y0 = Vector2::new(1.0, 0.0);
    let mut errs = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        let mut int = dp(rtol, 1e-2 * rtol);
        let (y, _) = int.advance(oscillator, 0.0, &y0, t1).unwrap();
        let e = osc_error(&y, t1);
        assert!(e <= 10.0 * rtol, "rtol {rtol}: error {e}");
        errs.push(e);
    }
    // Proportionality: each 100-fold tightening gains a factor ~100.
    for w in errs.windows(2) {
        let gain = w[0] / w[1];
        assert!(
            (50.0..200.0).contains(&gain),
            "gain {gain}, errors {errs:?}"
        );
    }
}

#[test]
fn lands_exactly_on_t1_and_never_beyond() {
    for method in [Method::DormandPrince45, Method::Rk4 { h: 0.07 }] {
        // (0.2, 0.9): 0.2 + (0.9 - 0.2) != 0.9 in floating point.
        let spans = [
            (0.1, 0.3),
            (0.0, 1.0 / 3.0),
            (1e3, 1e3 + 1e-3),
            (0.5, 0.5 + 1e-12),
            (0.2, 0.9),
        ];
        let cases = spans.into_iter().flat_map(|s| [(s, None), (s, Some(1e3))]);
        for ((t0, t1), carried) in cases {
            let max_t = Cell::new(f64::NEG_INFINITY);
            let last_t = Cell::new(f64::NAN);
            let f = |t: f64, y: &Vector1<f64>| -> Result<Vector1<f64>, Never> {
                max_t.set(max_t.get().max(t));
                last_t.set(t);
                Ok(Vector1::new(1.0 + 0.0 * y[0]))
            };
            let mut int = Integrator::<1>::new(method, Tolerances::default()).unwrap();
            // A carried step beyond the span makes DP take a single step.
            int.set_carried_step(carried).unwrap();
            let (y, _) = int.advance(f, t0, &Vector1::new(t0), t1).unwrap();
            assert!(
                max_t.get() <= t1,
                "{method:?}: evaluated at {} > {t1}",
                max_t.get()
            );
            assert_eq!(last_t.get(), t1, "{method:?}: last evaluation not at t1");
            // y' = 1: y(t1) = t1 up to rounding in the sum of steps.
            assert!((y[0] - t1).abs() <= 4.0 * f64::EPSILON * t1.abs());
        }
    }
}

#[test]
fn step_within_one_percent_of_t1_is_stretched() {
    // y' = 1 has zero error estimate: every step is accepted.
    let f = |_t: f64, _y: &Vector1<f64>| -> Result<Vector1<f64>, Never> { Ok(Vector1::new(1.0)) };
    let mut int = Integrator::<1>::default();
    int.set_carried_step(Some(0.1)).unwrap();
    let (_, s) = int.advance(f, 0.0, &Vector1::new(0.0), 0.1005).unwrap();
    assert_eq!(s.steps, 1, "{s:?}");
    int.set_carried_step(Some(0.1)).unwrap();
    let (_, s) = int.advance(f, 0.0, &Vector1::new(0.0), 0.102).unwrap();
    assert_eq!(s.steps, 2, "{s:?}");
}

#[test]
fn rk4_substep_count() {
    let y0 = Vector1::new(1.0);
    let mut int = Integrator::<1>::new(Method::PAPER_RK4, Tolerances::default()).unwrap();
    // A 1 ms communication step: one RK4 step of 1 ms.
    let (_, s) = int.advance(decay(-1.0), 0.0, &y0, 1e-3).unwrap();
    assert_eq!(s.steps, 1);
    // A span that is a multiple of h (with rounding): exactly k steps.
    let (_, s) = int.advance(decay(-1.0), 0.3, &y0, 0.3 + 0.05).unwrap();
    assert_eq!(s.steps, 5);
    let (_, s) = int.advance(decay(-1.0), 0.0, &y0, 0.1).unwrap();
    assert_eq!(s.steps, 10);
    let (_, s) = int.advance(decay(-1.0), 0.0, &y0, 0.1005).unwrap();
    assert_eq!(s.steps, 11);
    // Ten 0.01 s calls reproduce one 0.1 s call (same substeps) up to
    // rounding in the substep times.
    let (y_one, _) = int.advance(decay(-1.0), 0.0, &y0, 0.1).unwrap();
    let mut y = y0;
    for k in 0..10 {
        let (t0, t1) = (k as f64 * 0.01, (k + 1) as f64 * 0.01);
        y = int.advance(decay(-1.0), t0, &y, t1).unwrap().0;
    }
    assert!((y[0] - y_one[0]).abs() < 1e-15, "{} vs {}", y[0], y_one[0]);
}

#[test]
fn deterministic_and_snapshot_restores() {
    let y0 = Vector2::new(1.0, 0.0);
    let mut a = dp(1e-8, 1e-10);
    let mut b = dp(1e-8, 1e-10);
    let ra = a.advance(oscillator, 0.0, &y0, 3.7).unwrap();
    let rb = b.advance(oscillator, 0.0, &y0, 3.7).unwrap();
    assert_eq!(ra.0[0].to_bits(), rb.0[0].to_bits());
    assert_eq!(ra.0[1].to_bits(), rb.0[1].to_bits());
    assert_eq!(ra.1, rb.1);
    assert_eq!(a, b);
    // Snapshot the carried step, advance, restore, advance again.
    let snap = a.carried_step();
    assert!(snap.is_some());
    let r1 = a.advance(oscillator, 3.7, &ra.0, 4.2).unwrap();
    a.set_carried_step(snap).unwrap();
    let r2 = a.advance(oscillator, 3.7, &ra.0, 4.2).unwrap();
    assert_eq!(r1.0.map(f64::to_bits), r2.0.map(f64::to_bits));
    assert_eq!(r1.1, r2.1);
    // A different carried step gives a (slightly) different path.
    a.set_carried_step(Some(snap.unwrap() * 0.37)).unwrap();
    let r3 = a.advance(oscillator, 3.7, &ra.0, 4.2).unwrap();
    assert_ne!(r1.0.map(f64::to_bits), r3.0.map(f64::to_bits));
}

#[test]
fn continuation_consistent_and_reuses_step() {
    let rtol = 1e-8;
    let y0 = Vector2::new(1.0, 0.0);
    let mut one = dp(rtol, 1e-10);
    let (y_one, s_one) = one.advance(oscillator, 0.0, &y0, 1.0).unwrap();
    let mut many = dp(rtol, 1e-10);
    let mut y = y0;
    let mut total = Stats::default();
    for k in 0..10 {
        let (t0, t1) = (k as f64 * 0.1, (k + 1) as f64 * 0.1);
        let (y1, s) = many.advance(oscillator, t0, &y, t1).unwrap();
        y = y1;
        total += s;
    }
    assert!((y - y_one).norm() <= 10.0 * rtol, "{y} vs {y_one}");
    assert!(osc_error(&y, 1.0) <= 10.0 * rtol);
    // Only the first call selects a starting step (one extra evaluation);
    // the others start from the carried step and are rarely rejected.
    assert!(total.rejected <= 2, "{total:?}");
    assert!(s_one.steps >= 1 && total.steps >= 10);
    let per_call_overhead = total.evaluations - 6 * (total.steps + total.rejected);
    assert_eq!(per_call_overhead, 10 + 1, "{total:?}");
}

#[test]
fn carried_fsal_stage_gives_the_same_bits_one_evaluation_cheaper() {
    for method in [Method::DormandPrince45, Method::Rk4 { h: 0.03 }] {
        let mut fresh = Integrator::<2>::new(method, Tolerances::default()).unwrap();
        let mut reusing = fresh.clone();
        let (mut y_fresh, mut y_reusing) = (Vector2::new(1.0, 0.0), Vector2::new(1.0, 0.0));
        let mut dy: Option<Vector2<f64>> = None;
        let (mut n_fresh, mut n_reusing) = (0, 0);
        for k in 0..20 {
            let (t0, t1) = (k as f64 * 0.1, (k + 1) as f64 * 0.1);
            let (y1, s) = fresh.advance(oscillator, t0, &y_fresh, t1).unwrap();
            (y_fresh, n_fresh) = (y1, n_fresh + s.evaluations);
            let a = reusing
                .advance_fsal(oscillator, t0, &y_reusing, dy.as_ref(), t1)
                .unwrap();
            let (y1, dy1) = (a.y, a.dy);
            (y_reusing, n_reusing) = (y1, n_reusing + a.stats.evaluations);
            assert_eq!(y_fresh.map(f64::to_bits), y_reusing.map(f64::to_bits));
            match method {
                Method::DormandPrince45 => {
                    let dy1 = dy1.unwrap();
                    assert_eq!(dy1, oscillator(t1, &y1).unwrap());
                    dy = Some(dy1);
                }
                // RK4 does not evaluate at t1; the caller supplies f(t1, y1) itself.
                Method::Rk4 { .. } => {
                    assert_eq!(dy1, None);
                    dy = Some(oscillator(t1, &y1).unwrap());
                }
            }
        }
        assert_eq!(fresh, reusing);
        assert_eq!(n_fresh - n_reusing, 19, "{method:?}");
    }
}

#[test]
fn short_communication_steps_keep_natural_step() {
    // 1 ms calls on a slow problem: the carried step must not collapse to
    // the communication step (it may exceed it).
    let y0 = Vector2::new(1.0, 0.0);
    let mut int = dp(1e-6, 1e-8);
    let mut y = y0;
    for k in 0..100 {
        let (t0, t1) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3);
        let (y1, s) = int.advance(oscillator, t0, &y, t1).unwrap();
        assert_eq!(s.steps, 1, "call {k}: {s:?}");
        assert_eq!(s.rejected, 0);
        y = y1;
    }
    // Every call is one truncated step; the carried step stays at the
    // untruncated size instead of being capped at 5 × 1 ms.
    let carried = int.carried_step().unwrap();
    assert!(carried > 6e-3, "carried step {carried}");
    assert!(osc_error(&y, 0.1) < 1e-8);
}

#[test]
fn stiffish_decay_with_rejections() {
    // y' = −λ (y − cos t), λ = 1e5: stability-limited steps, where the
    // controller keeps probing beyond the stability boundary.
    let lambda = 1e5;
    let f = |t: f64, y: &Vector1<f64>| -> Result<Vector1<f64>, Never> {
        Ok(Vector1::new(-lambda * (y[0] - t.cos())))
    };
    let mut int = Integrator::<1>::default();
    let (y, stats) = int.advance(f, 0.0, &Vector1::new(2.0), 1.0).unwrap();
    // Slow manifold y ≈ (λ² cos t + λ sin t)/(λ² + 1).
    let t: f64 = 1.0;
    let exact = (lambda * lambda * t.cos() + lambda * t.sin()) / (lambda * lambda + 1.0);
    assert!((y[0] - exact).abs() < 1e-7, "{} vs {exact}", y[0]);
    assert!(stats.rejected > 1000, "{stats:?}");
    assert!(stats.steps > 10_000, "{stats:?}");
}

#[derive(Debug, PartialEq)]
struct ModelFailure(u32);
impl fmt::Display for ModelFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "singular mass matrix (call {})", self.0)
    }
}
impl std::error::Error for ModelFailure {}

#[test]
fn rhs_error_propagates_and_state_unchanged() {
    for method in [Method::DormandPrince45, Method::Rk4 { h: 0.01 }] {
        let mut calls = 0;
        let f = |_t: f64, y: &Vector1<f64>| {
            calls += 1;
            if calls == 17 {
                Err(ModelFailure(calls))
            } else {
                Ok(-*y)
            }
        };
        let mut int = Integrator::<1>::new(method, Tolerances::default()).unwrap();
        int.set_carried_step(Some(0.01)).unwrap();
        let before = int.clone();
        let err = int.advance(f, 0.0, &Vector1::new(1.0), 1.0).unwrap_err();
        assert_eq!(err, IntegrateError::Rhs(ModelFailure(17)));
        assert_eq!(int, before);
        assert_eq!(
            err.to_string(),
            "right-hand side failed: singular mass matrix (call 17)"
        );
        let src = std::error::Error::source(&err).unwrap();
        assert_eq!(src.to_string(), "singular mass matrix (call 17)");
    }
}

#[test]
fn blow_up_underflows() {
    // y' = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1.
    let f = |_t: f64, y: &Vector1<f64>| -> Result<Vector1<f64>, Never> {
        Ok(Vector1::new(y[0] * y[0]))
    };
    let mut int = Integrator::<1>::default();
    match int.advance(f, 0.0, &Vector1::new(1.0), 2.0) {
        Err(e @ IntegrateError::StepSizeUnderflow { t, h }) => {
            // The numerical blow-up time differs from 1 by about the
            // tolerance.
            assert!((t - 1.0).abs() < 1e-6, "t = {t}");
            assert!(h < DEFAULT_H_MIN.max(10.0 * f64::EPSILON), "h = {h}");
            let msg = e.to_string();
            assert!(msg.starts_with("step size ") && msg.contains(" s underflowed at t = "));
        }
        other => panic!("expected underflow, got {other:?}"),
    }
    assert_eq!(int.carried_step(), None);
}

#[test]
fn singular_rhs_fails_near_singularity() {
    // y' = 1/(1 − t): derivative singular at t = 1. Either failure mode is
    // acceptable (a stage may hit t == 1 exactly and give infinity), but
    // the call must fail just before t = 1, never return Ok.
    let f = |t: f64, _y: &Vector1<f64>| -> Result<Vector1<f64>, Never> {
        Ok(Vector1::new(1.0 / (1.0 - t)))
    };
    let mut int = Integrator::<1>::default();
    match int.advance(f, 0.0, &Vector1::new(0.0), 2.0) {
        Err(IntegrateError::StepSizeUnderflow { t, .. })
        | Err(IntegrateError::NonFinite { t, .. }) => {
            assert!((1.0 - 1e-6..=1.0).contains(&t), "t = {t}");
        }
        other => panic!("expected failure near t = 1, got {other:?}"),
    }
}

#[test]
fn non_finite_detection() {
    // NaN in y0.
    let mut int = Integrator::<2>::default();
    let err = int
        .advance(oscillator, 0.5, &Vector2::new(1.0, f64::NAN), 1.0)
        .unwrap_err();
    assert_eq!(err, IntegrateError::NonFinite { t: 0.5, index: 1 });
    // NaN derivative at the start.
    let nan_rhs = |_t: f64, y: &Vector2<f64>| -> Result<Vector2<f64>, Never> {
        Ok(Vector2::new(y[1], f64::NAN))
    };
    for method in [Method::DormandPrince45, Method::Rk4 { h: 0.01 }] {
        let mut int = Integrator::<2>::new(method, Tolerances::default()).unwrap();
        let err = int
            .advance(nan_rhs, 0.0, &Vector2::new(1.0, 0.0), 1.0)
            .unwrap_err();
        assert_eq!(err, IntegrateError::NonFinite { t: 0.0, index: 1 });
        assert!(err.to_string().contains("component 1"));
    }
    // The model becomes undefined (NaN) for t > 0.5.
    let cliff = |t: f64, y: &Vector2<f64>| -> Result<Vector2<f64>, Never> {
        let v = if t > 0.5 { f64::NAN } else { -y[0] };
        Ok(Vector2::new(y[1], v))
    };
    let mut int = Integrator::<2>::default();
    match int.advance(cliff, 0.0, &Vector2::new(1.0, 0.0), 1.0) {
        Err(IntegrateError::NonFinite { t, index }) => {
            assert_eq!(index, 1);
            assert!(t > 0.5 && t < 0.5 + 1e-9, "t = {t}");
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // RK4 reports the stage time.
    let mut int = Integrator::<2>::new(Method::Rk4 { h: 0.1 }, Tolerances::default()).unwrap();
    match int.advance(cliff, 0.0, &Vector2::new(1.0, 0.0), 1.0) {
        Err(IntegrateError::NonFinite { t, index: 1 }) => {
            assert!((t - 0.55).abs() < 1e-12, "t = {t}");
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // Overflow of the state to infinity (y' = y², RK4 with a huge step).
    let square = |_t: f64, y: &Vector1<f64>| -> Result<Vector1<f64>, Never> {
        Ok(Vector1::new(y[0] * y[0]))
    };
    let mut int = Integrator::<1>::new(Method::Rk4 { h: 1.0 }, Tolerances::default()).unwrap();
    let r = int.advance(square, 0.0, &Vector1::new(1e100), 1.0);
    assert!(
        matches!(r, Err(IntegrateError::NonFinite { index: 0, .. })),
        "{r:?}"
    );
}

#[test]
fn too_many_steps() {
    let mut int = dp(1e-10, 1e-12).with_max_steps(20).unwrap();
    let err = int
        .advance(oscillator, 0.0, &Vector2::new(1.0, 0.0), 100.0)
        .unwrap_err();
    match err {
        IntegrateError::TooManySteps { t } => assert!(t > 0.0 && t < 100.0),
        other => panic!("{other:?}"),
    }
    let mut rk = Integrator::<2>::new(Method::Rk4 { h: 0.01 }, Tolerances::default())
        .unwrap()
        .with_max_steps(99)
        .unwrap();
    assert!(
        rk.advance(oscillator, 0.0, &Vector2::new(1.0, 0.0), 0.99)
            .is_ok()
    );
    assert_eq!(
        rk.advance(oscillator, 0.0, &Vector2::new(1.0, 0.0), 1.0),
        Err(IntegrateError::TooManySteps { t: 0.0 })
    );
}

#[test]
fn span_validation_and_empty_span() {
    let mut int = Integrator::<2>::default();
    let y0 = Vector2::new(1.0, 0.0);
    assert_eq!(
        int.advance(oscillator, 1.0, &y0, 0.5),
        Err(IntegrateError::InvalidSpan { t0: 1.0, t1: 0.5 })
    );
    assert!(matches!(
        int.advance(oscillator, 0.0, &y0, f64::INFINITY),
        Err(IntegrateError::InvalidSpan { .. })
    ));
    let mut calls = 0;
    let (y, s) = int
        .advance(
            |t, y| {
                calls += 1;
                oscillator(t, y)
            },
            2.0,
            &y0,
            2.0,
        )
        .unwrap();
    assert_eq!((y, s, calls), (y0, Stats::default(), 0));
}

#[test]
fn config_validation() {
    assert!(Tolerances::new(1e-8, 1e-10).is_ok());
    assert_eq!(
        Tolerances::new(1e-15, 1e-10),
        Err(ConfigError::InvalidRtol(1e-15))
    );
    assert!(matches!(
        Tolerances::new(f64::NAN, 1e-10),
        Err(ConfigError::InvalidRtol(_))
    ));
    assert_eq!(
        Tolerances::new(1e-8, 0.0),
        Err(ConfigError::InvalidAtol(0.0))
    );
    assert_eq!(
        Tolerances::new(1e-8, f64::INFINITY),
        Err(ConfigError::InvalidAtol(f64::INFINITY))
    );
    assert_eq!(
        Integrator::<3>::new(Method::Rk4 { h: -0.01 }, Tolerances::default()),
        Err(ConfigError::InvalidRk4Step(-0.01))
    );
    assert!(Integrator::<3>::default().with_h_min(0.0).is_err());
    assert!(Integrator::<3>::default().with_max_steps(0).is_err());
    let mut int = Integrator::<3>::default();
    assert!(int.set_carried_step(Some(f64::NAN)).is_err());
    assert!(int.set_carried_step(Some(-1.0)).is_err());
    assert_eq!(int.carried_step(), None);
    int.set_carried_step(Some(1e-3)).unwrap();
    assert_eq!(int.carried_step(), Some(1e-3));
    let d = Tolerances::default();
    assert_eq!((d.rtol(), d.atol()), (1e-8, 1e-10));
    assert_eq!(Method::default(), Method::DormandPrince45);
    assert!(
        ConfigError::InvalidRtol(0.0)
            .to_string()
            .contains("relative tolerance")
    );
}

#[test]
fn error_messages() {
    let e: IntegrateError<Never> = IntegrateError::StepSizeUnderflow {
        t: 2.75,
        h: 1.2e-15,
    };
    assert_eq!(
        e.to_string(),
        "step size 1.200e-15 s underflowed at t = 2.75 s"
    );
    let e: IntegrateError<Never> = IntegrateError::TooManySteps { t: 2.5 };
    assert_eq!(
        e.to_string(),
        "maximum number of steps exceeded at t = 2.5 s"
    );
}

#[test]
fn dimension_twenty_compiles_and_runs() {
    // Twenty decoupled oscillators with different frequencies.
    let f = |_t: f64, y: &SVector<f64, 20>| -> Result<SVector<f64, 20>, Never> {
        Ok(SVector::from_fn(|i, _| {
            let w = 1.0 + (i / 2) as f64;
            if i % 2 == 0 {
                y[i + 1]
            } else {
                -w * w * y[i - 1]
            }
        }))
    };
    let y0 = SVector::<f64, 20>::from_fn(|i, _| if i % 2 == 0 { 1.0 } else { 0.0 });
    let mut int = Integrator::<20>::default();
    let (y, _) = int.advance(f, 0.0, &y0, 1.0).unwrap();
    for j in 0..10 {
        let w = 1.0 + j as f64;
        assert!((y[2 * j] - w.cos()).abs() < 1e-7, "component {j}");
    }
}
