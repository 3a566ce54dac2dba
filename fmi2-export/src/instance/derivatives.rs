//! Partial derivatives, once for both versions: `fmi2GetDirectionalDerivative` (FMI 2.0
//! section 2.1.9, "Getting Partial Derivatives"), `fmi3GetDirectionalDerivative` and
//! `fmi3GetAdjointDerivative` (FMI 3.0 section 2.2.11), all from the model's one hook,
//! [`Model::directional_derivative`].
//!
//! The ABIs turn the C arrays into slices (NULL with a non-zero length is an error naming
//! the argument) and check FMI 3.0's array lengths ([`Partial::check_lengths`]); here
//! every value reference is resolved to a Real (Float64) variable of the table, every seed
//! is checked finite, and the hook is called with the table's (FMI 2.0) value references.
//! Every message names the argument and the position of what was wrong. A derivative the
//! model returns that is not finite is an error naming it, never a value (as for
//! `fmi2GetReal`).
//!
//! The adjoint derivative (FMI 3.0: `sensitivity[j]` = Σ_i `seed[i]` ·
//! ∂`unknowns[i]`/∂`knowns[j]`, the transposed Jacobian applied to the seed) is built from
//! the hook exactly: one call per known with the unit seed gives the Jacobian's column
//! of that known, and the seed weights it. No finite differences.

use model_description::{BaseType, FMI3_TIME_VR, Kind, Variable};

use super::{Fault, Instance, Outcome};
use crate::fmi3::values::type_name;
use crate::model::Model;

/// Which of the three functions is being answered: how its value references are
/// numbered, what its arguments are called, and which capability flag declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Partial {
    /// `fmi2GetDirectionalDerivative`: FMI 2.0 (the table's) Real value references.
    Fmi2Directional,
    /// `fmi3GetDirectionalDerivative`: FMI 3.0 value references.
    Fmi3Directional,
    /// `fmi3GetAdjointDerivative`: FMI 3.0 value references; the seed has one value per
    /// unknown, the result one per known.
    Fmi3Adjoint,
}

/// The names of a function's array arguments, as the standard's prototype writes them.
struct Names {
    unknowns: &'static str,
    knowns: &'static str,
    seed: &'static str,
    result: &'static str,
}

impl Partial {
    fn names(self) -> Names {
        match self {
            Self::Fmi2Directional => Names {
                unknowns: "vUnknown_ref",
                knowns: "vKnown_ref",
                seed: "dvKnown",
                result: "dvUnknown",
            },
            Self::Fmi3Directional | Self::Fmi3Adjoint => Names {
                unknowns: "unknowns",
                knowns: "knowns",
                seed: "seed",
                result: "sensitivity",
            },
        }
    }

    /// The capability attribute that declares the function.
    fn capability(self) -> &'static str {
        match self {
            Self::Fmi2Directional => "providesDirectionalDerivative",
            Self::Fmi3Directional => "providesDirectionalDerivatives",
            Self::Fmi3Adjoint => "providesAdjointDerivatives",
        }
    }

    /// FMI 3.0's `nSeed` and `nSensitivity` against `nKnowns` and `nUnknowns`: every
    /// variable is a scalar, so the directional derivative has `nSeed = nKnowns` and
    /// `nSensitivity = nUnknowns`, the adjoint `nSeed = nUnknowns` and `nSensitivity =
    /// nKnowns`. The message names the length that is wrong.
    pub fn check_lengths(
        self,
        n_unknowns: usize,
        n_knowns: usize,
        n_seed: usize,
        n_sensitivity: usize,
    ) -> Outcome {
        let (seed_of, result_of) = match self {
            Self::Fmi3Adjoint => (("nUnknowns", n_unknowns), ("nKnowns", n_knowns)),
            _ => (("nKnowns", n_knowns), ("nUnknowns", n_unknowns)),
        };
        for (what, n, (of, expected)) in [
            ("nSeed", n_seed, seed_of),
            ("nSensitivity", n_sensitivity, result_of),
        ] {
            if n != expected {
                return Err(Fault::error(format!(
                    "{what} = {n}, but {of} = {expected}: the variables are scalars ({what} \
                     must be {expected})"
                )));
            }
        }
        Ok(())
    }
}

impl<M: Model> Instance<M> {
    /// The answer of a model whose table does not declare `directional_derivatives`: the
    /// function is not provided (its capability flag is false).
    pub fn provides_partials(&self, partial: Partial) -> Outcome {
        match M::info().directional_derivatives {
            true => Ok(()),
            false => self.unsupported(&format!("{}=\"false\"", partial.capability())),
        }
    }

