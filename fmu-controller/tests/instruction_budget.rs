//! Instruction budgets per 1 ms communication step, counted by valgrind's callgrind
//! (repeatable to a few instructions, unlike time on a shared machine), for the native
//! co-simulation engine (`native_master`: `cosim` on the built shared objects):
//!
//! - the closed loop (plant + IFSM controller, every FMI call of a step), through the FMI
//!   2.0 functions (the engine) and through the FMI 3.0 ones of the same shared objects
//!   (`native_master::fmi3`, the same calls);
//! - the plant alone in free vibration with link B1 bent.
//!
//! Each scenario runs this test binary itself under callgrind twice, for N and 3N steps
//! (the `#[ignore]`d `callgrind_child` entry, told what to run by an environment
//! variable); the per-step cost is the difference divided by 2N, so loading, instantiation
//! and initialisation cancel. Figures in docs/PERFORMANCE.md. The counts repeat to a few
//! instructions from run to run; another rustc, LLVM or C library can move them by a few
//! per cent (the closed loop's margin under its budget: docs/PERFORMANCE.md, "Instruction
//! budget per 1 ms communication step"), which is then a reason to look.

#[path = "native_master/mod.rs"]
mod native_master;

use native_master::{STEP, closed_loop, free_vibration};
use std::process::Command;

/// Instructions per closed-loop step (issue goal: ≤ 30,000).
const CLOSED_LOOP_BUDGET: u64 = 30_000;
/// Instructions per plant-only step (issue goal: ≤ 35,000).
const PLANT_BUDGET: u64 = 35_000;
/// The shorter of the two runs, in steps (the longer has 3N).
const N: usize = 500;

/// Tells `callgrind_child` which scenario to run and for how many steps: `closed:N`,
/// `closed3:N` or `plant:N`.
const CHILD: &str = "INSTRUCTION_BUDGET_CHILD";

/// Instructions callgrind counts for `scenario` over `steps` steps.
fn instructions(scenario: &str, steps: usize) -> u64 {
    let exe = std::env::current_exe().expect("test executable");
    let out = Command::new("valgrind")
        .args(["--tool=callgrind", "--callgrind-out-file=/dev/null"])
        .arg(&exe)
        .args([
            "callgrind_child",
            "--exact",
            "--ignored",
            "--test-threads=1",
        ])
        .env(CHILD, format!("{scenario}:{steps}"))
        .output()
        .expect("valgrind must be installed (apt-get install valgrind) to count instructions");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "callgrind run failed:\n{stderr}");
    stderr
        .lines()
        .find_map(|l| l.split("Collected : ").nth(1))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("no instruction count in callgrind's report:\n{stderr}"))
}

/// Instructions per step of `scenario`, initialisation excluded.
fn per_step(scenario: &str) -> u64 {
    let (short, long) = (instructions(scenario, N), instructions(scenario, 3 * N));
    assert!(long > short, "{scenario}: {long} <= {short}");
    (long - short) / (2 * N) as u64
}

#[test]
fn closed_loop_step_is_within_its_instruction_budget() {
    let n = per_step("closed");
    println!("closed loop: {n} instructions per 1 ms step (budget {CLOSED_LOOP_BUDGET})");
    assert!(n <= CLOSED_LOOP_BUDGET, "{n} > {CLOSED_LOOP_BUDGET}");
}

#[test]
fn fmi3_closed_loop_step_is_within_its_instruction_budget() {
    let n = per_step("closed3");
    println!("closed loop, FMI 3.0: {n} instructions per 1 ms step (budget {CLOSED_LOOP_BUDGET})");
    assert!(n <= CLOSED_LOOP_BUDGET, "{n} > {CLOSED_LOOP_BUDGET}");
}

#[test]
fn plant_step_is_within_its_instruction_budget() {
    let n = per_step("plant");
    println!("plant alone: {n} instructions per 1 ms step (budget {PLANT_BUDGET})");
    assert!(n <= PLANT_BUDGET, "{n} > {PLANT_BUDGET}");
}

/// Not a test: the program the budget tests run under callgrind.
#[test]
#[ignore = "run by the instruction-budget tests under callgrind"]
fn callgrind_child() {
    let spec = std::env::var(CHILD).expect("set by the instruction-budget tests");
    let (scenario, steps) = spec.split_once(':').expect("scenario:steps");
    let steps: usize = steps.parse().expect("a step count");
    match scenario {
        "closed" => {
            let mut l = closed_loop(None);
            (0..steps).for_each(|_| l.step(STEP).unwrap());
        }
        "closed3" => {
            let mut l = native_master::fmi3::Loop::new();
            (0..steps).for_each(|_| l.step());
        }
        "plant" => free_vibration(steps),
        _ => panic!("unknown scenario {scenario}"),
    }
}
