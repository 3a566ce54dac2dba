//! `flexrobot-robustness`: the paper's closed-loop scenario (`spacerobot_study::scenario`) on
//! many nominal models, deterministic and fast (no FMI): the reference harness of the
//! controller's robustness study (docs/CONTROLLER.md).
//!
//! ```text
//! flexrobot-robustness single [OPTIONS]          one run, nominal = plant (× --scale)
//! flexrobot-robustness draws  [OPTIONS]          --draws N seeded draws (spacerobot_study::uncertainty)
//! flexrobot-robustness oat    [OPTIONS]          each nominal_* alone at × --factors
//! flexrobot-robustness eig    [OPTIONS]          modes of the loop linearised at rest at --at
//!
//! --mode ifsm|ifsm-nv|ism|ism-nv    the law (default ifsm)
//! --coupling C                      gauss-seidel (the master of
//!                                   python/spacerobot/cosim.py, default); jacobi (step, then
//!                                   copy; connectors start at the outputs after initialisation,
//!                                   the controller initialised on its start values); jacobi-zero
//!                                   (every connector starts at 0: FMPy's SSP runner);
//!                                   controller-first (initialised on zeros: fmucontainer with
//!                                   the controller listed first)
//! --set NAME=VALUE                  a gain by its FMU name (kc1, k1_0, qs_delta_dot, gamma1,
//!                                   exp_m1, elastic_compensation, tau_max0, ...; kc, k1, k2,
//!                                   tau_max set all channels) (repeatable)
//! --scale NAME=FACTOR               multiply one nominal_* (e.g. EI2=1.2) (repeatable)
//! --draws N --seed S                draws 0..N of seed S (default 1000, 0)
//! --lengths X --others X            spreads of l0, l1, l2 and of the other 11 (default 0.02, 0.2)
//! --factors A,B                     oat factors (default 0.8,1.2)
//! --threads N                       worker threads (default 1)
//! --duration T --step H             stop time and communication step (default 10, 1e-3)
//! --at Q0,Q1,Q2 --eps E             eig: rest configuration (default the start one), and
//!                                   the finite-difference step (default 1e-6)
//! --csv PATH                        one row per run (draws, oat)
//! --record PATH                     single: every communication point
//! ```
//!
//! Prints one line per run (single, oat) or a summary (draws): the share that tracks
//! (completed and every |e_i| < 0.0199 rad on 5.6–10 s) and the peaks.
#![forbid(unsafe_code)]

use flexrobot::params::{N_PARAMS, SPECS};
use flexrobot_control::controller::Mode;
use flexrobot_control::gains::ControllerGains;
use flexrobot_control::sliding_mode::OddRatio;
use spacerobot_study::linearisation::{LoopMode, closed_loop_modes};
use spacerobot_study::scenario::{Coupling, Metrics, Sample, Scenario};
use spacerobot_study::uncertainty::{Spread, factors, scaled};
use std::fmt::Write as _;
use std::io::Write as _;

struct Options {
    command: String,
    scenario: Scenario,
    scale: [f64; N_PARAMS],
    draws: u64,
    seed: u64,
    spread: Spread,
    oat_factors: Vec<f64>,
    threads: usize,
    csv: Option<String>,
    record: Option<String>,
    at: [f64; 3],
    eps: f64,
}

