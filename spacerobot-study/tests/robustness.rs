//! The default controller against the paper's reachable claims (Sec. 5) and against a
//! wrong nominal model: lengths within ±2 % (measured on a real robot), the other 11
//! parameters within ±20 % (estimated), drawn by `spacerobot_study::uncertainty`.
//! docs/CONTROLLER.md ("Robustness to the nominal model") and docs/RESULTS.md ("Drawn
//! nominal models through the FMUs") hold the numbers on 1000 draws.

use flexrobot::Params;
use flexrobot::params::SPECS;
use flexrobot_control::gains::ControllerGains;
use spacerobot_study::scenario::{Metrics, Scenario};
use spacerobot_study::uncertainty;
use spacerobot_study::uncertainty::{Spread, factors, scaled};

fn with_nominal(nominal: Params, gains: ControllerGains) -> Metrics {
    Scenario {
        nominal,
        gains,
        ..Scenario::default()
    }
    .metrics()
    .unwrap()
}

fn one_scaled(name: &str, factor: f64) -> Params {
    let mut f = [1.0; flexrobot::params::N_PARAMS];
    f[SPECS.iter().position(|s| s.name == name).unwrap()] = factor;
    uncertainty::scaled(&Params::default(), &f)
}

#[test]
fn the_defaults_meet_the_paper_bounds_at_the_nominal_model() {
    let m = Scenario::default().metrics().unwrap();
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
    let tracks = (0..100)
        .filter(|i| {
            let nominal = scaled(&Params::default(), &factors(0, *i, &Spread::GOAL));
            with_nominal(nominal, ControllerGains::default()).tracks()
        })
        .count();
    assert!(tracks >= 90, "{tracks} of 100 track");
}

#[test]
fn the_robust_elastic_compensation_is_what_lets_a_stiff_link_or_a_soft_joint_model_track() {
    let paper_c1 = ControllerGains {
        elastic_compensation: 1.0,
        ..ControllerGains::default()
    };
    let never_reanchored = ControllerGains {
        reanchor: 0.0,
        ..paper_c1
    };
    for (name, factor) in [("EI2", 1.2), ("km2", 0.8)] {
        let nominal = one_scaled(name, factor);
        let robust = with_nominal(nominal, ControllerGains::default());
        assert!(robust.tracks(), "{name} x{factor}: {robust:?}");
        // With the paper's c1 (κ = 1) and the same gains the loop is unstable: it diverges,
        // or, re-anchored, stays bounded without tracking (docs/CONTROLLER.md, the robust
        // elastic compensation).
        let paper = with_nominal(nominal, paper_c1);
        assert!(
            !paper.tracks() && paper.late_error() > 0.1,
            "{name}: {paper:?}"
        );
        let paper = with_nominal(nominal, never_reanchored);
        assert!(paper.end.diverged_at().is_some(), "{name}: {}", paper.end);
    }
}
