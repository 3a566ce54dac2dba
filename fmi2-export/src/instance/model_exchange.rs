//! Model Exchange: time, continuous states, derivatives, event indicators. The FMUs have
//! no events: event iteration ends at once and integrator steps never request one.

use fmi_sys::fmi2;

use super::{Fault, Instance, Outcome};
use crate::error::ModelResult;
use crate::model::{Context, Model};
use crate::state_machine::State;

impl<M: Model> Instance<M> {
    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> Outcome {
        if !t.is_finite() {
            return Err(Fault::error(format!("time {t} is not finite")));
        }
        self.layer.time = t;
        let r = self.with_context(|m, ctx| m.set_time(ctx));
        self.hook(r)
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Outcome {
        self.enter(State::EventMode);
        Ok(())
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Outcome {
        self.enter(State::ContinuousTimeMode);
        Ok(())
    }

    /// `fmi2NewDiscreteStates`: nothing changes, no further iteration, no time event.
    pub fn new_discrete_states(&mut self) -> Outcome<fmi2::fmi2EventInfo> {
        Ok(fmi2::fmi2EventInfo::default())
    }

    /// Check the length an array argument must have.
    fn check_len(&self, what: &str, n: usize, expected: usize) -> Outcome {
        match n == expected {
            true => Ok(()),
            false => Err(Fault::error(format!(
                "{what} = {n}, but the model has {expected}"
            ))),
        }
    }

    /// Call a vector hook after checking that the vector has `expected` elements.
    fn vector_hook(
        &mut self,
        what: &str,
        n: usize,
        expected: usize,
        hook: impl FnOnce(&mut M, &Context) -> ModelResult,
    ) -> Outcome {
        self.check_len(what, n, expected)?;
        let r = self.with_context(hook);
        self.hook(r)
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Fault::error(format!("x[{i}] = {} is not finite", x[i])));
        }
        self.vector_hook("nx", x.len(), M::info().n_states, |m, _| {
            m.set_continuous_states(x)
        })
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Outcome {
        self.vector_hook("nx", x.len(), M::info().n_states, |m, _| {
            m.get_continuous_states(x)
        })
    }

    /// `fmi2GetDerivatives`; a derivative the model computed that is not finite is an
    /// error naming it, never a value (as for `fmi2GetReal`).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        self.vector_hook("nx", dx.len(), M::info().n_states, |m, ctx| {
            m.get_derivatives(ctx, dx)
        })?;
        if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
            let info = M::info();
            let var = info
                .structure
                .derivatives
                .get(i)
                .and_then(|d| info.real(d.vr));
            let name = var.map_or_else(|| format!("dx[{i}]"), |v| v.name.to_owned());
            return Err(Fault::error(format!(
                "{name} = {} is not finite (a parameter out of the model's range?)",
                dx[i]
            )));
        }
        Ok(())
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Outcome {
        self.vector_hook("ni", z.len(), M::info().n_event_indicators, |m, ctx| {
            m.get_event_indicators(ctx, z)
        })
    }

    /// `fmi2GetNominalsOfContinuousStates`: 1 for every state.
    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> Outcome {
        self.check_len("nx", nominals.len(), M::info().n_states)?;
        nominals.fill(1.0);
        Ok(())
    }
}