fn set_gain(g: &mut ControllerGains, name: &str, v: f64) -> Result<(), String> {
    let f = &mut g.fixed_time;
    let odd = |r: &mut OddRatio, num: bool| {
        let n = v as i32;
        if num { r.num = n } else { r.den = n }
    };
    match name {
        "gamma1" => f.gamma1 = v,
        "beta1" => f.beta1 = v,
        "gamma2" => f.gamma2 = v,
        "beta2" => f.beta2 = v,
        "e_floor" => f.e_floor = v,
        "exp_m1" => odd(&mut f.a1, true),
        "exp_n1" => odd(&mut f.a1, false),
        "exp_p1" => odd(&mut f.a2, true),
        "exp_q1" => odd(&mut f.a2, false),
        "exp_m2" => odd(&mut f.a3, true),
        "exp_n2" => odd(&mut f.a3, false),
        "exp_p2" => odd(&mut f.a4, true),
        "exp_q2" => odd(&mut f.a4, false),
        "lambda" => g.sliding.lambda = v,
        "epsilon" => g.sliding.epsilon = v,
        "boundary_layer" => g.sliding.boundary_layer = v,
        "kc" => g.kc = [v; 2],
        "k1" => g.k1 = [v; 3],
        "k2" => g.k2 = [v; 3],
        "qs_delta" => g.qs[0] = v,
        "qs_e" => g.qs[1] = v,
        "qs_delta_dot" => g.qs[2] = v,
        "qs_e_dot" => g.qs[3] = v,
        "rs" => g.rs = v,
        "qf_qb" => g.qf[0] = v,
        "qf_qb_dot" => g.qf[1] = v,
        "qf_sigma" => g.qf[2] = v,
        "qf_sigma_dot" => g.qf[3] = v,
        "rf" => g.rf = v,
        "elastic_compensation" => g.elastic_compensation = v,
        "tau_max" => g.tau_max = [v; 3],
        "reanchor" => g.reanchor = v,
        _ => {
            let indexed = |prefix: &str, n: usize| {
                name.strip_prefix(prefix)
                    .and_then(|i| i.parse::<usize>().ok())
                    .filter(|i| *i < n)
            };
            if let Some(i) = indexed("kc", 3).filter(|i| *i >= 1) {
                g.kc[i - 1] = v;
            } else if let Some(i) = indexed("k1_", 3) {
                g.k1[i] = v;
            } else if let Some(i) = indexed("k2_", 3) {
                g.k2[i] = v;
            } else if let Some(i) = indexed("tau_max", 3) {
                g.tau_max[i] = v;
            } else {
                return Err(format!("unknown gain {name}"));
            }
        }
    }
    Ok(())
}

fn mode_of(s: &str) -> Result<Mode, String> {
    Ok(match s {
        "ifsm" => Mode::Ifsm,
        "ifsm-nv" => Mode::IfsmNv,
        "ism" => Mode::Ism,
        "ism-nv" => Mode::IsmNv,
        _ => return Err(format!("unknown mode {s}")),
    })
}

fn coupling_of(s: &str) -> Result<Coupling, String> {
    let start = flexrobot::state::initial_state();
    let jacobi = |controller_start, zero_connectors| Coupling::Jacobi {
        controller_start,
        zero_connectors,
    };
    Ok(match s {
        "gauss-seidel" => Coupling::GaussSeidel,
        "jacobi" => jacobi(start, false),
        "jacobi-zero" => jacobi(start, true),
        "controller-first" => jacobi(flexrobot::State::zeros(), false),
        _ => return Err(format!("unknown coupling {s}")),
    })
}

