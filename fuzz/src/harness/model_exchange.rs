//! Model Exchange: time, continuous states, derivatives, event indicators, event and
//! continuous-time modes, integrator steps; directional and input/output derivatives.

use super::*;

impl<M: Model> Harness<M> {
    pub(super) unsafe fn set_time(&mut self, i: u8, t: Real) {
        let now = self.insts.time(i);
        let t = t.value(now.max(1e-3));
        // SAFETY: a live instance or NULL.
        if self.check("fmi2SetTime", unsafe { abi::set_time::<M>(self.c(i), t) }) == OK {
            self.set_time_of(i, t);
        }
    }

    /// fmi2SetContinuousStates of `n` values (the right number if `None`) or NULL.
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
        self.check("fmi2SetContinuousStates", s);
    }

    /// getDerivatives / getEventIndicators / getContinuousStates / getNominals (`which`)
    /// into `n` values (the right number if `None`) or NULL.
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
        let (name, s) = match which % 4 {
            0 => ("fmi2GetDerivatives", unsafe {
                abi::get_derivatives::<M>(c, p, n)
            }),
            1 => ("fmi2GetEventIndicators", unsafe {
                abi::get_event_indicators::<M>(c, p, n)
            }),
            2 => ("fmi2GetContinuousStates", unsafe {
                abi::get_continuous_states::<M>(c, p, n)
            }),
            _ => ("fmi2GetNominalsOfContinuousStates", unsafe {
                abi::get_nominals_of_continuous_states::<M>(c, p, n)
            }),
        };
        self.check(name, s);
    }

    pub(super) unsafe fn new_discrete_states(&mut self, i: u8, null: bool) {
        // SAFETY: fmi2EventInfo is plain C data; all zeros is a valid value.
        let mut e: fmi2EventInfo = unsafe { std::mem::zeroed() };
        let p = if null { ptr::null_mut() } else { &mut e };
        // SAFETY: a live instance or NULL, a valid output pointer or NULL.
        let s = unsafe { abi::new_discrete_states::<M>(self.c(i), p) };
        self.check("fmi2NewDiscreteStates", s);
    }

    pub(super) unsafe fn completed_integrator_step(&mut self, i: u8, null: bool) {
        let (mut a, mut b) = (0, 0);
        let (pa, pb) = if null {
            (ptr::null_mut(), ptr::null_mut())
        } else {
            (&mut a as *mut i32, &mut b as *mut i32)
        };
        // SAFETY: a live instance or NULL, valid output pointers or NULL.
        let s = unsafe { abi::completed_integrator_step::<M>(self.c(i), 1, pa, pb) };
        self.check("fmi2CompletedIntegratorStep", s);
    }

    pub(super) unsafe fn directional_derivative(
        &mut self,
        i: u8,
        unknown: &[Vr],
        known: &[(Vr, Real)],
    ) {
        let u = self.vrs(unknown, is_real);
        let (k, dk): (Vec<u32>, Vec<f64>) = known
            .iter()
            .take(MAX_LEN)
            .map(|&(v, r)| {
                let (vr, s) = self.vr(v, is_real);
                (vr, r.value(s))
            })
            .unzip();
        let mut du = vec![0.0; u.len()];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe {
            abi::get_directional_derivative::<M>(
                self.c(i),
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                dk.as_ptr(),
                du.as_mut_ptr(),
            )
        };
        let s = self.check("fmi2GetDirectionalDerivative", s);
        if s == OK || s == WARNING {
            assert!(
                du.iter().all(|d| d.is_finite()),
                "fmi2GetDirectionalDerivative returned {s} with {du:?}"
            );
        }
    }

    /// fmi2GetRealOutputDerivatives (`get`) or fmi2SetRealInputDerivatives.
    pub(super) unsafe fn input_derivatives(&mut self, i: u8, vars: &[(Vr, i32, Real)], get: bool) {
        let vars = &vars[..vars.len().min(MAX_LEN)];
        let vrs: Vec<u32> = vars
            .iter()
            .map(|&(v, _, _)| self.vr(v, is_real).0)
            .collect();
        let order: Vec<i32> = vars.iter().map(|&(_, o, _)| o % 4).collect();
        let mut vals: Vec<f64> = vars.iter().map(|&(_, _, r)| r.value(1.0)).collect();
        let c = self.c(i);
        let n = vrs.len();
        // SAFETY: arrays of `n` elements.
        let (name, s) = unsafe {
            if get {
                let s = abi::get_real_output_derivatives::<M>(
                    c,
                    vrs.as_ptr(),
                    n,
                    order.as_ptr(),
                    vals.as_mut_ptr(),
                );
                ("fmi2GetRealOutputDerivatives", s)
            } else {
                let s = abi::set_real_input_derivatives::<M>(
                    c,
                    vrs.as_ptr(),
                    n,
                    order.as_ptr(),
                    vals.as_ptr(),
                );
                ("fmi2SetRealInputDerivatives", s)
            }
        };
        self.check(name, s);
    }
}