    /// `fmi2GetDirectionalDerivative` / `fmi3GetDirectionalDerivative`: `out[i]` = Σ_j
    /// ∂`unknowns[i]`/∂`knowns[j]` · `seed[j]` (`seed.len()` = `knowns.len()`,
    /// `out.len()` = `unknowns.len()`, as the ABI sliced them). No unknowns: nothing to
    /// compute; no knowns: every result is 0 (an empty sum). The model is not called for
    /// either.
    pub fn directional_derivative(
        &mut self,
        partial: Partial,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Outcome {
        let names = partial.names();
        let unknown_vars = self.partial_variables(partial, names.unknowns, unknowns)?;
        let known_vars = self.partial_variables(partial, names.knowns, knowns)?;
        check_seed(names.seed, seed)?;
        if unknowns.is_empty() {
            return Ok(());
        }
        if knowns.is_empty() {
            out.fill(0.0);
            return Ok(());
        }
        let (u, k) = (table_vrs(&unknown_vars), table_vrs(&known_vars));
        let r = self.with_context(|m, ctx| m.directional_derivative(ctx, &u, &k, seed, out));
        self.hook(r)?;
        match out.iter().position(|d| !d.is_finite()) {
            None => Ok(()),
            Some(i) => Err(Fault::error(format!(
                "the model returned the non-finite directional derivative {} of `{}` \
                 ({}[{i}])",
                out[i], unknown_vars[i].name, names.result
            ))),
        }
    }

    /// `fmi3GetAdjointDerivative`: `out[j]` = Σ_i `seed[i]` · ∂`unknowns[i]`/∂`knowns[j]`
    /// (`seed.len()` = `unknowns.len()`, `out.len()` = `knowns.len()`). One call of the
    /// hook per known, with the unit seed, gives the Jacobian's column of that known
    /// exactly; no unknowns: every result is 0, without calling the model.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Outcome {
        let names = Partial::Fmi3Adjoint.names();
        let unknown_vars =
            self.partial_variables(Partial::Fmi3Adjoint, names.unknowns, unknowns)?;
        let known_vars = self.partial_variables(Partial::Fmi3Adjoint, names.knowns, knowns)?;
        check_seed(names.seed, seed)?;
        if unknowns.is_empty() {
            out.fill(0.0);
            return Ok(());
        }
        let u = table_vrs(&unknown_vars);
        let mut column = vec![0.0; unknowns.len()];
        for (j, (known, out)) in known_vars.iter().zip(out.iter_mut()).enumerate() {
            let r = self.with_context(|m, ctx| {
                m.directional_derivative(ctx, &u, &[known.vr], &[1.0], &mut column)
            });
            self.hook(r)?;
            if let Some(i) = column.iter().position(|d| !d.is_finite()) {
                return Err(Fault::error(format!(
                    "the model returned the non-finite partial derivative {} of `{}` by `{}` \
                     ({}[{i}], {}[{j}])",
                    column[i], unknown_vars[i].name, known.name, names.unknowns, names.knowns
                )));
            }
            *out = seed.iter().zip(&column).map(|(s, d)| s * d).sum();
        }
        Ok(())
    }

    /// The Real variables `vrs` name, in `partial`'s numbering; the message names the
    /// argument `what`, the position and the reference.
    fn partial_variables(
        &self,
        partial: Partial,
        what: &str,
        vrs: &[u32],
    ) -> Outcome<Vec<&'static Variable>> {
        let find = |vr: u32| -> Result<&'static Variable, String> {
            match partial {
                Partial::Fmi2Directional => self.vars.get(BaseType::Real, vr),
                Partial::Fmi3Directional | Partial::Fmi3Adjoint if vr == FMI3_TIME_VR => {
                    Err(format!(
                        "`time` (value reference {vr}) is the independent variable: it has no \
                         partial derivatives, nor is it a known of any"
                    ))
                }
                Partial::Fmi3Directional | Partial::Fmi3Adjoint => {
                    let var = self.vars.get3(vr)?;
                    match var.kind {
                        Kind::Real { .. } => Ok(var),
                        _ => Err(format!(
                            "`{}` (value reference {vr}) is {}, not Float64",
                            var.name,
                            type_name(&var.kind)
                        )),
                    }
                }
            }
        };
        (vrs.iter().enumerate())
            .map(|(k, &vr)| find(vr).map_err(|why| Fault::error(format!("{what}[{k}]: {why}"))))
            .collect()
    }
}

/// Every seed value finite; the message names the first that is not.
fn check_seed(what: &str, seed: &[f64]) -> Outcome {
    match seed.iter().position(|s| !s.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Fault::error(format!(
            "{what}[{k}] = {} is not finite",
            seed[k]
        ))),
    }
}

/// The table's (FMI 2.0) value references of `vars`, what the hook takes.
fn table_vrs(vars: &[&Variable]) -> Vec<u32> {
    vars.iter().map(|v| v.vr).collect()
}