fn param_index(name: &str) -> Result<usize, String> {
    let name = name.strip_prefix("nominal_").unwrap_or(name);
    SPECS
        .iter()
        .position(|s| s.name == name)
        .ok_or_else(|| format!("unknown parameter {name}"))
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut it = args.iter();
    let command = it
        .next()
        .ok_or("missing command: single, draws or oat")?
        .clone();
    let mut o = Options {
        command,
        scenario: Scenario::default(),
        scale: [1.0; N_PARAMS],
        draws: 1000,
        seed: 0,
        spread: Spread::GOAL,
        oat_factors: vec![0.8, 1.2],
        threads: 1,
        csv: None,
        record: None,
        at: flexrobot_control::lqr_design::DesignConfiguration::default().q,
        eps: 1e-6,
    };
    let num = |s: Option<&String>, what: &str| -> Result<f64, String> {
        s.ok_or(format!("{what} needs a value"))?
            .parse::<f64>()
            .map_err(|e| format!("{what}: {e}"))
    };
    let pair = |s: Option<&String>, what: &str| -> Result<(String, f64), String> {
        let s = s.ok_or(format!("{what} needs NAME=VALUE"))?;
        let (k, v) = s
            .split_once('=')
            .ok_or(format!("{what} needs NAME=VALUE"))?;
        Ok((
            k.to_string(),
            v.parse::<f64>().map_err(|e| format!("{k}: {e}"))?,
        ))
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "--coupling" => {
                let c = it.next().ok_or("--coupling needs a value")?;
                o.scenario.coupling = coupling_of(c)?;
            }
            "--mode" => o.scenario.mode = mode_of(it.next().ok_or("--mode needs a value")?)?,
            "--set" => {
                let (k, v) = pair(it.next(), "--set")?;
                set_gain(&mut o.scenario.gains, &k, v)?;
            }
            "--scale" => {
                let (k, v) = pair(it.next(), "--scale")?;
                o.scale[param_index(&k)?] = v;
            }
            "--draws" => o.draws = num(it.next(), "--draws")? as u64,
            "--seed" => o.seed = num(it.next(), "--seed")? as u64,
            "--lengths" => o.spread.lengths = num(it.next(), "--lengths")?,
            "--others" => o.spread.others = num(it.next(), "--others")?,
            "--threads" => o.threads = (num(it.next(), "--threads")? as usize).max(1),
            "--duration" => o.scenario.duration = num(it.next(), "--duration")?,
            "--step" => o.scenario.step = num(it.next(), "--step")?,
            "--factors" => {
                o.oat_factors = it
                    .next()
                    .ok_or("--factors needs A,B,...")?
                    .split(',')
                    .map(|x| x.parse::<f64>().map_err(|e| format!("--factors: {e}")))
                    .collect::<Result<_, _>>()?
            }
            "--eps" => o.eps = num(it.next(), "--eps")?,
            "--at" => {
                let v: Vec<f64> = it
                    .next()
                    .ok_or("--at needs Q0,Q1,Q2")?
                    .split(',')
                    .map(|x| x.parse::<f64>().map_err(|e| format!("--at: {e}")))
                    .collect::<Result<_, _>>()?;
                o.at = v.try_into().map_err(|_| "--at needs three angles")?;
            }
            "--csv" => o.csv = Some(it.next().ok_or("--csv needs a path")?.clone()),
            "--record" => o.record = Some(it.next().ok_or("--record needs a path")?.clone()),
            _ => return Err(format!("unknown option {a}")),
        }
    }
    Ok(o)
}

/// One run: the label, the nominal factors and the scores.
struct Row {
    label: String,
    factors: [f64; N_PARAMS],
    metrics: Metrics,
}

fn run(o: &Options, label: String, factors: [f64; N_PARAMS]) -> Result<Row, String> {
    let s = Scenario {
        nominal: scaled(&o.scenario.plant, &factors),
        ..o.scenario
    };
    let metrics = s.metrics().map_err(|e| format!("{label}: {e}"))?;
    Ok(Row {
        label,
        factors,
        metrics,
    })
}

