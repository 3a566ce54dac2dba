//! `flexrobot-care`: the Riccati solver of `numerics::care` on the command line, so
//! that tests can check it against an independent implementation (scipy).
//!
//! - `flexrobot-care solve` reads `n m` then A (n×n), B (n×m), Q (n×n), R (m×m),
//!   row-major, whitespace-separated, from stdin, and prints P (n×n) row-major, or
//!   `error: <reason>` and exits 1.
//! - `flexrobot-care design` prints the controller's two LQR problems (default gains,
//!   nominal model = paper parameters, the default design configuration = the paper's
//!   initial state), each as
//!   `<name>\n n m\n A B Q R P` in the same format.
#![forbid(unsafe_code)]

use flexrobot::{Params, Robot};
use flexrobot_control::gains::ControllerGains;
use flexrobot_control::lqr_design::{DesignConfiguration, lqr_problems};
use nalgebra::DMatrix;
use numerics::care::solve_care;
use std::io::Read;

fn print(m: &DMatrix<f64>) {
    for i in 0..m.nrows() {
        let row: Vec<String> = (0..m.ncols())
            .map(|j| format!("{:.17e}", m[(i, j)]))
            .collect();
        println!("{}", row.join(" "));
    }
}

fn read(
    tokens: &mut impl Iterator<Item = f64>,
    r: usize,
    c: usize,
) -> Result<DMatrix<f64>, String> {
    let v: Vec<f64> = tokens.take(r * c).collect();
    if v.len() < r * c {
        return Err(format!("expected {r}x{c} numbers"));
    }
    Ok(DMatrix::from_row_slice(r, c, &v))
}

fn solve() -> Result<(), String> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())?;
    let mut tokens = text
        .split_whitespace()
        .map(|t| t.parse::<f64>().unwrap_or(f64::NAN));
    let (n, m) = match (tokens.next(), tokens.next()) {
        (Some(n), Some(m)) if n >= 1.0 && m >= 1.0 => (n as usize, m as usize),
        _ => return Err("expected the dimensions n m first".into()),
    };
    let (a, b, q, r) = (
        read(&mut tokens, n, n)?,
        read(&mut tokens, n, m)?,
        read(&mut tokens, n, n)?,
        read(&mut tokens, m, m)?,
    );
    print(&solve_care(&a, &b, &q, &r).map_err(|e| e.to_string())?);
    Ok(())
}

fn design() -> Result<(), String> {
    let robot = Robot::new(Params::default()).map_err(|e| e.to_string())?;
    let problems = lqr_problems(
        &robot,
        &ControllerGains::default(),
        &DesignConfiguration::default(),
    )
    .map_err(|e| e.to_string())?;
    for p in &problems {
        println!("{}", p.name);
        println!("{} {}", p.a.nrows(), p.b.ncols());
        for m in [&p.a, &p.b, &p.q, &p.r] {
            print(m);
        }
        print(&solve_care(&p.a, &p.b, &p.q, &p.r).map_err(|e| e.to_string())?);
    }
    Ok(())
}

fn main() {
    let result = match std::env::args().nth(1).as_deref() {
        Some("solve") => solve(),
        Some("design") => design(),
        _ => Err("usage: flexrobot-care solve|design (see the source's doc comment)".into()),
    };
    if let Err(e) = result {
        println!("error: {e}");
        std::process::exit(1);
    }
}
