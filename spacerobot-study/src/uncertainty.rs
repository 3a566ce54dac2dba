//! Seeded draws of the controller's nominal model around the plant's parameters: the
//! model uncertainty of the robustness study (docs/CONTROLLER.md).
//!
//! Draw `index` of `seed` multiplies parameter j (in [`flexrobot::params::SPECS`] order) by
//! 1 + s_j (2u_j − 1), with u_0 … u_13 the first 14 outputs of SplitMix64 (Steele, Lea &
//! Flood 2014) seeded with `seed·0x9E3779B97F4A7C15 ⊕ index·0xD1B54A32D192ED03`, as
//! u = (x >> 11)·2⁻⁵³. The spread s_j is [`Spread::lengths`] for the lengths l0, l1, l2
//! (measured on a real robot) and [`Spread::others`] for the other 11 parameters
//! (masses, inertias, stiffnesses: estimated). The u_j do not depend on the spread, so two
//! spreads draw the same directions (common random numbers): a comparison of spreads or
//! of controllers on the same seed is paired.

use flexrobot::params::{N_PARAMS, Params};

/// Indices of the lengths l0, l1, l2 in [`flexrobot::params::SPECS`] order.
pub const LENGTHS: [usize; 3] = [0, 6, 7];

/// Relative half-widths of the uniform draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// For l0, l1, l2.
    pub lengths: f64,
    /// For the other 11 parameters.
    pub others: f64,
}

impl Spread {
    /// Lengths within ±2 %, the other 11 within ±20 % (the robustness goal).
    pub const GOAL: Spread = Spread {
        lengths: 0.02,
        others: 0.2,
    };
    /// All 14 within ±20 % (`python/spacerobot/sweep.py`'s draws).
    pub const ALL_20: Spread = Spread {
        lengths: 0.2,
        others: 0.2,
    };

    /// The half-width for parameter `j`.
    pub fn of(&self, j: usize) -> f64 {
        if LENGTHS.contains(&j) {
            self.lengths
        } else {
            self.others
        }
    }
}

/// SplitMix64: a 64-bit generator with a 64-bit state; every seed is valid.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The 14 factors of draw `index` of `seed` (module docs).
pub fn factors(seed: u64, index: u64, spread: &Spread) -> [f64; N_PARAMS] {
    let mut rng = SplitMix64(
        seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03),
    );
    let mut f = [0.0; N_PARAMS];
    for (j, fj) in f.iter_mut().enumerate() {
        *fj = 1.0 + spread.of(j) * (2.0 * rng.uniform() - 1.0);
    }
    f
}

/// `base` with every parameter multiplied by its factor.
pub fn scaled(base: &Params, factors: &[f64; N_PARAMS]) -> Params {
    let mut v = base.to_array();
    for (x, f) in v.iter_mut().zip(factors) {
        *x *= f;
    }
    Params::from_array(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_deterministic_within_their_spread_and_paired() {
        let a = factors(7, 3, &Spread::GOAL);
        assert_eq!(a, factors(7, 3, &Spread::GOAL));
        assert_ne!(a, factors(7, 4, &Spread::GOAL));
        assert_ne!(a, factors(8, 3, &Spread::GOAL));
        let b = factors(7, 3, &Spread::ALL_20);
        for j in 0..N_PARAMS {
            let s = Spread::GOAL.of(j);
            assert!((a[j] - 1.0).abs() <= s, "{j}: {}", a[j]);
            // Same direction u_j, scaled by the spread.
            let ratio = (b[j] - 1.0) / (a[j] - 1.0);
            assert!((ratio - 0.2 / s).abs() < 1e-9, "{j}: {ratio}");
        }
    }

    #[test]
    fn draws_fill_their_interval() {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..2000 {
            let f = factors(0, i, &Spread::ALL_20);
            lo = lo.min(f[1]);
            hi = hi.max(f[1]);
        }
        assert!(lo < 0.801 && hi > 1.199, "{lo} {hi}");
    }
}
