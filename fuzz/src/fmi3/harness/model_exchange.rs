//! Model Exchange: time, continuous states, derivatives, event indicators, nominals,
//! their numbers, Event and Continuous-Time Mode, discrete-state updates, integrator
//! steps.

use super::*;

impl<M: Model> Harness<M> {
    pub(super) unsafe fn set_time(&mut self, i: u8, t: Real) {
        let t = t.value(self.insts.time(i).max(1e-3));
        // SAFETY: a live instance or NULL.
        if self.check("fmi3SetTime", unsafe { abi::set_time::<M>(self.c(i), t) }) == OK {
            self.insts.set_time(i, t);
        }
    }

    /// fmi3SetContinuousStates of `n` values (the right number if `None`) or NULL.
    pub(super) unsafe fn set_continuous_states(
        &mut self,
        i: u8,
        x: &[Real],
        n: Option<u8>,
        null: bool,
    ) {
        let n = n.map_or(self.info.n_states, |n| n as usize % MAX_LEN);
        let vals: Vec<f64> = (0..n)
            .map(|k| x.get(k).map_or(0.0, |r| r.value(0.1)))
            .collect();
        let p = if null { ptr::null() } else { vals.as_ptr() };
        // SAFETY: `n` values or NULL.
        let s = unsafe { abi::set_continuous_states::<M>(self.c(i), p, n) };
        self.check("fmi3SetContinuousStates", s);
    }

    /// GetContinuousStateDerivatives / GetEventIndicators / GetContinuousStates /
    /// GetNominalsOfContinuousStates (`which`) into `n` values (the right number if
    /// `None`) or NULL.
    pub(super) unsafe fn get_me_array(&mut self, i: u8, which: u8, n: Option<u8>, null: bool) {
        let c = self.c(i);
        let nx = match which % 2 {
            0 => self.info.n_states,
            _ => self.info.n_event_indicators,
        };
        let n = n.map_or(nx, |n| n as usize % MAX_LEN);
        let mut buf = vec![0.0f64; n];
        let p = if null {
            ptr::null_mut()
        } else {
            buf.as_mut_ptr()
        };
        // SAFETY (all four): a live instance or NULL, `n` values or NULL.
        let (name, s) = unsafe {
            match which % 4 {
                0 => (
                    "fmi3GetContinuousStateDerivatives",
                    abi::get_continuous_state_derivatives::<M>(c, p, n),
                ),
                1 => (
                    "fmi3GetEventIndicators",
                    abi::get_event_indicators::<M>(c, p, n),
                ),
                2 => (
                    "fmi3GetContinuousStates",
                    abi::get_continuous_states::<M>(c, p, n),
                ),
                _ => (
                    "fmi3GetNominalsOfContinuousStates",
                    abi::get_nominals_of_continuous_states::<M>(c, p, n),
                ),
            }
        };
        self.check(name, s);
    }

    /// fmi3GetNumberOfContinuousStates (`states`) / fmi3GetNumberOfEventIndicators: the
    /// model description's number.
    pub(super) unsafe fn get_number(&mut self, i: u8, states: bool, null: bool) {
        let c = self.c(i);
        let mut n = usize::MAX;
        let p = if null { ptr::null_mut() } else { &raw mut n };
        // SAFETY: a live instance or NULL, a valid output pointer or NULL.
        let (name, s, want) = unsafe {
            match states {
                true => (
                    "fmi3GetNumberOfContinuousStates",
                    abi::get_number_of_continuous_states::<M>(c, p),
                    self.info.n_states,
                ),
                false => (
                    "fmi3GetNumberOfEventIndicators",
                    abi::get_number_of_event_indicators::<M>(c, p),
                    self.info.n_event_indicators,
                ),
            }
        };
        if self.check(name, s) == OK {
            assert_eq!(
                n, want,
                "{name} returned {n}, the model description says {want}"
            );
        }
    }

    /// fmi3UpdateDiscreteStates, output arguments NULL where `nulls` says: the flags
    /// must be bytes 0 or 1.
    pub(super) unsafe fn update_discrete_states(&mut self, i: u8, nulls: Option<u8>) {
        let mut flags = [0u8; 5];
        let mut next = 0.0f64;
        let [a, b, c, d, e] = flags.each_mut().map(ptr::from_mut);
        let f = |p: *mut u8, k| or_null(p, nulls, k).cast::<bool>();
        // SAFETY: a live instance or NULL, valid output pointers or NULL.
        let s = unsafe {
            abi::update_discrete_states::<M>(
                self.c(i),
                f(a, 0),
                f(b, 1),
                f(c, 2),
                f(d, 3),
                f(e, 4),
                or_null(&mut next, nulls, 5),
            )
        };
        self.check("fmi3UpdateDiscreteStates", s);
        assert_bools("fmi3UpdateDiscreteStates", "flags", &flags);
    }

    /// fmi3CompletedIntegratorStep, output arguments NULL where `nulls` says: the flags
    /// must be bytes 0 or 1.
    pub(super) unsafe fn completed_integrator_step(
        &mut self,
        i: u8,
        no_set_prior: bool,
        nulls: Option<u8>,
    ) {
        let (mut enter, mut terminate) = (0u8, 0u8);
        // SAFETY: a live instance or NULL, valid output pointers or NULL.
        let s = unsafe {
            abi::completed_integrator_step::<M>(
                self.c(i),
                no_set_prior,
                or_null(&mut enter, nulls, 0).cast(),
                or_null(&mut terminate, nulls, 1).cast(),
            )
        };
        self.check("fmi3CompletedIntegratorStep", s);
        let flags = [enter, terminate];
        assert_bools(
            "fmi3CompletedIntegratorStep",
            "enterEventMode/terminateSimulation",
            &flags,
        );
    }
}
