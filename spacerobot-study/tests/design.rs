//! The controller's design and start-up: the LQR gains come from the design
//! configuration and not from the measured state, the default configuration gives the
//! design the FMU always had, the actuator limit, and the re-anchoring of the hybrid
//! trajectory under masters that feed zeros or stale values at the start.

use flexrobot::State;
use flexrobot::state::{Q0, initial_state};
use flexrobot::{Params, Robot};
use flexrobot_control::controller::{Controller, Mode};
use flexrobot_control::gains::{ControllerError, ControllerGains};
use flexrobot_control::lqr_design::{DesignConfiguration, LqrGains};
use spacerobot_study::scenario::{Coupling, Scenario};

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
    let mut start = initial_state();
    for (i, q) in [0.3, 0.5, 0.6].into_iter().enumerate() {
        start[Q0 + i] = q;
    }
    start[flexrobot::state::QM] = 0.5;
    start[flexrobot::state::QM + 1] = 0.6;
    let m = Scenario {
        initial: start,
        ..Scenario::default()
    }
    .metrics()
    .unwrap();
    assert!(m.tracks(), "{m:?}");
}

#[test]
fn tau_max_clamps_every_channel_and_zero_changes_nothing() {
    let free = Scenario::default();
    let limited = Scenario {
        gains: ControllerGains {
            tau_max: [80.0, 60.0, 5.0],
            ..ControllerGains::default()
        },
        ..free
    };
    let (mut peak, mut clamped) = ([0.0f64; 3], 0usize);
    limited
        .simulate(|s| {
            let c = &s.command;
            for (p, v) in peak.iter_mut().zip([c.tau0, c.tau_m[0], c.tau_m[1]]) {
                *p = p.max(v.abs());
            }
            clamped += usize::from(c.tau_m[0].abs() == 60.0);
        })
        .unwrap();
    assert_eq!(peak, [80.0, 60.0, 5.0]);
    assert!(clamped > 0);
    // Unlimited by default: the first motor torque is the law's −96.6 N·m.
    let first = |s: &Scenario| {
        let mut t = None;
        s.simulate(|x| {
            t.get_or_insert(x.command.tau_m[0]);
        })
        .unwrap();
        t.unwrap()
    };
    assert!((first(&free) + 96.6).abs() < 0.1, "{}", first(&free));
    assert_eq!(first(&limited), -60.0);
    for bad in [-1.0, f64::INFINITY, f64::NAN] {
        let g = ControllerGains {
            tau_max: [0.0, bad, 0.0],
            ..ControllerGains::default()
        };
        let err = design(g, &DesignConfiguration::default()).unwrap_err();
        assert!(err.to_string().contains("tau_max_m1"), "{err}");
    }
}

/// Peak |τ| over the run and whether it tracks, under a coupling, with or without
/// re-anchoring.
fn start_up(coupling: Coupling, reanchor: f64) -> (f64, bool) {
    let m = Scenario {
        coupling,
        gains: ControllerGains {
            reanchor,
            ..ControllerGains::default()
        },
        ..Scenario::default()
    }
    .metrics()
    .unwrap();
    (m.max_tau.iter().copied().fold(0.0, f64::max), m.tracks())
}

#[test]
fn re_anchoring_removes_the_start_up_glitch_of_jacobi_masters() {
    let zero_connectors = Coupling::Jacobi {
        controller_start: initial_state(),
        zero_connectors: true,
    };
    let controller_first = Coupling::Jacobi {
        controller_start: State::zeros(),
        zero_connectors: false,
    };
    let on_start_values = Coupling::Jacobi {
        controller_start: initial_state(),
        zero_connectors: false,
    };
    // Without it (at the default gains), the loop under FMPy's SSP runner and under the
    // controller-first container starts from a hybrid trajectory 0.5–0.9 rad off the
    // plant, and diverges (at 7.5 s and 0.45 s).
    for c in [zero_connectors, controller_first] {
        let (tau, tracks) = start_up(c, 0.0);
        assert!(tau > 1e4 && !tracks, "{c:?}: {tau} {tracks}");
    }
    // With it, every master stays near the Gauss–Seidel loop's 144 N·m, and tracks.
    for c in [
        Coupling::GaussSeidel,
        zero_connectors,
        controller_first,
        on_start_values,
    ] {
        let (tau, tracks) = start_up(c, 0.1);
        assert!(tau < 200.0 && tracks, "{c:?}: {tau} {tracks}");
    }
    // In the Gauss–Seidel loop it never fires: the run is the same bit for bit.
    let anchored = Scenario::default().metrics().unwrap();
    let never = Scenario {
        gains: ControllerGains {
            reanchor: 0.0,
            ..ControllerGains::default()
        },
        ..Scenario::default()
    }
    .metrics()
    .unwrap();
    assert_eq!(ControllerGains::default().reanchor, 0.1);
    assert_eq!(anchored, never);
}

const KS00: f64 = -23.739056634299835;
const KF00: f64 = -1.010737176581092;
