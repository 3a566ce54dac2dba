//! The default controller against the paper's reachable claims (Sec. 5) and against a
//! wrong nominal model: lengths within ±2 % (measured on a real robot), the other 11
//! parameters within ±20 % (estimated), drawn by `cosim::sampling` on the controller FMU's
//! nominal_* parameters, every run on the two FMUs through the engine
//! (`spacerobot_study::study`). docs/CONTROLLER.md ("Robustness to the nominal model") and
//! docs/RESULTS.md ("Drawn nominal models through the FMUs") hold the numbers on 1000 draws.

use cosim::Value;
use cosim::sampling::Sampler;
use flexrobot::params::SPECS;
use spacerobot_study::study::{Loop, Metrics, Scenario};

mod common;
use common::engine;

/// nominal_`name` at `factor` × its default (the plant's value).
fn one_scaled(name: &str, factor: f64) -> Vec<(String, f64)> {
    let p = SPECS.iter().find(|s| s.name == name).unwrap();
    vec![(format!("nominal_{name}"), p.default * factor)]
}

fn with_nominal(lp: &mut Loop, nominal: Vec<(String, f64)>, gains: &[(&str, f64)]) -> Metrics {
    let mut s = Scenario {
        nominal,
        ..Scenario::default()
    };
    for (name, v) in gains {
        s = s.with(name, Value::Real(*v));
    }
    lp.metrics(&s).unwrap()
}

#[test]
fn the_defaults_meet_the_paper_bounds_at_the_nominal_model() {
    let m = engine().metrics(&Scenario::default()).unwrap();
    // The measured late |e|, max |q_b| and max |τ|: docs/RESULTS.md (claims table, rows 10
    // and 12; "Initial torques and peaks").
    assert!(m.tracks(), "{m:?}");
    assert!(m.late_error() < 0.016, "{m:?}"); // the paper's 0.0199 rad with a margin
    assert!(m.max_qb < 0.0146, "{m:?}"); // the paper's 0.015 m with a margin
    assert!(m.max_tau.iter().all(|t| *t < 120.0), "{m:?}");
}

#[test]
fn the_defaults_track_on_most_nominal_models_of_the_goal_set() {
    // 100 draws of seed 0: the first tenth of the 1000 whose share that tracks is in
    // docs/CONTROLLER.md ("Robustness to the nominal model", the defaults on the goal set).
    let mut lp = engine();
    let sampler = Sampler::new(lp.controller(), "nominal_", 0.2, &[("m".into(), 0.02)]).unwrap();
    assert_eq!(sampler.parameters().len(), SPECS.len());
    let tracks = (0..100)
        .filter(|i| with_nominal(&mut lp, sampler.draw(0, *i, 0).values, &[]).tracks())
        .count();
    assert!(tracks >= 90, "{tracks} of 100 track");
}

#[test]
fn the_robust_elastic_compensation_is_what_lets_a_stiff_link_or_a_soft_joint_model_track() {
    let paper_c1 = [("elastic_compensation", 1.0)];
    let never_reanchored = [("elastic_compensation", 1.0), ("reanchor", 0.0)];
    let mut lp = engine();
    for (name, factor) in [("EI2", 1.2), ("km2", 0.8)] {
        let nominal = one_scaled(name, factor);
        let robust = with_nominal(&mut lp, nominal.clone(), &[]);
        assert!(robust.tracks(), "{name} x{factor}: {robust:?}");
        // With the paper's c1 (κ = 1) and the same gains the loop is unstable: it diverges,
        // or, re-anchored, stays bounded without tracking (docs/CONTROLLER.md, the robust
        // elastic compensation).
        let paper = with_nominal(&mut lp, nominal.clone(), &paper_c1);
        assert!(
            !paper.tracks() && paper.late_error() > 0.1,
            "{name}: {paper:?}"
        );
        let paper = with_nominal(&mut lp, nominal, &never_reanchored);
        assert!(paper.diverged_at().is_some(), "{name}: {}", paper.end());
    }
}
