//! The sliding-mode laws of the paper (Sec. 4) and its comparison law (Sec. 5), as pure
//! functions of the error e and its rate: the fixed-time law of Eq. (25)–(28) and the
//! conventional sliding mode (ISM).
//!
//! Error convention (docs/CONTROLLER.md): e = q − q_d, e_h = q_h − q_d, e_r = q − q_h.
//! With the printed e_r = q_h − q the sliding-mode laws would push the wrong way.

use nalgebra::Vector3;

/// sig(x)^a = |x|^a sign(x): the paper's odd-ratio power, defined for negative x
/// (`powf` of a negative number is NaN); sig(0)^a = 0.
pub fn sig(x: f64, a: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.abs().powf(a).copysign(x)
    }
}

/// An invalid controller gain, named as in the FMU's variable table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid {name}: {reason}")]
pub struct GainError {
    /// The parameter's name.
    pub name: &'static str,
    /// Why it is invalid.
    pub reason: String,
}

fn gain_error(name: &'static str, reason: impl Into<String>) -> GainError {
    GainError {
        name,
        reason: reason.into(),
    }
}

/// The exponents of the fixed-time laws as ratios of positive odd integers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OddRatio {
    /// Numerator (positive odd).
    pub num: i32,
    /// Denominator (positive odd).
    pub den: i32,
}

/// `ratio[0]` is the numerator, `ratio[1]` the denominator (the order of the paper's
/// exponent pairs m1/n1, p1/q1, m2/n2, p2/q2).
impl std::ops::Index<usize> for OddRatio {
    type Output = i32;
    fn index(&self, i: usize) -> &i32 {
        [&self.num, &self.den][i]
    }
}

impl std::ops::IndexMut<usize> for OddRatio {
    fn index_mut(&mut self, i: usize) -> &mut i32 {
        match i {
            0 => &mut self.num,
            1 => &mut self.den,
            _ => panic!("an odd ratio has two terms, not {}", i + 1),
        }
    }
}

impl OddRatio {
    fn value(self) -> f64 {
        f64::from(self.num) / f64::from(self.den)
    }
}

/// Gains of the fixed-time sliding mode (Eq. (25)–(28)) with their paper values (Sec. 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedTimeGains {
    /// γ1 (sliding surface, fast power).
    pub gamma1: f64,
    /// β1 (sliding surface, slow power).
    pub beta1: f64,
    /// a1 = m1/n1 > 1.
    pub a1: OddRatio,
    /// a2 = p1/q1 with p1 < q1 < 2 p1.
    pub a2: OddRatio,
    /// γ2 (reaching law).
    pub gamma2: f64,
    /// β2 (reaching law).
    pub beta2: f64,
    /// a3 = m2/n2 > 1.
    pub a3: OddRatio,
    /// a4 = p2/q2 < 1.
    pub a4: OddRatio,
    /// Lower bound on |e| in the singular term |e|^(a2−1) ė of Eq. (28), in rad; see
    /// docs/CONTROLLER.md.
    pub e_floor: f64,
}

impl Default for FixedTimeGains {
    /// Sec. 5: γ1 = 40, β1 = 3, m1 = 7, n1 = 5, p1 = 7, q1 = 9, γ2 = 3, β2 = 5, m2 = 7,
    /// n2 = 5, p2 = 7, q2 = 9; e_floor = 1e-3 rad.
    fn default() -> Self {
        let r = |num, den| OddRatio { num, den };
        Self {
            gamma1: 40.0,
            beta1: 3.0,
            a1: r(7, 5),
            a2: r(7, 9),
            gamma2: 3.0,
            beta2: 5.0,
            a3: r(7, 5),
            a4: r(7, 9),
            e_floor: 1e-3,
        }
    }
}

