//! Seeded draws of an FMU's parameters around their start values: the model uncertainty of
//! a robustness study, chosen by the FMU's own metadata (a name prefix, and a spread per
//! unit), so that one seed gives the same draws in Rust and in Python.
//!
//! Draw `index` of `seed` multiplies parameter j (the chosen parameters in the order of the
//! model description) by 1 + s_j (2u_j − 1), with u_0, u_1, … the outputs of SplitMix64
//! (Steele, Lea & Flood 2014) seeded with `seed·0x9E3779B97F4A7C15 ⊕ index·0xD1B54A32D192ED03`,
//! as u = (x >> 11)·2⁻⁵³. s_j is the spread of the parameter's unit if one is given, else
//! the common spread. The u_j do not depend on the spreads, so two spreads draw the same
//! directions (common random numbers): comparisons on one seed are paired. A study that
//! draws more (disturbances) takes the next outputs of the same stream
//! ([`Sampler::draw`]'s `extra`).

use crate::description::{Causality, Description, Start, Type};
use crate::error::{EngineError, usage};

/// SplitMix64: a 64-bit generator with a 64-bit state; every seed is valid.
struct SplitMix64(u64);

impl SplitMix64 {
    fn of(seed: u64, index: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03))
    }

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

/// One drawn parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Its name.
    pub name: String,
    /// Its start value (the centre of the draw).
    pub start: f64,
    /// The relative half-width of the draw.
    pub spread: f64,
}

/// What one draw gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    /// (name, value) per parameter, in the sampler's order.
    pub values: Vec<(String, f64)>,
    /// The factors 1 + s_j (2u_j − 1).
    pub factors: Vec<f64>,
    /// The further uniforms in [0, 1) the caller asked for.
    pub extra: Vec<f64>,
}

/// The parameters to draw and their spreads.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampler {
    parameters: Vec<Parameter>,
}

impl Sampler {
    /// The Real parameters of `description` whose names start with `prefix`, each with
    /// the spread of its unit in `unit_spreads`, else `spread`.
    pub fn new(
        description: &Description,
        prefix: &str,
        spread: f64,
        unit_spreads: &[(String, f64)],
    ) -> Result<Self, EngineError> {
        let spreads = std::iter::once(spread).chain(unit_spreads.iter().map(|(_, s)| *s));
        if spreads.clone().any(|s| !(0.0..1.0).contains(&s)) {
            return Err(usage("a spread is a fraction in [0, 1)"));
        }
        let parameters: Vec<Parameter> = description
            .variables
            .iter()
            .filter(|v| {
                v.causality == Causality::Parameter
                    && v.kind == Type::Real
                    && v.name.starts_with(prefix)
            })
            .map(|v| {
                let start = match v.start {
                    Some(Start::Real(x)) => x,
                    _ => 0.0,
                };
                let spread = unit_spreads
                    .iter()
                    .find(|(u, _)| v.unit.as_deref() == Some(u.as_str()))
                    .map_or(spread, |(_, s)| *s);
                Parameter {
                    name: v.name.clone(),
                    start,
                    spread,
                }
            })
            .collect();
        if parameters.is_empty() {
            return Err(usage(format!(
                "{} has no Real parameter named {prefix}*",
                description.model_name
            )));
        }
        Ok(Self { parameters })
    }

    /// The parameters, in the order they are drawn.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// Draw `index` of `seed`, and `extra` further uniforms of the same stream.
    pub fn draw(&self, seed: u64, index: u64, extra: usize) -> Draw {
        let mut rng = SplitMix64::of(seed, index);
        let factors: Vec<f64> = self
            .parameters
            .iter()
            .map(|p| 1.0 + p.spread * (2.0 * rng.uniform() - 1.0))
            .collect();
        let values = self
            .parameters
            .iter()
            .zip(&factors)
            .map(|(p, f)| (p.name.clone(), p.start * f))
            .collect();
        Draw {
            values,
            factors,
            extra: (0..extra).map(|_| rng.uniform()).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn description() -> Description {
        let var = |name: &str, vr: u32, unit: &str, start: f64| {
            format!(
                r#"<ScalarVariable name="{name}" valueReference="{vr}" causality="parameter" variability="fixed"><Real unit="{unit}" start="{start}"/></ScalarVariable>"#
            )
        };
        let xml = format!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><CoSimulation modelIdentifier="m"/><ModelVariables>{}{}{}</ModelVariables></fmiModelDescription>"#,
            var("nominal_l0", 0, "m", 2.0),
            var("nominal_m0", 1, "kg", 100.0),
            var("other", 2, "kg", 1.0)
        );
        Description::parse(&xml).unwrap()
    }

    #[test]
    fn draws_are_deterministic_within_their_spread_and_paired() {
        let d = description();
        let narrow = Sampler::new(&d, "nominal_", 0.2, &[("m".into(), 0.02)]).unwrap();
        let wide = Sampler::new(&d, "nominal_", 0.2, &[]).unwrap();
        assert_eq!(narrow.parameters().len(), 2);
        let a = narrow.draw(7, 3, 2);
        assert_eq!(a, narrow.draw(7, 3, 2));
        assert_ne!(a, narrow.draw(7, 4, 2));
        assert_ne!(a, narrow.draw(8, 3, 2));
        assert!((a.factors[0] - 1.0).abs() <= 0.02 && (a.factors[1] - 1.0).abs() <= 0.2);
        assert_eq!(a.values[0], ("nominal_l0".to_owned(), 2.0 * a.factors[0]));
        // The same directions u_j, scaled by the spread; the extra uniforms follow them.
        let b = wide.draw(7, 3, 2);
        assert!(((b.factors[0] - 1.0) / (a.factors[0] - 1.0) - 10.0).abs() < 1e-9);
        assert_eq!(a.extra, b.extra);
        assert!(a.extra.iter().all(|u| (0.0..1.0).contains(u)));
    }

    #[test]
    fn draws_fill_their_interval() {
        let d = description();
        let sampler = Sampler::new(&d, "nominal_", 0.2, &[]).unwrap();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..2000 {
            let f = sampler.draw(0, i, 0).factors[1];
            lo = lo.min(f);
            hi = hi.max(f);
        }
        assert!(lo < 0.801 && hi > 1.199, "{lo} {hi}");
    }

    #[test]
    fn nothing_to_draw_or_a_bad_spread_is_refused() {
        let d = description();
        assert!(Sampler::new(&d, "none_", 0.2, &[]).is_err());
        assert!(Sampler::new(&d, "nominal_", 1.5, &[]).is_err());
    }
}
