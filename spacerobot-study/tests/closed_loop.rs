//! The controller closed around the plant in pure Rust (no FMI, `spacerobot_study::scenario`):
//! 1 ms zero-order hold of the command, the plant integrated by Dormand–Prince, the hybrid
//! trajectory by RK4, as the two FMUs do under `python/spacerobot/cosim.py`.

use flexrobot_control::controller::Mode;
use spacerobot_study::scenario::{Metrics, Scenario, TRACKING_THRESHOLD};

fn run(mode: Mode) -> Metrics {
    Scenario {
        mode,
        ..Scenario::default()
    }
    .metrics()
    .unwrap()
}

#[test]
fn ifsm_tracks_and_suppresses_vibration() {
    let m = run(Mode::Ifsm);
    if std::env::var_os("REPORT").is_some() {
        println!("IFSM {m:?}");
    }
    assert!(m.tracks(), "{m:?}");
    // The paper's base vibration bound (Sec. 5), met at the default gains with a margin.
    assert!(m.max_qb <= 0.0146, "{}", m.max_qb);
}

#[test]
fn the_laws_without_vibration_suppression_diverge() {
    for mode in [Mode::IfsmNv, Mode::IsmNv] {
        let m = run(mode);
        assert!(
            m.end.diverged_at().is_some_and(|t| t < 10.0),
            "{mode:?} should diverge: {}",
            m.end
        );
    }
}

#[test]
fn ism_tracks_with_its_boundary_layer() {
    // ISM's own bound is "< 6 s" (Sec. 5); the metric's window starts at 5.6 s, so this is
    // stricter than the paper's claim.
    let m = run(Mode::Ism);
    assert!(m.tracks(), "{m:?}");
    assert!(m.late_error() < TRACKING_THRESHOLD);
}
