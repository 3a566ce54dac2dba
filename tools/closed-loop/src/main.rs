//! `closed-loop <plant library> <controller library> [stop] [step] [every]`: the paper's
//! closed loop (every parameter at its default: IFSM, 0–`stop` s, default 10, at
//! communication step `step`, default 1e-3 s) of the two built libraries, run by the
//! co-simulation engine (`cosim`, Gauss–Seidel from the plant) with the model descriptions
//! of their variable tables. Prints CSV to stdout: `time`, then every Real output of the
//! plant and of the controller, recorded after the exchange at t = 0 and at every
//! `every`-th step (default 10) and the last, each number in Rust's shortest round-trip
//! form, so two runs compare bit for bit.
//!
//! It is the master of the cross tests (`tests/test_portable.py`): its
//! `x86_64-pc-windows-gnu` build runs the win64 DLLs under wine, its glibc 2.17 build
//! runs the linux64 shared objects under an older distribution's loader.
#![forbid(unsafe_code)]

use std::path::Path;
use std::process::ExitCode;

use cosim::{Experiment, Fmu, RunSpec, System};
use model_description::{Causality, Kind, ModelInfo};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: closed-loop <plant library> <controller library> [stop] [step] [every]";
    let (Some(plant), Some(controller)) = (args.get(1), args.get(2)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let number = |k: usize, default: f64| {
        args.get(k)
            .map_or(Ok(default), |s| s.parse::<f64>())
            .map_err(|e| format!("argument {k}: {e}"))
    };
    let (stop, step, every) = match (number(3, 10.0), number(4, 1e-3), number(5, 10.0)) {
        (Ok(s), Ok(h), Ok(e)) if s > 0.0 && h > 0.0 && e >= 1.0 => (s, h, e as usize),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
            eprintln!("{e}\n{usage}");
            return ExitCode::from(2);
        }
        _ => {
            eprintln!("stop and step must be positive, every at least 1\n{usage}");
            return ExitCode::from(2);
        }
    };
    match run(Path::new(plant), Path::new(controller), stop, step, every) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("closed-loop: {e}");
            ExitCode::FAILURE
        }
    }
}

/// One member from a built library and its FMU crate's variable table (the XML it ships).
fn member(name: &str, library: &Path, info: &ModelInfo) -> Result<(String, Fmu), String> {
    let fmu = Fmu::from_table(library, info).map_err(|e| e.to_string())?;
    Ok((name.to_owned(), fmu))
}

/// `member.name` of every Real output of an FMU.
fn outputs(member: &str, info: &ModelInfo) -> Vec<String> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .map(|v| format!("{member}.{}", v.name))
        .collect()
}

fn run(plant: &Path, controller: &Path, stop: f64, h: f64, every: usize) -> Result<(), String> {
    let (pi, ci) = (
        fmu_plant::variables::info(),
        fmu_controller::variables::info(),
    );
    let mut system = System::new(vec![
        member("plant", plant, pi)?,
        member("controller", controller, ci)?,
    ])
    .map_err(|e| e.to_string())?;
    let record: Vec<String> = outputs("plant", pi)
        .into_iter()
        .chain(outputs("controller", ci))
        .collect();
    let r = system
        .run(RunSpec {
            experiment: Experiment {
                start_time: 0.0,
                stop_time: Some(stop),
                tolerance: None,
            },
            step: h,
            start_values: Vec::new(),
            signals: Vec::new(),
            record: record.clone(),
            bounds: Vec::new(),
            decimate: every,
            logging_on: false,
            keep: false,
            timeout: None,
        })
        .map_err(|e| e.to_string())?;
    if !r.outcome.is_ok() {
        return Err(r.outcome.to_string());
    }
    let names: Vec<&str> = record
        .iter()
        .map(|n| n.split_once('.').map_or(n.as_str(), |(_, v)| v))
        .collect();
    println!("time,{}", names.join(","));
    for (i, t) in r.time.iter().enumerate() {
        let row: Vec<String> = r.columns.iter().map(|c| c[i].to_string()).collect();
        println!("{t},{}", row.join(","));
    }
    Ok(())
}
