//! The controller's design and start-up: the LQR gains come from the design
//! configuration and not from the measured state, the default configuration gives the
//! design the FMU always had (these on `flexrobot_control` directly: no loop), the
//! actuator limit, and the re-anchoring of the hybrid trajectory under masters that feed
//! zeros or stale values at the start (these on the two FMUs through the engine,
//! `spacerobot_study::study`).

use cosim::Value;
use flexrobot::State;
use flexrobot::state::initial_state;
use flexrobot::{Params, Robot};
use flexrobot_control::controller::{Controller, Mode};
use flexrobot_control::gains::{ControllerError, ControllerGains};
use flexrobot_control::lqr_design::{DesignConfiguration, LqrGains};
use spacerobot_study::study::{Coupling, Loop, Metrics, RECORDED, Scenario};

mod common;
use common::engine;

fn design(gains: ControllerGains, c: &DesignConfiguration) -> Result<Controller, ControllerError> {
    Controller::new(Mode::Ifsm, Robot::new(Params::default()).unwrap(), gains, c)
}

/// FNV-1a over the bit patterns of every entry (column-major) of K_s then K_f.
fn fingerprint(g: &LqrGains) -> u64 {
    g.ks.iter()
        .chain(g.kf.iter())
        .flat_map(|v| v.to_bits().to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
}

#[test]
fn the_default_configuration_gives_todays_design() {
    // Before the design configuration existed, the FMU designed at the measured state at
    // exit-initialisation: in the paper scenario the plant's start state. The default
    // configuration gives that design bit for bit.
    let paper = ControllerGains::paper_law();
    let g = design(paper, &DesignConfiguration::default())
        .unwrap()
        .lqr_gains();
    let measured = design(paper, &DesignConfiguration::of_state(&initial_state()))
        .unwrap()
        .lqr_gains();
    assert_eq!(fingerprint(&g), fingerprint(&measured));
    // And it is the design of commit 7281cc9 (lqr_problems(.., &initial_state()) solved by
    // care::lqr_gain, its default gains = `paper_law`) to 1e-12: the generated
    // dynamics of the performance work changed the last bits of D and h.
    for (now, then) in [(g.ks[(0, 0)], KS00), (g.kf[(0, 0)], KF00)] {
        assert!(
            (now - then).abs() <= 1e-12 * then.abs(),
            "{now:?} vs {then:?}"
        );
    }
}

#[test]
fn the_design_does_not_depend_on_the_measured_state() {
    // Designed at the state a master that feeds zeros holds, the fast subsystem is not
    // stabilisable (q_b decouples from the joints at q = 0): the old failure.
    let at_zero = design(
        ControllerGains::default(),
        &DesignConfiguration::of_state(&State::zeros()),
    );
    assert!(
        matches!(
            at_zero,
            Err(ControllerError::Lqr {
                which: "fast subsystem",
                ..
            })
        ),
        "{at_zero:?}"
    );
    // The default configuration designs whatever the plant does, and the loop tracks with
    // it from another start configuration too.
    let start = [
        ("q0", 0.3),
        ("q1", 0.5),
        ("q2", 0.6),
        ("qm1", 0.5),
        ("qm2", 0.6),
    ];
    let m = engine()
        .metrics(&Scenario {
            plant: start
                .iter()
                .map(|(n, v)| ((*n).to_owned(), Value::Real(*v)))
                .collect(),
            ..Scenario::default()
        })
        .unwrap();
    assert!(m.tracks(), "{m:?}");
}

/// The column of `name` among [`RECORDED`] in a run of `s`.
fn torque(lp: &mut Loop, s: &Scenario, name: &str) -> Vec<f64> {
    let r = lp.run(s, &[]).unwrap();
    assert!(r.outcome.is_ok(), "{}", r.outcome);
    r.columns[RECORDED.iter().position(|n| *n == name).unwrap()].clone()
}

#[test]
fn tau_max_clamps_every_channel_and_zero_changes_nothing() {
    let mut lp = engine();
    let free = Scenario::default();
    let limited = Scenario::default()
        .with("tau_max0", Value::Real(80.0))
        .with("tau_max_m1", Value::Real(60.0))
        .with("tau_max_m2", Value::Real(5.0));
    let m = lp.metrics(&limited).unwrap();
    assert_eq!(m.max_tau, [80.0, 60.0, 5.0]);
    let tau_m1 = torque(&mut lp, &limited, "tau_m1");
    assert!(tau_m1.iter().any(|t| t.abs() == 60.0));
    // Unlimited by default: the first motor torque is the law's −96.6 N·m.
    let first = torque(&mut lp, &free, "tau_m1")[0];
    assert!((first + 96.6).abs() < 0.1, "{first}");
    assert_eq!(tau_m1[0], -60.0);
    // A limit out of its row's bounds (>= 0, finite) is refused by the FMU when set.
    for bad in [-1.0, f64::INFINITY, f64::NAN] {
        let s = Scenario::default().with("tau_max_m1", Value::Real(bad));
        let message = match lp.run(&s, &[]) {
            Ok(r) => r.outcome.to_string(),
            Err(e) => e.to_string(),
        };
        assert!(message.contains("tau_max_m1"), "{message}");
    }
}

/// The scores under a coupling, with or without re-anchoring.
fn start_up(lp: &mut Loop, coupling: Coupling, reanchor: f64) -> Metrics {
    let s = Scenario {
        coupling,
        ..Scenario::default()
    };
    lp.metrics(&s.with("reanchor", Value::Real(reanchor)))
        .unwrap()
}

/// The peak |τ| of a run.
fn peak_tau(m: &Metrics) -> f64 {
    m.max_tau.iter().copied().fold(0.0, f64::max)
}

#[test]
fn re_anchoring_removes_the_start_up_glitch_of_jacobi_masters() {
    let mut lp = engine();
    // Without it (at the default gains), the loop under FMPy's SSP runner (every connector
    // at zero: the controller initialised on an all-zero state) starts from a hybrid
    // trajectory far off the plant, and diverges.
    let m = start_up(&mut lp, Coupling::JacobiZero, 0.0);
    assert!(peak_tau(&m) > 1e4 && !m.tracks(), "{m:?}");
    // With it, every coupling stays near the Gauss–Seidel loop's torques, and tracks.
    for c in [
        Coupling::PlantFirst,
        Coupling::ControllerFirst,
        Coupling::Jacobi,
        Coupling::JacobiZero,
    ] {
        let m = start_up(&mut lp, c, 0.1);
        assert!(peak_tau(&m) < 200.0 && m.tracks(), "{c:?}: {m:?}");
    }
    // In the Gauss–Seidel loop it never fires: the run is the same bit for bit.
    let anchored = lp.run(&Scenario::default(), &[]).unwrap();
    let never = lp
        .run(&Scenario::default().with("reanchor", Value::Real(0.0)), &[])
        .unwrap();
    assert_eq!(ControllerGains::default().reanchor, 0.1);
    assert_eq!(anchored.columns, never.columns);
}

const KS00: f64 = -23.739056634299835;
const KF00: f64 = -1.010737176581092;
