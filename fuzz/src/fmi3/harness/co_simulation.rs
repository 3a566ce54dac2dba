//! Co-Simulation: fmi3DoStep and its output arguments; and the optional functions this
//! FMU does not provide (each must fail).

use super::*;

/// The longest span the harness asks one fmi3DoStep to integrate. A longer finite step
/// (`StepSize::Huge`, when `t + h` does not overflow) of a moving plant runs until the
/// integrator's budget of a million steps is spent, seconds under ASan: a timeout, not a
/// bug (README), which the FMI 2.0 harness's "long steps left out" meant to exclude.
const MAX_SPAN: f64 = 1.0;

/// Step size `h` from `t`, a finite span beyond [`MAX_SPAN`] cut to it.
fn bounded(t: f64, h: f64) -> f64 {
    if h > MAX_SPAN && (t + h).is_finite() {
        MAX_SPAN
    } else {
        h
    }
}

/// The output arguments of fmi3DoStep, as bytes (never read as `bool`).
#[derive(Default)]
struct StepOutputs {
    event: u8,
    terminate: u8,
    early: u8,
    last: f64,
}

impl<M: Model> Harness<M> {
    /// 1 to 4 steps of `h` (at most [`MAX_SPAN`] of integration) in a row, at the
    /// instance's time or at `t`; the next starts at `lastSuccessfulTime`. The flags must be bytes 0 or 1, and neither an event nor an
    /// early return may be reported (the importer allowed neither).
    pub(super) unsafe fn do_step(&mut self, a: Step3Args) {
        let (i, c) = (a.step.i, self.c(a.step.i));
        for _ in 0..=(a.step.steps % 4) {
            let now = self.insts.time(i);
            let t = if a.step.at_current {
                now
            } else {
                a.step.t.value(now)
            };
            let h = bounded(t, a.step.h.value());
            let mut o = StepOutputs {
                last: f64::NAN,
                ..StepOutputs::default()
            };
            // SAFETY: a live instance or NULL, valid output pointers or NULL.
            let s = unsafe {
                abi::do_step::<M>(
                    c,
                    t,
                    h,
                    a.no_set_prior,
                    or_null(&mut o.event, a.nulls, 0).cast(),
                    or_null(&mut o.terminate, a.nulls, 1).cast(),
                    or_null(&mut o.early, a.nulls, 2).cast(),
                    or_null(&mut o.last, a.nulls, 3),
                )
            };
            let s = self.check("fmi3DoStep", s);
            if self.trace {
                let StepOutputs {
                    event,
                    terminate,
                    early,
                    last,
                } = o;
                eprintln!(
                    "trace:   t = {t}, h = {h}: eventHandlingNeeded = {event}, \
                    terminateSimulation = {terminate}, earlyReturn = {early}, \
                    lastSuccessfulTime = {last}"
                );
            }
            let flags = [o.event, o.terminate, o.early];
            assert_bools(
                "fmi3DoStep",
                "eventHandlingNeeded/terminateSimulation/earlyReturn",
                &flags,
            );
            assert_eq!(
                o.event, 0,
                "fmi3DoStep: eventHandlingNeeded without Event Mode"
            );
            assert_eq!(o.early, 0, "fmi3DoStep: earlyReturn, which was not allowed");
            let done = s == OK || s == WARNING;
            if done {
                assert!(
                    o.last.is_finite(),
                    "fmi3DoStep returned {s} and lastSuccessfulTime {}",
                    o.last
                );
            }
            // After a discarded step too: the importer goes on from there.
            if (done || s == DISCARD) && o.last.is_finite() {
                self.insts.set_time(i, o.last);
            }
            if !done || o.terminate != 0 {
                break;
            }
        }
    }

    /// One of the functions of capabilities the model description declares false
    /// (`a.which`), with arrays of `a.n` elements (or NULL): it must not succeed. The
    /// partial derivatives of an FMU that declares them go to [`Self::partials`].
    pub(super) unsafe fn unsupported(&mut self, a: UnsupportedArgs) {
        if matches!(a.which % 10, 2 | 3) && self.info.directional_derivatives {
            // SAFETY: the caller's.
            return unsafe { self.partials(&a, a.which % 10 == 3) };
        }
        let (vr, _) = self.vr(a.vr, any);
        let n = a.n as usize % MAX_LEN;
        let mut b = Buffers {
            c: self.c(a.i),
            vr,
            n,
            vrs: vec![vr; n],
            reals: vec![1.0; n],
            indices: vec![0; n],
            kinds: vec![0; n],
            null: a.null,
        };
        // SAFETY: a live instance or NULL, arrays of `n` elements or NULL.
        let (name, s) = unsafe { b.call::<M>(a.which % 10, self.insts.time(a.i)) };
        let s = self.check(name, s);
        assert!(
            s != OK && s != WARNING,
            "{name}, not provided, returned {s}"
        );
    }

