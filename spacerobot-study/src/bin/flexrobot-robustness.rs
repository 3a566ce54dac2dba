//! `flexrobot-robustness`: the paper's closed-loop scenario on many nominal models, run on
//! the two FMUs themselves in this process by the co-simulation engine
//! (`spacerobot_study::study`, one engine system per worker thread, kept across runs):
//! the reference harness of the controller's robustness study (docs/CONTROLLER.md).
//!
//! ```text
//! flexrobot-robustness single [OPTIONS]          one run, nominal = the FMU's (× --scale)
//! flexrobot-robustness draws  [OPTIONS]          --draws N seeded draws (cosim::sampling)
//! flexrobot-robustness oat    [OPTIONS]          each nominal_* alone at × --factors
//! flexrobot-robustness eig    [OPTIONS]          modes of the loop linearised at rest at --at
//!                                                (a model-level analysis, no FMU run)
//!
//! --mode ifsm|ifsm-nv|ism|ism-nv    the law (default ifsm; the controller's `mode` item)
//! --coupling C                      gauss-seidel (plant first: the master of
//!                                   python/spacerobot/cosim.py, default); controller-first
//!                                   (Gauss-Seidel from the controller); jacobi (step, then
//!                                   copy; connectors at their start values); jacobi-zero
//!                                   (every connector starts at 0: FMPy's SSP runner)
//! --set NAME=VALUE                  a start value of the controller by its FMU name (kc1,
//!                                   k1_0, qs_delta_dot, gamma1, exp_m1, elastic_compensation,
//!                                   tau_max_m1, eh_from_state=false, ...) (repeatable)
//! --scale NAME=FACTOR               multiply one nominal_* (e.g. EI2=1.2) (repeatable)
//! --draws N --seed S                draws 0..N of seed S (default 1000, 0)
//! --lengths X --others X            spreads of the nominal_* in m (l0, l1, l2) and of the
//!                                   others (default 0.02, 0.2)
//! --factors A,B                     oat factors (default 0.8,1.2)
//! --threads N                       worker threads (default 1)
//! --duration T --step H             stop time and communication step (default 10, 1e-3)
//! --plant PATH --controller PATH    the two .fmu files (default: the built libraries
//!                                   libfmu_plant.so and libfmu_controller.so next to this
//!                                   executable, with the model descriptions of their tables)
//! --at Q0,Q1,Q2 --eps E             eig: rest configuration (default the start one), and
//!                                   the finite-difference step (default 1e-6)
//! --csv PATH                        one row per run (draws, oat)
//! --record PATH                     single: every communication point
//! ```
//!
//! Prints one line per run (single, oat) or a summary (draws): the outcome classes
//! (`spacerobot_scores::Class`), the share that tracks (completed and every
//! |e_i| < 0.0199 rad on 5.6–10 s) with its 95 % Wilson interval, and the peaks. What goes
//! with failure is `spacerobot-sweep`'s report (a logistic regression on every draw).
#![forbid(unsafe_code)]

use cosim::Value;
use cosim::sampling::Sampler;
use flexrobot_control::lqr_design::DesignConfiguration;
use spacerobot_scores::{self as scores, Class};
use spacerobot_study::linearisation::{Analysis, LoopMode, closed_loop_modes};
use spacerobot_study::study::{Coupling, Fmus, Loop, Metrics, RECORDED, Scenario};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

struct Options {
    command: String,
    scenario: Scenario,
    scale: Vec<(String, f64)>,
    draws: u64,
    seed: u64,
    lengths: f64,
    others: f64,
    oat_factors: Vec<f64>,
    threads: usize,
    csv: Option<String>,
    record: Option<String>,
    plant: Option<PathBuf>,
    controller: Option<PathBuf>,
    at: [f64; 3],
    eps: f64,
}

/// A start value as typed on the command line: true/false, a number, else a name (an
/// Enumeration item).
fn value_of(s: &str) -> Value {
    match s {
        "true" => Value::Boolean(true),
        "false" => Value::Boolean(false),
        _ => s
            .parse::<f64>()
            .map_or_else(|_| Value::String(s.to_owned()), Value::Real),
    }
}

/// The controller's `mode` item of a command-line law name (ifsm-nv → IFSM_NV).
fn mode_item(s: &str) -> Result<String, String> {
    let item = s.to_uppercase().replace('-', "_");
    ["IFSM", "IFSM_NV", "ISM", "ISM_NV"]
        .contains(&item.as_str())
        .then_some(item)
        .ok_or_else(|| format!("unknown mode {s}"))
}

