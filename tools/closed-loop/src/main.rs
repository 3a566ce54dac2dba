//! `closed-loop <plant library> <controller library> [stop] [step] [every]`: the paper's
//! closed loop (every parameter at its default: IFSM, 0–`stop` s, default 10, at
//! communication step `step`, default 1e-3 s) driven through the C ABI of the two
//! libraries by [`fmi2_export::importer::ClosedLoop`]. Prints CSV to stdout: `time`, then
//! every Real output of the plant and of the controller, at t = 0 and after every
//! `every`-th step (default 10), each number in Rust's shortest round-trip form, so two
//! runs compare bit for bit.
//!
//! It is the master of the cross tests (`tests/test_portable.py`): its
//! `x86_64-pc-windows-gnu` build runs the win64 DLLs under wine, its glibc 2.17 build
//! runs the linux64 shared objects under an older distribution's loader.
#![forbid(unsafe_code)]

use std::path::Path;
use std::process::ExitCode;

use fmi2_export::importer::{ClosedLoop, Library, Slave};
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

/// The Real outputs of an FMU: (name, value reference).
fn outputs(info: &ModelInfo) -> Vec<(&'static str, u32)> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .map(|v| (v.name, v.vr))
        .collect()
}

/// An initialised Co-Simulation instance of the FMU described by `info`.
fn instance(lib: &Library, name: &str, info: &ModelInfo) -> Result<Slave, String> {
    let mut slave = lib.instantiate(name, &model_description::guid(info))?;
    slave
        .initialize(None, &[])
        .map_err(|e| format!("{name}: {e}"))?;
    Ok(slave)
}

fn run(plant: &Path, controller: &Path, stop: f64, h: f64, every: usize) -> Result<(), String> {
    let (pi, ci) = (
        fmu_plant::variables::info(),
        fmu_controller::variables::info(),
    );
    let (pl, cl) = (Library::load(plant)?, Library::load(controller)?);
    let mut lp = ClosedLoop::new(
        (instance(&pl, "plant", pi)?, pi),
        (instance(&cl, "controller", ci)?, ci),
    );
    let (po, co) = (outputs(pi), outputs(ci));
    let names: Vec<&str> = po.iter().chain(&co).map(|(n, _)| *n).collect();
    println!("time,{}", names.join(","));
    let (pvr, cvr): (Vec<u32>, Vec<u32>) = (
        po.iter().map(|o| o.1).collect(),
        co.iter().map(|o| o.1).collect(),
    );
    let (mut y, mut u) = (vec![0.0; pvr.len()], vec![0.0; cvr.len()]);
    let steps = (stop / h).round() as usize;
    for k in 0..=steps {
        if k % every == 0 || k == steps {
            lp.plant.get_real(&pvr, &mut y).map_err(|e| e.to_string())?;
            lp.controller
                .get_real(&cvr, &mut u)
                .map_err(|e| e.to_string())?;
            let row: Vec<String> = y.iter().chain(&u).map(f64::to_string).collect();
            println!("{},{}", k as f64 * h, row.join(","));
        }
        if k < steps {
            lp.step(k as f64 * h, h)
                .map_err(|e| format!("step at t = {}: {e}", k as f64 * h))?;
        }
    }
    Ok(())
}
