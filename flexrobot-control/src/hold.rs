//! The host holds the command over each communication step (zero-order hold); how the law
//! allows for it.
//!
//! A co-simulation master reads the command at t and holds it over \[t, t + h\], so the
//! plant is driven, on average, by a command computed for a state h/2 old. The law is a
//! continuous-time design (the LQRs of Eq. (41)–(45), the fixed-time law of Eq. (25)–(28)),
//! and that mean delay of h/2 is what made it diverge at low host rates (5 ms and 10 ms,
//! docs/CONTROLLER.md "The host's step"). So the law is evaluated on the state predicted
//! at the middle of the hold, t + h/2 ([`lead`]): the measured coordinates advanced by
//! their measured rates ([`predicted`], first order; the rates as measured), the desired
//! trajectory by its Taylor expansion ([`desired_ahead`]). The hybrid state, which the
//! controller integrates itself, is taken at t.
//!
//! The prediction is first-order and the plant's fastest mode is not in the law's model of
//! the rigid motion, so the design holds only while that mode is sampled finely enough:
//! ω_max h ≤ [`MAX_OMEGA_H`] = 3π/4 (at least 8/3 samples per period), ω_max the fastest
//! natural frequency of the nominal model at the design configuration
//! (`flexrobot::modes`). [`largest_step`] is that limit; the FMU refuses a larger step.

use crate::trajectory::Desired;
use flexrobot::state::{N_DOF, State};
use std::f64::consts::PI;

/// The largest ω_max h the design holds: 3π/4 (docs/CONTROLLER.md "The host's step": the
/// nominal loop diverges at ω_max h ≈ 0.85π).
pub const MAX_OMEGA_H: f64 = 0.75 * PI;

/// How far ahead the law is evaluated for a hold of `h`: the middle of the hold, h/2.
pub fn lead(h: f64) -> f64 {
    0.5 * h
}

/// The largest communication step \[s\] for a nominal model whose fastest natural
/// frequency is `omega_max` \[rad/s\]: [`MAX_OMEGA_H`] / ω_max.
pub fn largest_step(omega_max: f64) -> f64 {
    MAX_OMEGA_H / omega_max
}

/// The measured state with its coordinates advanced by `lead` times their measured rates.
pub fn predicted(y: &State, lead: f64) -> State {
    let mut p = *y;
    for i in 0..N_DOF {
        p[i] += lead * y[N_DOF + i];
    }
    p
}

/// The desired trajectory `lead` ahead, from its sample: q_d + lead q̇_d + lead²/2 q̈_d,
/// q̇_d + lead q̈_d, q̈_d (exact to second order; for the paper's trajectory the error at a
/// lead of 5 ms is below 1e-8 rad).
pub fn desired_ahead(d: &Desired, lead: f64) -> Desired {
    Desired {
        q: d.q + d.q_dot * lead + d.q_ddot * (0.5 * lead * lead),
        q_dot: d.q_dot + d.q_ddot * lead,
        q_ddot: d.q_ddot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::paper_trajectory;

    #[test]
    fn the_prediction_advances_the_coordinates_by_their_rates() {
        let mut y = State::zeros();
        for i in 0..N_DOF {
            y[i] = i as f64;
            y[N_DOF + i] = 2.0;
        }
        let p = predicted(&y, 0.25);
        for i in 0..N_DOF {
            assert_eq!(p[i], i as f64 + 0.5);
            assert_eq!(p[N_DOF + i], 2.0);
        }
        assert_eq!(predicted(&y, 0.0), y);
    }

    #[test]
    fn the_desired_trajectory_ahead_is_its_sample_there() {
        for t in [0.0, 2.5, 7.1] {
            let ahead = desired_ahead(&paper_trajectory(t), lead(0.01));
            let exact = paper_trajectory(t + 0.005);
            assert!((ahead.q - exact.q).norm() < 1e-8, "{t}");
            assert!((ahead.q_dot - exact.q_dot).norm() < 1e-5, "{t}");
        }
    }
}