impl FixedTimeGains {
    /// Checks the paper's conditions between the gains (Sec. 4.1): m1 > n1,
    /// p1 < q1 < 2 p1, m2 > n2, p2 < q2. Each gain's own bounds (positive, odd integers,
    /// e_floor > 0) are declared in the FMU's rows, which are checked when they are set.
    pub fn validate(&self) -> Result<(), GainError> {
        let [a1, a2, a3, a4] = [self.a1, self.a2, self.a3, self.a4].map(OddRatio::value);
        if a1 <= 1.0 {
            return Err(gain_error(
                "exp_m1",
                format!("m1 = {} must exceed n1 = {}", self.a1.num, self.a1.den),
            ));
        }
        if !(a2 < 1.0 && self.a2.den < 2 * self.a2.num) {
            return Err(gain_error(
                "exp_q1",
                format!(
                    "p1 < q1 < 2 p1 is required (p1 = {}, q1 = {})",
                    self.a2.num, self.a2.den
                ),
            ));
        }
        if a3 <= 1.0 {
            return Err(gain_error(
                "exp_m2",
                format!("m2 = {} must exceed n2 = {}", self.a3.num, self.a3.den),
            ));
        }
        if a4 >= 1.0 {
            return Err(gain_error(
                "exp_q2",
                format!(
                    "p2 < q2 is required (p2 = {}, q2 = {})",
                    self.a4.num, self.a4.den
                ),
            ));
        }
        Ok(())
    }

    /// The fixed-time bound of Eq. (35):
    /// T = 1/(γ2(a3 − 1)) + 1/(β2(1 − a4)) + 1/(γ1(a1 − 1)) + 1/(β1(1 − a2)).
    pub fn t_fixed(&self) -> f64 {
        1.0 / (self.gamma2 * (self.a3.value() - 1.0))
            + 1.0 / (self.beta2 * (1.0 - self.a4.value()))
            + 1.0 / (self.gamma1 * (self.a1.value() - 1.0))
            + 1.0 / (self.beta1 * (1.0 - self.a2.value()))
    }

    /// Sliding variable s = ė + γ1 sig(e)^a1 + β1 sig(e)^a2, Eq. (25) (per component).
    pub fn sliding(&self, e: &Vector3<f64>, e_dot: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|i, _| {
            e_dot[i]
                + self.gamma1 * sig(e[i], self.a1.value())
                + self.beta1 * sig(e[i], self.a2.value())
        })
    }

    /// The law at (e, ė): the error acceleration it commands, ë = v (Eq. (28) without the
    /// model terms), and the sliding variable s it acts on (Eq. (25)):
    ///
    /// v = −γ1 a1 |e|^(a1−1) ė − β1 a2 max(|e|, e_floor)^(a2−1) ė
    ///     − γ2 2^(−a3) sig(s)^(2a3−1) − β2 2^(−a4) sig(s)^(2a4−1),
    ///
    /// the reaching law that makes V = s²/2 obey V̇ = −γ2 V^a3 − β2 V^a4 (Eq. (26), (31)).
    pub fn law(&self, e: &Vector3<f64>, e_dot: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (a1, a2, a3, a4) = (
            self.a1.value(),
            self.a2.value(),
            self.a3.value(),
            self.a4.value(),
        );
        let s = self.sliding(e, e_dot);
        let (fast, slow) = (self.gamma2 * 2f64.powf(-a3), self.beta2 * 2f64.powf(-a4));
        let v = Vector3::from_fn(|i, _| {
            let surface = self.gamma1 * a1 * e[i].abs().powf(a1 - 1.0) * e_dot[i]
                + self.beta1 * a2 * e[i].abs().max(self.e_floor).powf(a2 - 1.0) * e_dot[i];
            let reaching = fast * sig(s[i], 2.0 * a3 - 1.0) + slow * sig(s[i], 2.0 * a4 - 1.0);
            -surface - reaching
        });
        (v, s)
    }
}

/// Gains of the conventional sliding mode (ISM): s = ė + λ e, ṡ = −ε sat(s/φ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingGains {
    /// λ > 0.
    pub lambda: f64,
    /// ε > 0.
    pub epsilon: f64,
    /// Boundary-layer width φ ≥ 0 (0: the pure sgn of the paper).
    pub boundary_layer: f64,
}