fn numbers(s: Option<&String>, what: &str) -> Result<Vec<f64>, String> {
    s.ok_or(format!("{what} needs A,B,..."))?
        .split(',')
        .map(|x| x.parse::<f64>().map_err(|e| format!("{what}: {e}")))
        .collect()
}

fn num(s: Option<&String>, what: &str) -> Result<f64, String> {
    s.ok_or(format!("{what} needs a value"))?
        .parse::<f64>()
        .map_err(|e| format!("{what}: {e}"))
}

fn pair(s: Option<&String>, what: &str) -> Result<(String, String), String> {
    let s = s.ok_or(format!("{what} needs NAME=VALUE"))?;
    let (k, v) = s
        .split_once('=')
        .ok_or(format!("{what} needs NAME=VALUE"))?;
    Ok((k.to_owned(), v.to_owned()))
}

fn defaults(command: String) -> Options {
    Options {
        command,
        scenario: Scenario::default(),
        scale: Vec::new(),
        draws: 1000,
        seed: 0,
        lengths: 0.02,
        others: 0.2,
        oat_factors: vec![0.8, 1.2],
        threads: 1,
        csv: None,
        record: None,
        plant: None,
        controller: None,
        at: DesignConfiguration::default().q,
        eps: 1e-6,
    }
}

/// Applies option `a`, taking its value from `it`.
fn option<'a>(
    o: &mut Options,
    a: &str,
    it: &mut impl Iterator<Item = &'a String>,
) -> Result<(), String> {
    let path = |s: Option<&String>, what: &str| {
        s.map(PathBuf::from)
            .ok_or_else(|| format!("{what} needs a path"))
    };
    match a {
        "--coupling" => {
            o.scenario.coupling = Coupling::parse(it.next().ok_or("--coupling needs a value")?)?;
        }
        "--mode" => {
            let item = mode_item(it.next().ok_or("--mode needs a value")?)?;
            o.scenario
                .controller
                .push(("mode".into(), Value::String(item)));
        }
        "--set" => {
            let (k, v) = pair(it.next(), "--set")?;
            o.scenario.controller.push((k, value_of(&v)));
        }
        "--scale" => {
            let (k, v) = pair(it.next(), "--scale")?;
            let f = v.parse::<f64>().map_err(|e| format!("{k}: {e}"))?;
            let name = k.strip_prefix("nominal_").unwrap_or(&k);
            o.scale.push((format!("nominal_{name}"), f));
        }
        "--draws" => o.draws = num(it.next(), a)? as u64,
        "--seed" => o.seed = num(it.next(), a)? as u64,
        "--lengths" => o.lengths = num(it.next(), a)?,
        "--others" => o.others = num(it.next(), a)?,
        "--threads" => o.threads = (num(it.next(), a)? as usize).max(1),
        "--duration" => o.scenario.duration = num(it.next(), a)?,
        "--step" => o.scenario.step = num(it.next(), a)?,
        "--factors" => o.oat_factors = numbers(it.next(), a)?,
        "--eps" => o.eps = num(it.next(), a)?,
        "--at" => {
            let v = numbers(it.next(), a)?;
            o.at = v.try_into().map_err(|_| "--at needs three angles")?;
        }
        "--plant" => o.plant = Some(path(it.next(), a)?),
        "--controller" => o.controller = Some(path(it.next(), a)?),
        "--csv" => o.csv = Some(it.next().ok_or("--csv needs a path")?.clone()),
        "--record" => o.record = Some(it.next().ok_or("--record needs a path")?.clone()),
        _ => return Err(format!("unknown option {a}")),
    }
    Ok(())
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut it = args.iter();
    let command = it
        .next()
        .ok_or("missing command: single, draws, oat or eig")?
        .clone();
    let mut o = defaults(command);
    while let Some(a) = it.next() {
        option(&mut o, a, &mut it)?;
    }
    Ok(o)
}

impl Options {
    fn fmus(&self) -> Result<Fmus, String> {
        match (&self.plant, &self.controller) {
            (None, None) => Ok(Fmus::built()),
            (Some(plant), Some(controller)) => Ok(Fmus::Files {
                plant: plant.clone(),
                controller: controller.clone(),
            }),
            _ => Err("--plant and --controller go together".into()),
        }
    }
}

/// What a run is given: its label, the nominal factors and values.
struct Case {
    label: String,
    factors: Vec<f64>,
    nominal: Vec<(String, f64)>,
}