    /// fmi3GetDirectionalDerivative (`adjoint`: fmi3GetAdjointDerivative) of an FMU that
    /// provides them: `a.n % MAX_LEN` copies of the reference `a.vr` selects (mostly a
    /// Float64, sometimes `time` or arbitrary) as the unknowns and the knowns, seeds by
    /// the rest of `a.n` (1, a ramp or NaN; one seed too many, nSeed wrong, for half of
    /// them), NULL arrays if `a.null`. A call that succeeds returns finite sensitivities.
    unsafe fn partials(&mut self, a: &UnsupportedArgs, adjoint: bool) {
        let (vr, _) = self.vr(a.vr, is_float64);
        let n = a.n as usize % MAX_LEN;
        let kind = a.n as usize / MAX_LEN;
        let extra = usize::from(kind >= 3);
        let vrs = vec![vr; n];
        let seeds: Vec<f64> = (0..n + extra)
            .map(|k| match kind % 3 {
                0 => 1.0,
                1 => 0.5 + k as f64,
                _ => f64::NAN,
            })
            .collect();
        let mut out = vec![f64::NAN; n];
        let (v, sd, o) = match a.null {
            true => (ptr::null(), ptr::null(), ptr::null_mut()),
            false => (vrs.as_ptr(), seeds.as_ptr(), out.as_mut_ptr()),
        };
        let c = self.c(a.i);
        let (name, f): (_, PartialFn) = match adjoint {
            false => (
                "fmi3GetDirectionalDerivative",
                abi::get_directional_derivative::<M>,
            ),
            true => ("fmi3GetAdjointDerivative", abi::get_adjoint_derivative::<M>),
        };
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        let s = self.check(name, unsafe { f(c, v, n, v, n, sd, n + extra, o, n) });
        if s == OK || s == WARNING {
            assert!(extra == 0, "{name} accepted nSeed = {} for {n}", n + extra);
            assert!(
                out.iter().all(|d| d.is_finite()),
                "{name} returned {s} with {out:?}"
            );
        }
    }
}

/// `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative` (the same signature).
type PartialFn = unsafe fn(
    fmi3Instance,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> fmi3Status;

/// The arguments of an unsupported function.
struct Buffers {
    c: fmi3Instance,
    vr: u32,
    n: usize,
    vrs: Vec<u32>,
    reals: Vec<f64>,
    indices: Vec<usize>,
    kinds: Vec<fmi3DependencyKind>,
    null: bool,
}

impl Buffers {
    /// `v`'s elements, or NULL.
    fn p<T>(&mut self, v: fn(&mut Self) -> &mut Vec<T>) -> *mut T {
        match self.null {
            true => ptr::null_mut(),
            false => v(self).as_mut_ptr(),
        }
    }

    /// Unsupported function `which` (< 10) at time `t`.
    unsafe fn call<M: Model>(&mut self, which: u8, t: f64) -> (&'static str, fmi3Status) {
        let (c, vr, n) = (self.c, self.vr, self.n);
        let vrs = self.p(|b| &mut b.vrs).cast_const();
        let reals = self.p(|b| &mut b.reals);
        let indices = self.p(|b| &mut b.indices);
        let kinds = self.p(|b| &mut b.kinds);
        let mut n_deps = 0usize;
        let count = if self.null {
            ptr::null_mut()
        } else {
            &raw mut n_deps
        };
        let orders = [1i32; MAX_LEN];
        // SAFETY: the caller's; every array has `n` elements (or is NULL). `reals` is
        // both the seed and the sensitivity of an FMU without partial derivatives: it
        // reads neither.
        unsafe {
            match which {
                0 => {
                    let s = abi::get_number_of_variable_dependencies::<M>(c, vr, count);
                    ("fmi3GetNumberOfVariableDependencies", s)
                }
                1 => {
                    let deps = self.p(|b| &mut b.vrs);
                    let s = abi::get_variable_dependencies::<M>(
                        c, vr, indices, deps, indices, kinds, n,
                    );
                    ("fmi3GetVariableDependencies", s)
                }
                2 => {
                    let s =
                        abi::get_directional_derivative::<M>(c, vrs, n, vrs, n, reals, n, reals, n);
                    ("fmi3GetDirectionalDerivative", s)
                }
                3 => {
                    let s = abi::get_adjoint_derivative::<M>(c, vrs, n, vrs, n, reals, n, reals, n);
                    ("fmi3GetAdjointDerivative", s)
                }
                4 => (
                    "fmi3EnterConfigurationMode",
                    abi::enter_configuration_mode::<M>(c),
                ),
                5 => (
                    "fmi3ExitConfigurationMode",
                    abi::exit_configuration_mode::<M>(c),
                ),
                6 => (
                    "fmi3EvaluateDiscreteStates",
                    abi::evaluate_discrete_states::<M>(c),
                ),
                7 => ("fmi3EnterStepMode", abi::enter_step_mode::<M>(c)),
                8 => {
                    let s = abi::get_output_derivatives::<M>(c, vrs, n, orders.as_ptr(), reals, n);
                    ("fmi3GetOutputDerivatives", s)
                }
                _ => {
                    let s = abi::activate_model_partition::<M>(c, vr, t);
                    ("fmi3ActivateModelPartition", s)
                }
            }
        }
    }
}