impl SlidingGains {
    /// s = ė + λ e.
    pub fn sliding(&self, e: &Vector3<f64>, e_dot: &Vector3<f64>) -> Vector3<f64> {
        e_dot + e * self.lambda
    }

    /// The law at (e, ė): ë = v = −λ ė − ε sat(s/φ) (sgn s when φ = 0) and s.
    pub fn law(&self, e: &Vector3<f64>, e_dot: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let s = self.sliding(e, e_dot);
        let sw = |s: f64| {
            if self.boundary_layer > 0.0 {
                (s / self.boundary_layer).clamp(-1.0, 1.0)
            } else {
                s.signum() * (s != 0.0) as u8 as f64
            }
        };
        let v = Vector3::from_fn(|i, _| -self.lambda * e_dot[i] - self.epsilon * sw(s[i]));
        (v, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_fixed_at_the_paper_gains_is_3_2958() {
        let g = FixedTimeGains::default();
        assert_eq!(g.validate(), Ok(()));
        assert!((g.t_fixed() - 3.2958).abs() < 5e-5, "{}", g.t_fixed());
        // The paper prints 3.8958 s, which the formula gives for beta2 = 3.
        assert!((FixedTimeGains { beta2: 3.0, ..g }.t_fixed() - 3.8958).abs() < 5e-5);
    }

    #[test]
    fn reaching_law_gives_the_lyapunov_rate() {
        // With ë = v, ṡ = −γ2 2^−a3 sig(s)^(2a3−1) − …, so V̇ = s ṡ = −γ2 V^a3 − β2 V^a4.
        let g = FixedTimeGains {
            e_floor: 0.0,
            ..FixedTimeGains::default()
        };
        let (e, e_dot) = (Vector3::new(0.3, -0.2, 0.05), Vector3::new(-0.1, 0.4, 0.2));
        let (v, _) = g.law(&e, &e_dot);
        let h = 1e-6;
        let s1 = g.sliding(&(e + e_dot * h), &(e_dot + v * h));
        let s0 = g.sliding(&(e - e_dot * h), &(e_dot - v * h));
        let s = g.sliding(&e, &e_dot);
        for i in 0..3 {
            let s_dot = (s1[i] - s0[i]) / (2.0 * h);
            let vv = s[i] * s[i] / 2.0;
            let want = -g.gamma2 * vv.powf(1.4) - g.beta2 * vv.powf(7.0 / 9.0);
            assert!(
                (s[i] * s_dot - want).abs() < 1e-6 * want.abs().max(1.0),
                "{i}: {} vs {want}",
                s[i] * s_dot
            );
        }
    }

    #[test]
    fn violated_relations_are_named() {
        let g = FixedTimeGains::default();
        let bad = |g: FixedTimeGains| g.validate().unwrap_err().name;
        let ratio = |num, den| OddRatio { num, den };
        assert_eq!(
            bad(FixedTimeGains {
                a1: ratio(5, 7),
                ..g
            }),
            "exp_m1"
        );
        assert_eq!(
            bad(FixedTimeGains {
                a2: ratio(3, 7),
                ..g
            }),
            "exp_q1"
        );
        assert_eq!(
            bad(FixedTimeGains {
                a3: ratio(3, 5),
                ..g
            }),
            "exp_m2"
        );
        assert_eq!(
            bad(FixedTimeGains {
                a4: ratio(9, 7),
                ..g
            }),
            "exp_q2"
        );
    }

    #[test]
    fn sig_is_odd_and_finite_for_negative_arguments() {
        assert_eq!(sig(-8.0, 1.0 / 3.0), -2.0);
        assert_eq!(sig(0.0, 7.0 / 9.0), 0.0);
        assert!(sig(-1e-300, 7.0 / 9.0).is_finite());
    }
}
