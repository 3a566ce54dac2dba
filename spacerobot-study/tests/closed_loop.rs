//! The controller closed around the plant: the two FMUs' built libraries run by the
//! engine (`spacerobot_study::study`), 1 ms zero-order hold, Gauss–Seidel from the plant
//! as under `python/spacerobot/cosim.py`. Build them first: `cargo build --release --lib -p
//! fmu-plant -p fmu-controller`.

use spacerobot_scores::THRESHOLD;
use spacerobot_study::study::{Metrics, Scenario};

mod common;

fn run(mode: &str) -> Metrics {
    common::engine()
        .metrics(&Scenario::default().with_mode(mode))
        .unwrap()
}

#[test]
fn ifsm_tracks_and_suppresses_vibration() {
    let m = run("IFSM");
    if std::env::var_os("REPORT").is_some() {
        println!("IFSM {m:?}");
    }
    assert!(m.tracks(), "{m:?}");
    // The paper's base vibration bound (Sec. 5), met at the default gains with a margin.
    assert!(m.max_qb <= 0.0146, "{}", m.max_qb);
}

#[test]
fn the_laws_without_vibration_suppression_diverge() {
    for mode in ["IFSM_NV", "ISM_NV"] {
        let m = run(mode);
        assert!(
            m.diverged_at().is_some_and(|t| t < 10.0),
            "{mode} should diverge: {}",
            m.end()
        );
    }
}

#[test]
fn ism_tracks_with_its_boundary_layer() {
    // ISM's own bound is "< 6 s" (Sec. 5); the metric's window starts at 5.6 s, so this is
    // stricter than the paper's claim.
    let m = run("ISM");
    assert!(m.tracks(), "{m:?}");
    assert!(m.late_error() < THRESHOLD);
}