/// One run: the label, the nominal factors and the scores.
struct Row {
    label: String,
    factors: Vec<f64>,
    metrics: Metrics,
}

/// The case of `factors` on the sampler's parameters (their start values × factors).
fn case(sampler: &Sampler, label: String, factors: Vec<f64>) -> Case {
    let nominal = sampler
        .parameters()
        .iter()
        .zip(&factors)
        .map(|(p, f)| (p.name.clone(), p.start * f))
        .collect();
    Case {
        label,
        factors,
        nominal,
    }
}

/// The factors of --scale on the sampler's parameters.
fn scale_factors(sampler: &Sampler, scale: &[(String, f64)]) -> Result<Vec<f64>, String> {
    let mut f = vec![1.0; sampler.parameters().len()];
    for (name, x) in scale {
        let j = sampler
            .parameters()
            .iter()
            .position(|p| &p.name == name)
            .ok_or_else(|| format!("unknown parameter {name}"))?;
        f[j] = *x;
    }
    Ok(f)
}

fn run(lp: &mut Loop, base: &Scenario, c: &Case) -> Result<Row, String> {
    let s = Scenario {
        nominal: c.nominal.clone(),
        ..base.clone()
    };
    let metrics = lp.metrics(&s).map_err(|e| format!("{}: {e}", c.label))?;
    Ok(Row {
        label: c.label.clone(),
        factors: c.factors.clone(),
        metrics,
    })
}

