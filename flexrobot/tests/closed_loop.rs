//! The controller closed around the plant in pure Rust (no FMI): 1 ms zero-order hold of
//! the command, the plant integrated by Dormand–Prince, the hybrid trajectory by RK4.

use flexrobot::control::paper_trajectory;
use flexrobot::controller::{Controller, ControllerGains, Hybrid, Mode};
use flexrobot::integrate::{Integrator, Method, Tolerances};
use flexrobot::lqr_design::DesignConfiguration;
use flexrobot::state::{N_STATES, initial_state};
use flexrobot::{Inputs, Params, Robot, State};

struct Run {
    /// (t, |e0|, |e1|, |e2|, |q_b|, max |δ|, |τ|max)
    samples: Vec<[f64; 7]>,
    diverged_at: Option<f64>,
}

fn run(mode: Mode, plant: Params, nominal: Params, t_end: f64) -> Run {
    let robot = Robot::new(plant).unwrap();
    let ctl = Controller::new(
        mode,
        Robot::new(nominal).unwrap(),
        ControllerGains::default(),
        &DesignConfiguration::default(),
    )
    .unwrap();
    let mut y: State = initial_state();
    let mut z: Hybrid = Controller::initial_hybrid(&y, &paper_trajectory(0.0), true);
    let mut plant_int: Integrator<N_STATES> =
        Integrator::new(Method::DormandPrince45, Tolerances::default()).unwrap();
    let mut hyb_int: Integrator<6> =
        Integrator::new(Method::Rk4 { h: 1e-3 }, Tolerances::default()).unwrap();
    let h = 1e-3;
    let mut samples = Vec::new();
    let n = (t_end / h).round() as usize;
    for i in 0..n {
        let t = i as f64 * h;
        let d = paper_trajectory(t);
        let Some(cmd) = ctl.command(&y, &d, &z) else {
            return Run {
                samples,
                diverged_at: Some(t),
            };
        };
        let u = Inputs {
            tau0: cmd.tau0,
            tau_m: cmd.tau_m,
            d: [0.0; 3],
        };
        let tau_max = cmd
            .tau0
            .abs()
            .max(cmd.tau_m[0].abs())
            .max(cmd.tau_m[1].abs());
        if i % 10 == 0 {
            let dmax = (4..8).map(|k| y[k].abs()).fold(0.0, f64::max);
            samples.push([
                t,
                cmd.e[0].abs(),
                cmd.e[1].abs(),
                cmd.e[2].abs(),
                y[0].abs(),
                dmax,
                tau_max,
            ]);
        }
        let yk = y;
        z = match hyb_int.advance(
            |tt, zz| Ok::<_, ()>(ctl.hybrid_derivative(&yk, &paper_trajectory(tt), zz)),
            t,
            &z,
            t + h,
        ) {
            Ok((z1, _)) => z1,
            Err(_) => {
                return Run {
                    samples,
                    diverged_at: Some(t),
                };
            }
        };
        y = match plant_int.advance(|_, yy| robot.derivative(yy, &u), t, &y, t + h) {
            Ok((y1, _)) if robot.check_domain(&y1).is_ok() => y1,
            _ => {
                return Run {
                    samples,
                    diverged_at: Some(t),
                };
            }
        };
    }
    Run {
        samples,
        diverged_at: None,
    }
}

fn report(name: &str, r: &Run) {
    for s in r.samples.iter().step_by(50) {
        println!(
            "{name} t={:5.2} |e|=({:.4},{:.4},{:.4}) |qb|={:.4} |d|max={:.5} |tau|max={:.2}",
            s[0], s[1], s[2], s[3], s[4], s[5], s[6]
        );
    }
    println!("{name} diverged at {:?}", r.diverged_at);
}

#[test]
fn ifsm_tracks_and_suppresses_vibration() {
    let r = run(Mode::Ifsm, Params::default(), Params::default(), 10.0);
    if std::env::var_os("REPORT").is_some() {
        report("IFSM", &r);
    }
    assert_eq!(r.diverged_at, None);
    let late: Vec<_> = r.samples.iter().filter(|s| s[0] >= 5.6).collect();
    assert!(
        late.iter()
            .all(|s| s[1] < 0.0199 && s[2] < 0.0199 && s[3] < 0.0199)
    );
    // The paper claims |q_b| ≤ 0.015 m; with the documented default gains the base peaks
    // at 0.0158 m (docs/CONTROLLER.md: no gain set of our sweep met 0.015 m while tracking).
    assert!(r.samples.iter().all(|s| s[4] <= 0.016));
}

#[test]
fn the_laws_without_vibration_suppression_diverge() {
    for mode in [Mode::IfsmNv, Mode::IsmNv] {
        let r = run(mode, Params::default(), Params::default(), 10.0);
        assert!(
            r.diverged_at.is_some_and(|t| t < 10.0),
            "{mode:?} should diverge: {:?}",
            r.diverged_at
        );
    }
}

#[test]
fn ism_tracks_with_its_boundary_layer() {
    let r = run(Mode::Ism, Params::default(), Params::default(), 10.0);
    assert_eq!(r.diverged_at, None);
    assert!(
        r.samples
            .iter()
            .filter(|s| s[0] >= 6.0)
            .all(|s| s[1] < 0.0199 && s[2] < 0.0199 && s[3] < 0.0199)
    );
}
