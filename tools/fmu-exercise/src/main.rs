//! `fmu-exercise <plant|controller> <lib.so> [cycles] [steps] [every] [fmi2|fmi3]`: load
//! the FMU shared object through `fmi_import` and run `cycles` times (default 10 000)
//! instantiate (CS) / set inputs / initialise (FMI 2.0: fmi2SetupExperiment, enter + exit;
//! FMI 3.0: fmi3EnterInitializationMode, exit) / [`steps` × (a 1 ms step + a get of
//! every Real), default 2, in every `every`-th cycle, default 1] / free, through the
//! functions of the FMI version given (default fmi2).
//! Exits non-zero on the first call that does not return OK.
//!
//! `tools/memcheck.sh` runs it under `valgrind --tool=memcheck --leak-check=full`: every
//! cycle must give back all it allocated.
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::OnceLock;
use std::time::Instant;

use fmi_import::fmi3::{Library3, Slave3};
use fmi_import::{CallError, Library, Slave};
use model_description::{Causality, Kind, ModelInfo};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let usage =
        "usage: fmu-exercise <plant|controller> <lib.so> [cycles] [steps] [every] [fmi2|fmi3]";
    let (Some(which), Some(path)) = (args.get(1), args.get(2)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let info: &ModelInfo = match which.as_str() {
        "plant" => fmu_plant::variables::info(),
        "controller" => fmu_controller::variables::info(),
        _ => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    };
    let number = |k: usize, default: usize| {
        args.get(k)
            .map_or(Ok(default), |s| s.parse::<usize>())
            .map_err(|e| format!("argument {k}: {e}"))
    };
    let (cycles, steps, every) = match (number(3, 10_000), number(4, 2), number(5, 1)) {
        (Ok(c), Ok(s), Ok(e)) => (c, s, e.max(1)),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => {
            eprintln!("{e}\n{usage}");
            return ExitCode::from(2);
        }
    };
    let fmi3 = match args.get(6).map(String::as_str) {
        None | Some("fmi2") => false,
        Some("fmi3") => true,
        Some(other) => {
            eprintln!("unknown FMI version {other}\n{usage}");
            return ExitCode::from(2);
        }
    };
    let plan = Plan {
        cycles,
        steps,
        every,
    };
    let result = if fmi3 {
        run3(info, &PathBuf::from(path), plan)
    } else {
        run(info, &PathBuf::from(path), plan)
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-exercise {which}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// What a memcheck cycle calls on an instance, in either FMI version.
trait Exercised {
    fn initialize(&mut self, tolerance: Option<f64>, start: &[(u32, f64)])
    -> Result<(), CallError>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError>;
    fn get_reals(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), CallError>;
    /// The partial derivatives the FMU provides: the directional derivative (and in
    /// FMI 3.0 the adjoint one) of `unknowns` by `knowns` along `seed`, into `out`.
    fn partials(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallError>;
}

impl Exercised for Slave {
    fn initialize(
        &mut self,
        tolerance: Option<f64>,
        start: &[(u32, f64)],
    ) -> Result<(), CallError> {
        Slave::initialize(self, tolerance, start)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        Slave::do_step(self, t, h)
    }
    fn get_reals(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        self.get_real(vr, values)
    }
    fn partials(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallError> {
        self.get_directional_derivative(unknowns, knowns, seed, out)
    }
}

impl Exercised for Slave3 {
    fn initialize(
        &mut self,
        tolerance: Option<f64>,
        start: &[(u32, f64)],
    ) -> Result<(), CallError> {
        Slave3::initialize(self, tolerance, start)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        Slave3::do_step(self, t, h)
    }
    fn get_reals(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        self.get_float64(vr, values)
    }
    fn partials(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallError> {
        self.get_directional_derivative(unknowns, knowns, seed, out)?;
        // the adjoint: a seed per unknown, a sensitivity per known
        let mut sensitivity = vec![0.0; knowns.len()];
        self.get_adjoint_derivative(unknowns, knowns, out, &mut sensitivity)
    }
}

/// How many cycles, how many steps in every `every`-th.
#[derive(Clone, Copy)]
struct Plan {
    cycles: usize,
    steps: usize,
    every: usize,
}

/// The cycles on instances made by `instantiate`; `vr` maps a variable to its value
/// reference in the FMI version at hand.
fn exercise<S: Exercised>(
    info: &ModelInfo,
    vr: impl Fn(&model_description::Variable) -> u32,
    instantiate: impl Fn(&str) -> Result<S, String>,
    plan: Plan,
    version: &str,
) -> Result<(), String> {
    let reals: Vec<u32> = info.reals().map(&vr).collect();
    // Inputs set to their start values (exercises the Set before initialisation).
    let inputs: Vec<(u32, f64)> = (info.reals())
        .filter(|v| v.causality == Causality::Input)
        .map(|v| match v.kind {
            Kind::Real { start, .. } => (vr(v), start.unwrap_or(0.0)),
            _ => unreachable!("reals() are Reals"),
        })
        .collect();
    let mut values = vec![0.0; reals.len()];
    // The state derivatives by the states (when provided): the plant's Jacobian.
    let derivatives = &info.structure.derivatives;
    let (unknowns, knowns): (Vec<u32>, Vec<u32>) = match info.directional_derivatives {
        true => derivatives
            .iter()
            .filter_map(|d| {
                let der = info.real(d.vr)?;
                Some((vr(der), vr(info.real(der.derivative_of()?)?)))
            })
            .unzip(),
        false => (Vec::new(), Vec::new()),
    };
    let seed = vec![1.0; knowns.len()];
    let mut partials = vec![0.0; unknowns.len()];
    let h = 1e-3;
    let began = Instant::now();
    for cycle in 0..plan.cycles {
        let mut slave = instantiate(&format!("memcheck{cycle}"))?;
        let fail = |e: CallError| format!("cycle {cycle}: {e}");
        slave.initialize(Some(1e-6), &inputs).map_err(fail)?;
        let steps = if cycle % plan.every == 0 {
            plan.steps
        } else {
            0
        };
        for k in 0..steps {
            slave.do_step(k as f64 * h, h).map_err(fail)?;
            slave.get_reals(&reals, &mut values).map_err(fail)?;
            if let Some(bad) = values.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "cycle {cycle}: vr {} is {}",
                    reals[bad], values[bad]
                ));
            }
            if !unknowns.is_empty() {
                slave
                    .partials(&unknowns, &knowns, &seed, &mut partials)
                    .map_err(fail)?;
            }
        }
        drop(slave); // fmi*FreeInstance
    }
    println!(
        "fmu-exercise {}{version}: {} cycles ({} with {} steps) in {:.1} s",
        info.model_identifier,
        plan.cycles,
        plan.cycles.div_ceil(plan.every),
        plan.steps,
        began.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The cycles through the FMI 2.0 functions.
fn run(info: &ModelInfo, path: &std::path::Path, plan: Plan) -> Result<(), String> {
    let guid = model_description::guid(info);
    // Kept loaded until the process exits: after a dlclose, valgrind would report the
    // FMU's own statics (the variable table behind `OnceLock`s) as "definitely lost".
    static LIB: OnceLock<Library> = OnceLock::new();
    let lib = Library::load(path)?;
    let lib = LIB.get_or_init(|| lib);
    exercise(
        info,
        |v| v.vr,
        |name| lib.instantiate(name, &guid),
        plan,
        "",
    )
}

/// The cycles through the FMI 3.0 functions (value references of FMI 3.0).
fn run3(info: &ModelInfo, path: &std::path::Path, plan: Plan) -> Result<(), String> {
    let token = model_description::guid(info);
    static LIB: OnceLock<Library3> = OnceLock::new();
    let lib = Library3::load(path)?;
    let lib = LIB.get_or_init(|| lib);
    let vr = |v: &model_description::Variable| info.fmi3_vr(v);
    exercise(
        info,
        vr,
        |name| lib.instantiate(name, &token),
        plan,
        " (FMI 3.0)",
    )
}