/// Runs `cases` on `threads` threads (each takes every threads-th case), in case order.
fn run_all(o: &Options, cases: Vec<(String, [f64; N_PARAMS])>) -> Vec<Result<Row, String>> {
    let n = o.threads.min(cases.len()).max(1);
    let mut out: Vec<Option<Result<Row, String>>> = (0..cases.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..n)
            .map(|w| {
                let cases = &cases;
                scope.spawn(move || {
                    (w..cases.len())
                        .step_by(n)
                        .map(|i| (i, run(o, cases[i].0.clone(), cases[i].1)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            for (i, r) in h.join().expect("worker panicked") {
                out[i] = Some(r);
            }
        }
    });
    out.into_iter()
        .map(|r| r.expect("every case ran"))
        .collect()
}

fn line(r: &Row) -> String {
    let m = &r.metrics;
    format!(
        "{:<14} {:<5} late_e {:.5} {:.5} {:.5}  max_qb {:.5}  max_sigma {:.4} {:.4}  \
         max_delta_mm {:.3} {:.4} {:.3} {:.4}  max_tau {:.1} {:.1} {:.1}  {}",
        r.label,
        if m.tracks() { "ok" } else { "FAIL" },
        m.late_e[0],
        m.late_e[1],
        m.late_e[2],
        m.max_qb,
        m.max_sigma[0],
        m.max_sigma[1],
        m.max_delta[0] * 1e3,
        m.max_delta[1] * 1e3,
        m.max_delta[2] * 1e3,
        m.max_delta[3] * 1e3,
        m.max_tau[0],
        m.max_tau[1],
        m.max_tau[2],
        m.end
    )
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from("label");
    for p in SPECS {
        write!(s, ",f_{}", p.name).unwrap();
    }
    s.push_str(",tracks,late_e0,late_e1,late_e2,max_q_b,max_sigma1,max_sigma2,max_delta11,max_delta12,max_delta21,max_delta22,max_tau0,max_tau_m1,max_tau_m2,diverged_at,end\n");
    for r in rows {
        let m = &r.metrics;
        write!(s, "{}", r.label).unwrap();
        for f in r.factors {
            write!(s, ",{f:?}").unwrap();
        }
        write!(s, ",{}", m.tracks() as u8).unwrap();
        for v in m.late_e.iter().chain([m.max_qb].iter()).chain(&m.max_sigma) {
            write!(s, ",{v:?}").unwrap();
        }
        for v in m.max_delta.iter().chain(&m.max_tau) {
            write!(s, ",{v:?}").unwrap();
        }
        let t = m
            .end
            .diverged_at()
            .map(|t| format!("{t:?}"))
            .unwrap_or_default();
        writeln!(s, ",{t},\"{}\"", m.end.to_string().replace('"', "'")).unwrap();
    }
    s
}

fn record(o: &Options, path: &str) -> Result<(), String> {
    let s = Scenario {
        nominal: scaled(&o.scenario.plant, &o.scale),
        ..o.scenario
    };
    let mut text = String::from("time");
    for c in flexrobot::state::COORDINATES {
        write!(text, ",{}", c.name).unwrap();
    }
    for c in flexrobot::state::COORDINATES {
        write!(text, ",{}", c.rate).unwrap();
    }
    text.push_str(",tau0,tau_m1,tau_m2,e0,e1,e2,qh0,qh1,qh2\n");
    let end = s
        .simulate(|p: &Sample| {
            write!(text, "{:?}", p.t).unwrap();
            for v in p.y.iter() {
                write!(text, ",{v:?}").unwrap();
            }
            let c = &p.command;
            for v in [c.tau0, c.tau_m[0], c.tau_m[1]]
                .iter()
                .chain(c.e.iter())
                .chain(c.qh.iter())
            {
                write!(text, ",{v:?}").unwrap();
            }
            text.push('\n');
        })
        .map_err(|e| e.to_string())?;
    std::fs::write(path, text).map_err(|e| format!("{path}: {e}"))?;
    eprintln!("recorded to {path}: {end}");
    Ok(())
}

fn summary(rows: &[Row], o: &Options) -> String {
    let n = rows.len() as f64;
    let tracks = rows.iter().filter(|r| r.metrics.tracks()).count();
    let completed = rows
        .iter()
        .filter(|r| r.metrics.end.diverged_at().is_none())
        .count();
    let pct = |k: usize| 100.0 * k as f64 / n;
    let mut s = format!(
        "draws {} seed {} spread lengths {} others {}: tracks {tracks} ({:.1} %), completed {completed} ({:.1} %)\n",
        rows.len(),
        o.seed,
        o.spread.lengths,
        o.spread.others,
        pct(tracks),
        pct(completed)
    );
    // Correlation of each factor with failure (point-biserial), to show what breaks it.
    let fail: Vec<f64> = rows
        .iter()
        .map(|r| f64::from(!r.metrics.tracks() as u8))
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let corr = |x: &[f64], y: &[f64]| {
        let (mx, my) = (mean(x), mean(y));
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for (a, b) in x.iter().zip(y) {
            sxy += (a - mx) * (b - my);
            sxx += (a - mx).powi(2);
            syy += (b - my).powi(2);
        }
        if sxx > 0.0 && syy > 0.0 {
            sxy / (sxx * syy).sqrt()
        } else {
            0.0
        }
    };
    let mut c: Vec<(f64, &str)> = (0..N_PARAMS)
        .map(|j| {
            let x: Vec<f64> = rows.iter().map(|r| r.factors[j]).collect();
            (corr(&x, &fail), SPECS[j].name)
        })
        .collect();
    c.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
    s.push_str("correlation of factor with failure:");
    for (r, name) in c.iter().take(6) {
        write!(s, " {name} {r:+.2}").unwrap();
    }
    s.push('\n');
    let tracked: Vec<&Row> = rows.iter().filter(|r| r.metrics.tracks()).collect();
    if !tracked.is_empty() {
        let worst =
            |f: &dyn Fn(&Metrics) -> f64| tracked.iter().map(|r| f(&r.metrics)).fold(0.0, f64::max);
        writeln!(
            s,
            "of those that track: worst late_e {:.5} rad, max_qb {:.5} m, max_tau {:.1} N.m",
            worst(&|m| m.late_error()),
            worst(&|m| m.max_qb),
            worst(&|m| m.max_tau.iter().copied().fold(0.0, f64::max))
        )
        .unwrap();
    }
    s
}

fn main_() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let o = parse(&args)?;
    let t0 = std::time::Instant::now();
    let rows: Vec<Row> = match o.command.as_str() {
        "single" => {
            if let Some(path) = &o.record {
                record(&o, path)?;
            }
            vec![run(&o, "single".into(), o.scale)?]
        }
        "draws" => {
            let cases = (0..o.draws)
                .map(|i| (format!("draw{i}"), factors(o.seed, i, &o.spread)))
                .collect();
            run_all(&o, cases).into_iter().collect::<Result<_, _>>()?
        }
        "eig" => {
            let s = Scenario {
                nominal: scaled(&o.scenario.plant, &o.scale),
                ..o.scenario
            };
            let modes = closed_loop_modes(&s, o.at, o.eps).map_err(|e| e.to_string())?;
            for m in modes {
                let mut order: Vec<usize> = (0..m.shares.len()).collect();
                order.sort_by(|a, b| m.shares[*b].total_cmp(&m.shares[*a]));
                let mut text = format!(
                    "Re {:+10.3} 1/s  Im {:9.3} rad/s ",
                    m.lambda.re,
                    m.frequency()
                );
                for i in order.iter().take(4) {
                    write!(text, " {} {:.2}", LoopMode::coordinate(*i), m.shares[*i]).unwrap();
                }
                let _ = writeln!(std::io::stdout(), "{text}");
            }
            return Ok(());
        }
        "oat" => {
            let mut cases = vec![("exact".to_string(), [1.0; N_PARAMS])];
            for (j, p) in SPECS.iter().enumerate() {
                for f in &o.oat_factors {
                    let mut x = [1.0; N_PARAMS];
                    x[j] = *f;
                    cases.push((format!("{}x{f}", p.name), x));
                }
            }
            run_all(&o, cases).into_iter().collect::<Result<_, _>>()?
        }
        c => return Err(format!("unknown command {c}: single, draws or oat")),
    };
    let mut out = std::io::stdout().lock();
    if o.command == "draws" {
        let _ = write!(out, "{}", summary(&rows, &o));
    } else {
        for r in &rows {
            let _ = writeln!(out, "{}", line(r));
        }
    }
    let _ = writeln!(out, "wall {:.1} s", t0.elapsed().as_secs_f64());
    if let Some(path) = &o.csv {
        std::fs::write(path, csv(&rows)).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}

fn main() {
    if let Err(e) = main_() {
        eprintln!("flexrobot-robustness: {e}");
        std::process::exit(2);
    }
}