/// Runs `cases` on one thread per loop (each takes every n-th case), in case order.
fn run_all(loops: &mut [Loop], base: &Scenario, cases: &[Case]) -> Vec<Result<Row, String>> {
    let n = loops.len();
    let mut out: Vec<Option<Result<Row, String>>> = (0..cases.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = loops
            .iter_mut()
            .enumerate()
            .map(|(w, lp)| {
                scope.spawn(move || {
                    (w..cases.len())
                        .step_by(n)
                        .map(|i| (i, run(lp, base, &cases[i])))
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
        "{:<14} {:<9} late_e {:.5} {:.5} {:.5}  max_qb {:.5}  max_sigma {:.4} {:.4}  \
         max_delta_mm {:.3} {:.4} {:.3} {:.4}  max_tau {:.1} {:.1} {:.1}  {}",
        r.label,
        m.class().name(),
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
        m.end()
    )
}

fn csv(rows: &[Row], names: &[String]) -> String {
    let mut s = String::from("label");
    for name in names {
        write!(s, ",f_{name}").unwrap();
    }
    s.push_str(",outcome,tracks,late_e0,late_e1,late_e2,max_q_b,max_sigma1,max_sigma2,max_delta11,max_delta12,max_delta21,max_delta22,max_tau0,max_tau_m1,max_tau_m2,diverged_at,end\n");
    for r in rows {
        let m = &r.metrics;
        write!(s, "{}", r.label).unwrap();
        for f in &r.factors {
            write!(s, ",{f:?}").unwrap();
        }
        write!(s, ",{},{}", m.class().name(), m.tracks() as u8).unwrap();
        for v in m.late_e.iter().chain([m.max_qb].iter()).chain(&m.max_sigma) {
            write!(s, ",{v:?}").unwrap();
        }
        for v in m.max_delta.iter().chain(&m.max_tau) {
            write!(s, ",{v:?}").unwrap();
        }
        let t = m
            .diverged_at()
            .map(|t| format!("{t:?}"))
            .unwrap_or_default();
        writeln!(s, ",{t},\"{}\"", m.end().replace('"', "'")).unwrap();
    }
    s
}

/// single --record: every communication point of the run of `s`.
fn record(lp: &mut Loop, s: &Scenario, path: &str) -> Result<(), String> {
    let mut names: Vec<String> = flexrobot::state::COORDINATES
        .iter()
        .map(|c| c.name.to_owned())
        .collect();
    names.extend(
        flexrobot::state::COORDINATES
            .iter()
            .map(|c| c.rate.to_owned()),
    );
    names.extend(["qh0", "qh1", "qh2"].map(String::from));
    let extra: Vec<&str> = names.iter().map(String::as_str).collect();
    let r = lp.run(s, &extra).map_err(|e| e.to_string())?;
    // The columns in the file's order: states and rates, torques, errors, q_h.
    let n = RECORDED.len();
    let order: Vec<usize> = (n..n + 20)
        .chain(10..13)
        .chain(0..3)
        .chain(n + 20..n + 23)
        .collect();
    let mut text = format!(
        "time,{},tau0,tau_m1,tau_m2,e0,e1,e2,qh0,qh1,qh2\n",
        names[..20].join(",")
    );
    for (k, t) in r.time.iter().enumerate() {
        write!(text, "{t:?}").unwrap();
        for &c in &order {
            write!(text, ",{:?}", r.columns[c][k]).unwrap();
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| format!("{path}: {e}"))?;
    eprintln!("recorded to {path}: {}", Metrics::of(&r).end());
    Ok(())
}

fn summary(rows: &[Row], o: &Options) -> String {
    let n = rows.len();
    let count = |c: Class| rows.iter().filter(|r| r.metrics.class() == c).count();
    let tracks = count(Class::Tracks);
    let (lo, hi) =
        scores::wilson(tracks as u64, n as u64, scores::Z95).unwrap_or((f64::NAN, f64::NAN));
    let pct = |k: usize| 100.0 * k as f64 / n as f64;
    let mut s = format!(
        "draws {n} seed {} spread lengths {} others {}: tracks {tracks} ({:.1} % [{:.1} %, {:.1} %])\n",
        o.seed,
        o.lengths,
        o.others,
        pct(tracks),
        100.0 * lo,
        100.0 * hi
    );
    s.push_str("outcomes:");
    for c in Class::ALL {
        write!(s, " {} {}", c.name(), count(c)).unwrap();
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

fn eig(o: &Options) -> Result<(), String> {
    let mut s = o.scenario.clone();
    let description = cosim::Description::of_table(fmu_controller::variables::info())
        .map_err(|e| e.to_string())?;
    let sampler = Sampler::new(&description, "nominal_", 0.0, &[]).map_err(|e| e.to_string())?;
    s.nominal = case(&sampler, String::new(), scale_factors(&sampler, &o.scale)?).nominal;
    let a = Analysis::of_scenario(&s)?;
    let modes = closed_loop_modes(&a, o.at, o.eps).map_err(|e| e.to_string())?;
    let mut out = std::io::stdout().lock();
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
        let _ = writeln!(out, "{text}");
    }
    Ok(())
}

/// The cases of a command on the controller's nominal_* parameters.
fn cases(o: &Options, sampler: &Sampler) -> Result<Vec<Case>, String> {
    Ok(match o.command.as_str() {
        "single" => vec![case(
            sampler,
            "single".into(),
            scale_factors(sampler, &o.scale)?,
        )],
        "draws" => (0..o.draws)
            .map(|i| {
                case(
                    sampler,
                    format!("draw{i}"),
                    sampler.draw(o.seed, i, 0).factors,
                )
            })
            .collect(),
        "oat" => {
            let n = sampler.parameters().len();
            let mut cases = vec![case(sampler, "exact".into(), vec![1.0; n])];
            for (j, p) in sampler.parameters().iter().enumerate() {
                for f in &o.oat_factors {
                    let mut x = vec![1.0; n];
                    x[j] = *f;
                    let name = p.name.strip_prefix("nominal_").unwrap_or(&p.name);
                    cases.push(case(sampler, format!("{name}x{f}"), x));
                }
            }
            cases
        }
        c => return Err(format!("unknown command {c}: single, draws, oat or eig")),
    })
}

fn main_() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let o = parse(&args)?;
    if o.command == "eig" {
        return eig(&o);
    }
    let t0 = std::time::Instant::now();
    let fmus = o.fmus()?;
    let threads = if o.command == "single" { 1 } else { o.threads };
    let mut loops = (0..threads)
        .map(|_| Loop::new(&fmus))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    let unit = [("m".to_owned(), o.lengths)];
    let sampler = Sampler::new(loops[0].controller(), "nominal_", o.others, &unit)
        .map_err(|e| e.to_string())?;
    let names: Vec<String> = sampler
        .parameters()
        .iter()
        .map(|p| {
            p.name
                .strip_prefix("nominal_")
                .unwrap_or(&p.name)
                .to_owned()
        })
        .collect();
    let cases = cases(&o, &sampler)?;
    if let (Some(path), "single") = (&o.record, o.command.as_str()) {
        let s = Scenario {
            nominal: cases[0].nominal.clone(),
            ..o.scenario.clone()
        };
        record(&mut loops[0], &s, path)?;
    }
    let rows: Vec<Row> = run_all(&mut loops, &o.scenario, &cases)
        .into_iter()
        .collect::<Result<_, _>>()?;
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
        std::fs::write(path, csv(&rows, &names)).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}

fn main() {
    if let Err(e) = main_() {
        eprintln!("flexrobot-robustness: {e}");
        std::process::exit(2);
    }
}
