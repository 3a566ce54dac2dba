//! Partial derivatives through both ABIs (`fmi2GetDirectionalDerivative`,
//! `fmi3GetDirectionalDerivative`, `fmi3GetAdjointDerivative`), on a tiny model in this
//! file whose hook is a known linear map, `y = A x`: the values, the adjoint as the
//! transpose, and every argument the layer refuses, with its message. A twin of the model
//! without the capability flag answers "not supported".
//!
//! The generic ABI bodies are called directly (`fmi2_export::abi::<function>::<M>`, what
//! the exported symbols forward to), so no shared object is built for these models.

use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::{LazyLock, Mutex, Once};

use fmi2_export::fmi_sys::fmi2::{self as f, fmi2Component, fmi2Status};
use fmi2_export::fmi_sys::fmi3::{self as f3, fmi3Instance, fmi3Status};
use fmi2_export::table::{Access, Decl, Depends, Identity, Table};
use fmi2_export::{Context, Model, ModelError, ModelResult, abi, abi3, stored};
use model_description::{DefaultExperiment, FMI3_TIME_VR};

/// The linear map of the model: `y[r] = Σ_c A[r][c] x[c]`.
const A: [[f64; 2]; 3] = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]];

/// Names of the model's Reals, in declaration order (so their FMI 2.0 value references
/// are their positions).
const X: [&str; 2] = ["x0", "x1"];
const Y: [&str; 3] = ["y0", "y1", "y2"];

/// The model `$name`, with the capability flag `$dd`: inputs `x0`, `x1`, outputs
/// `y0..y2` (= A x), an output `wild` whose derivative the hook returns as NaN, an Integer
/// parameter `n`. The hook differentiates the outputs by the inputs and refuses anything
/// else, naming it.
macro_rules! linear_model {
    ($name:ident, $dd:expr) => {
        #[derive(Clone, Debug, Default)]
        struct $name {
            x: [f64; 2],
            n: i32,
        }

        impl Model for $name {
            fn table() -> &'static Table<Self> {
                static TABLE: LazyLock<Table<$name>> = LazyLock::new(|| {
                    let mut t = Table::<$name>::new(Identity {
                        model_name: stringify!($name),
                        model_identifier: stringify!($name),
                        description: "y = A x (fmi2-export's partial-derivative tests)",
                        author: "fmi2-export",
                        version: "1.0",
                        license: "MIT OR Apache-2.0",
                        model_exchange: false,
                        directional_derivatives: $dd,
                        default_experiment: DefaultExperiment {
                            start_time: 0.0,
                            stop_time: 1.0,
                            tolerance: 1e-6,
                            step_size: 0.1,
                        },
                    });
                    t.reals(
                        X.map(|n| Decl::input(n, "m", "a known")),
                        stored!(|m, i| m.x[i]),
                    );
                    let on = || Depends::On(X.to_vec());
                    t.reals(
                        Y.map(|n| Decl::output(n, "m", "an unknown").depends(on())),
                        Access::Computed(|m, _, r| Ok(A[r][0] * m.x[0] + A[r][1] * m.x[1])),
                    );
                    t.real(
                        Decl::output("wild", "m", "its derivative is NaN").depends(on()),
                        Access::Computed(|m, _, _| Ok(m.x[0])),
                    );
                    t.integers(
                        [Decl::parameter("n", "", "an Integer").tunable()],
                        stored!(|m, _| m.n),
                    );
                    t.finish()
                });
                &TABLE
            }

            fn exit_initialization(&mut self, _ctx: &Context) -> ModelResult {
                Ok(())
            }

            fn do_step(&mut self, _ctx: &Context, _t: f64, _h: f64) -> ModelResult {
                Ok(())
            }

            fn directional_derivative(
                &mut self,
                _ctx: &Context,
                unknowns: &[u32],
                knowns: &[u32],
                seed: &[f64],
                out: &mut [f64],
            ) -> ModelResult {
                let info = Self::info();
                let name = |vr: u32| info.real(vr).map_or("?", |v| v.name);
                for (o, &u) in out.iter_mut().zip(unknowns) {
                    *o = 0.0;
                    for (&k, &s) in knowns.iter().zip(seed) {
                        let c = X.iter().position(|&n| n == name(k)).ok_or_else(|| {
                            ModelError::error(format!("`{}` is not an input", name(k)))
                        })?;
                        *o += match Y.iter().position(|&n| n == name(u)) {
                            Some(r) => A[r][c] * s,
                            None if name(u) == "wild" => f64::NAN,
                            None => {
                                return Err(ModelError::error(format!(
                                    "`{}` is not an output of y = A x",
                                    name(u)
                                )));
                            }
                        };
                    }
                }
                Ok(())
            }
        }
    };
}

linear_model!(Linear, true);
linear_model!(Flagless, false);

/// The FMI 2.0 value reference of the Real `name` of `M`.
fn vr<M: Model>(name: &str) -> u32 {
    M::info().vr(name).expect("a variable of the model")
}

/// The FMI 3.0 value reference of the variable `name` of `M`.
fn vr3<M: Model>(name: &str) -> u32 {
    let info = M::info();
    info.fmi3_vr(info.variable(name).expect("a variable of the model"))
}

// ---------------------------------------------------------------- log capture

/// FMI 2.0: fmi-sys's C logger forwards to the `log` crate, the instance name as target.
static LOGS2: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());
/// FMI 3.0: (instanceEnvironment, status, message).
static LOGS3: Mutex<Vec<(usize, fmi3Status, String)>> = Mutex::new(Vec::new());

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let entry = (record.target().to_owned(), record.args().to_string());
        LOGS2.lock().unwrap().push(entry);
    }
    fn flush(&self) {}
}

unsafe extern "C" fn log_message(
    environment: f3::fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: f3::fmi3String,
    message: f3::fmi3String,
) {
    // SAFETY: the FMU passes a NUL-terminated string valid during the call.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    LOGS3
        .lock()
        .unwrap()
        .push((environment as usize, status, text));
}

const OK: fmi2Status = f::fmi2Status_fmi2OK;
const ERROR: fmi2Status = f::fmi2Status_fmi2Error;
const OK3: fmi3Status = f3::fmi3Status_fmi3OK;
const ERROR3: fmi3Status = f3::fmi3Status_fmi3Error;

/// A unique instance name (FMI 2.0 logs are told apart by it, FMI 3.0 ones by the
/// environment, a number).
fn unique(prefix: &str) -> (String, usize) {
    static N: Mutex<usize> = Mutex::new(0);
    let mut n = N.lock().unwrap();
    *n += 1;
    (format!("{prefix}-{n}"), *n)
}

// ---------------------------------------------------------------- FMI 2.0 instances

struct Inst2<M: Model> {
    c: fmi2Component,
    name: String,
    _model: std::marker::PhantomData<M>,
}

impl<M: Model> Inst2<M> {
    /// A Co-Simulation instance after initialisation.
    fn new(prefix: &str) -> Self {
        static LOGGER: Once = Once::new();
        LOGGER.call_once(|| {
            log::set_logger(&Capture).unwrap();
            log::set_max_level(log::LevelFilter::Trace);
        });
        let (name, _) = unique(prefix);
        let callbacks = f::fmi2CallbackFunctions {
            logger: Some(f::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        };
        let (cname, guid) = (
            CString::new(name.clone()).unwrap(),
            CString::new(model_description::guid(M::info())).unwrap(),
        );
        // SAFETY: valid strings and callbacks.
        let c = unsafe {
            abi::instantiate::<M>(
                cname.as_ptr(),
                f::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "{name}");
        let i = Self {
            c,
            name,
            _model: std::marker::PhantomData,
        };
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(abi::enter_initialization_mode::<M>(c), OK);
            assert_eq!(abi::exit_initialization_mode::<M>(c), OK);
        }
        i
    }

    /// `fmi2GetDirectionalDerivative` with slices (`None`: a NULL pointer, with the
    /// length of the other array of the pair).
    fn directional(
        &self,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        seed: Option<&[f64]>,
        out: Option<&mut [f64]>,
        (n_unknown, n_known): (usize, usize),
    ) -> fmi2Status {
        let p = |s: Option<&[u32]>| s.map_or(ptr::null(), <[u32]>::as_ptr);
        let seed = seed.map_or(ptr::null(), <[f64]>::as_ptr);
        let out = out.map_or(ptr::null_mut(), <[f64]>::as_mut_ptr);
        // SAFETY: every non-NULL array has the length passed with it.
        unsafe {
            abi::get_directional_derivative::<M>(
                self.c,
                p(unknowns),
                n_unknown,
                p(knowns),
                n_known,
                seed,
                out,
            )
        }
    }

    /// `fmi2GetDirectionalDerivative` with valid arrays: the result, or the status.
    fn derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, fmi2Status> {
        let mut out = vec![f64::NAN; unknowns.len()];
        let lengths = (unknowns.len(), knowns.len());
        match self.directional(
            Some(unknowns),
            Some(knowns),
            Some(seed),
            Some(&mut out),
            lengths,
        ) {
            OK => Ok(out),
            s => Err(s),
        }
    }

    /// The call must return `fmi2Error` and log a message containing `needle`.
    #[track_caller]
    fn refuses(&self, needle: &str, call: impl FnOnce(&Self) -> fmi2Status) {
        let before = self.logs().len();
        assert_eq!(call(self), ERROR, "{needle}");
        let new = &self.logs()[before..];
        assert!(
            new.iter().any(|m| m.contains(needle)),
            "{}: no message containing {needle:?}: {new:#?}",
            self.name
        );
    }

    fn logs(&self) -> Vec<String> {
        let logs = LOGS2.lock().unwrap();
        (logs.iter())
            .filter(|(i, _)| *i == self.name)
            .map(|(_, m)| m.clone())
            .collect()
    }

    fn set(&self, vrs: &[u32], values: &[f64]) {
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe { abi::set_real::<M>(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        assert_eq!(s, OK);
    }
}

impl<M: Model> Drop for Inst2<M> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { abi::free_instance::<M>(self.c) };
    }
}

// ---------------------------------------------------------------- FMI 3.0 instances

struct Inst3<M: Model> {
    c: fmi3Instance,
    env: usize,
    _model: std::marker::PhantomData<M>,
}

/// Which FMI 3.0 function.
#[derive(Clone, Copy, Debug)]
enum Partial3 {
    Directional,
    Adjoint,
}

impl<M: Model> Inst3<M> {
    /// A Co-Simulation instance in Step Mode.
    fn new(prefix: &str) -> Self {
        let (name, env) = unique(prefix);
        let (cname, token) = (
            CString::new(name).unwrap(),
            CString::new(model_description::guid(M::info())).unwrap(),
        );
        // SAFETY: valid strings and callback.
        let c = unsafe {
            abi3::instantiate_co_simulation::<M>(
                cname.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                false,
                false,
                false,
                ptr::null(),
                0,
                env as f3::fmi3InstanceEnvironment,
                Some(log_message),
                None,
            )
        };
        assert!(!c.is_null());
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(
                abi3::enter_initialization_mode::<M>(c, false, 0.0, 0.0, false, 0.0),
                OK3
            );
            assert_eq!(abi3::exit_initialization_mode::<M>(c), OK3);
        }
        Self {
            c,
            env,
            _model: std::marker::PhantomData,
        }
    }

    /// The FMI 3.0 function `which` with slices (`None`: NULL) and explicit lengths
    /// `[nUnknowns, nKnowns, nSeed, nSensitivity]`.
    fn raw(
        &self,
        which: Partial3,
        unknowns: Option<&[u32]>,
        knowns: Option<&[u32]>,
        seed: Option<&[f64]>,
        out: Option<&mut [f64]>,
        [nu, nk, ns, no]: [usize; 4],
    ) -> fmi3Status {
        let p = |s: Option<&[u32]>| s.map_or(ptr::null(), <[u32]>::as_ptr);
        let seed = seed.map_or(ptr::null(), <[f64]>::as_ptr);
        let out = out.map_or(ptr::null_mut(), <[f64]>::as_mut_ptr);
        let f = match which {
            Partial3::Directional => abi3::get_directional_derivative::<M>,
            Partial3::Adjoint => abi3::get_adjoint_derivative::<M>,
        };
        // SAFETY: every non-NULL array has at least the length passed with it.
        unsafe { f(self.c, p(unknowns), nu, p(knowns), nk, seed, ns, out, no) }
    }

    /// `which` with valid arrays of the right lengths: the result, or the status.
    fn derivative(
        &self,
        which: Partial3,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, fmi3Status> {
        let n_out = match which {
            Partial3::Directional => unknowns.len(),
            Partial3::Adjoint => knowns.len(),
        };
        let mut out = vec![f64::NAN; n_out];
        let lengths = [unknowns.len(), knowns.len(), seed.len(), n_out];
        match self.raw(
            which,
            Some(unknowns),
            Some(knowns),
            Some(seed),
            Some(&mut out),
            lengths,
        ) {
            OK3 => Ok(out),
            s => Err(s),
        }
    }

    /// The call must return `fmi3Error` and log an error containing `needle`.
    #[track_caller]
    fn refuses(&self, needle: &str, call: impl FnOnce(&Self) -> fmi3Status) {
        let before = self.logs().len();
        assert_eq!(call(self), ERROR3, "{needle}");
        let new = &self.logs()[before..];
        assert!(
            new.iter().any(|(s, m)| *s == ERROR3 && m.contains(needle)),
            "no error containing {needle:?}: {new:#?}"
        );
    }

    fn logs(&self) -> Vec<(fmi3Status, String)> {
        let logs = LOGS3.lock().unwrap();
        (logs.iter())
            .filter(|(e, ..)| *e == self.env)
            .map(|(_, s, m)| (*s, m.clone()))
            .collect()
    }
}

impl<M: Model> Drop for Inst3<M> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { abi3::free_instance::<M>(self.c) };
    }
}

/// `A` applied to `x` (the unknowns `Y`, the knowns `X`).
fn a_times(x: [f64; 2]) -> Vec<f64> {
    A.iter().map(|r| r[0] * x[0] + r[1] * x[1]).collect()
}

/// `Aᵀ` applied to `w`.
fn a_transposed_times(w: [f64; 3]) -> Vec<f64> {
    (0..2)
        .map(|c| (0..3).map(|r| A[r][c] * w[r]).sum())
        .collect()
}

// ---------------------------------------------------------------- tests

#[test]
fn the_description_declares_the_capability_as_the_table_does() {
    for (info, provided) in [(Linear::info(), true), (Flagless::info(), false)] {
        assert_eq!(info.directional_derivatives, provided);
        let xml2 = model_description::model_description_xml(info).unwrap();
        let flag = format!("providesDirectionalDerivative=\"{provided}\"");
        assert!(xml2.contains(&flag), "{xml2}");
        let xml3 = model_description::model_description3_xml(info).unwrap();
        for name in [
            "providesDirectionalDerivatives",
            "providesAdjointDerivatives",
        ] {
            assert!(xml3.contains(&format!("{name}=\"{provided}\"")), "{xml3}");
        }
    }
    assert_ne!(
        model_description::guid(Linear::info()),
        model_description::guid(Flagless::info())
    );
}

#[test]
fn fmi2_directional_derivatives_are_the_models() {
    let i = Inst2::<Linear>::new("fmi2 values");
    i.set(&[vr::<Linear>("x0"), vr::<Linear>("x1")], &[0.3, -0.7]);
    let (y, x) = (Y.map(vr::<Linear>), X.map(vr::<Linear>));
    let seed = [1.0, -2.0];
    assert_eq!(i.derivative(&y, &x, &seed), Ok(a_times(seed)));
    // A subset, reordered, one known.
    let (y2, y0, x1) = (vr::<Linear>("y2"), vr::<Linear>("y0"), vr::<Linear>("x1"));
    assert_eq!(i.derivative(&[y2, y0], &[x1], &[0.5]), Ok(vec![3.0, 1.0]));
    // No knowns: an empty sum; no unknowns: nothing (NULL arrays with n = 0 are fine).
    assert_eq!(i.derivative(&y, &[], &[]), Ok(vec![0.0; 3]));
    assert_eq!(i.directional(None, Some(&x), Some(&seed), None, (0, 2)), OK);
}

#[test]
fn fmi3_directional_and_adjoint_derivatives_are_the_models() {
    let i = Inst3::<Linear>::new("fmi3 values");
    let (y, x) = (Y.map(vr3::<Linear>), X.map(vr3::<Linear>));
    let seed = [0.25, 4.0];
    assert_eq!(
        i.derivative(Partial3::Directional, &y, &x, &seed),
        Ok(a_times(seed))
    );
    let w = [1.0, -1.0, 0.5];
    assert_eq!(
        i.derivative(Partial3::Adjoint, &y, &x, &w),
        Ok(a_transposed_times(w))
    );
    // The adjoint is the transpose: wᵀ (A v) = (Aᵀ w)ᵀ v, exactly for these numbers.
    let v = [2.0, -3.0];
    let av = i.derivative(Partial3::Directional, &y, &x, &v).unwrap();
    let atw = i.derivative(Partial3::Adjoint, &y, &x, &w).unwrap();
    let left: f64 = w.iter().zip(&av).map(|(a, b)| a * b).sum();
    let right: f64 = atw.iter().zip(&v).map(|(a, b)| a * b).sum();
    assert_eq!(left, right);
    // Unit seeds give the Jacobian's rows (adjoint) and columns (directional).
    for (r, row) in A.iter().enumerate() {
        let mut e = [0.0; 3];
        e[r] = 1.0;
        assert_eq!(
            i.derivative(Partial3::Adjoint, &y, &x, &e),
            Ok(row.to_vec())
        );
    }
    assert_eq!(
        i.derivative(Partial3::Directional, &y, &x[1..], &[1.0]),
        Ok(vec![2.0, 4.0, 6.0])
    );
    // One array as seed and sensitivity: the seed is read before anything is written.
    let mut buffer = [1.0, -2.0];
    let p = buffer.as_mut_ptr();
    // SAFETY: arrays of the lengths passed.
    let s = unsafe {
        abi3::get_directional_derivative::<Linear>(i.c, y.as_ptr(), 2, x.as_ptr(), 2, p, 2, p, 2)
    };
    assert_eq!((s, buffer), (OK3, [-3.0, -5.0]));
    // No unknowns: the adjoint is 0 for every known; no knowns: nothing.
    assert_eq!(
        i.derivative(Partial3::Adjoint, &[], &x, &[]),
        Ok(vec![0.0; 2])
    );
    assert_eq!(i.derivative(Partial3::Adjoint, &y, &[], &w), Ok(vec![]));
}

#[test]
fn fmi2_arguments_are_checked_with_a_message() {
    let (y, x) = (Y.map(vr::<Linear>), X.map(vr::<Linear>));
    let fresh = || Inst2::<Linear>::new("fmi2 arguments");
    let prefix = "fmi2GetDirectionalDerivative: ";
    let message = |m: &str| format!("{prefix}{m}");
    fresh().refuses(
        &message("vUnknown_ref[1]: unknown Real value reference 999"),
        |i| i.derivative(&[y[0], 999], &x, &[1.0, 1.0]).unwrap_err(),
    );
    fresh().refuses(
        &message("vKnown_ref[0]: unknown Real value reference 77"),
        |i| i.derivative(&y, &[77], &[1.0]).unwrap_err(),
    );
    for (k, bad) in [(0, f64::NAN), (1, f64::INFINITY), (1, f64::NEG_INFINITY)] {
        let mut seed = [1.0, 1.0];
        seed[k] = bad;
        let expected = message(&format!("dvKnown[{k}] = {bad} is not finite"));
        fresh().refuses(&expected, |i| i.derivative(&y, &x, &seed).unwrap_err());
    }
    let mut out = [0.0; 3];
    let n = (3, 2);
    fresh().refuses(&message("vUnknown_ref[] is NULL (n = 3)"), |i| {
        i.directional(None, Some(&x), Some(&[1.0; 2]), Some(&mut out), n)
    });
    fresh().refuses(&message("vKnown_ref[] is NULL (n = 2)"), |i| {
        i.directional(Some(&y), None, Some(&[1.0; 2]), Some(&mut out), n)
    });
    fresh().refuses(&message("dvKnown[] is NULL (n = 2)"), |i| {
        i.directional(Some(&y), Some(&x), None, Some(&mut out), n)
    });
    fresh().refuses(&message("dvUnknown[] is NULL (n = 3)"), |i| {
        i.directional(Some(&y), Some(&x), Some(&[1.0; 2]), None, n)
    });
    // What the model refuses, it names; what it returns non-finite, the layer refuses.
    fresh().refuses(&message("`x1` is not an output of y = A x"), |i| {
        i.derivative(&[x[1]], &x, &[1.0; 2]).unwrap_err()
    });
    fresh().refuses(
        &message(
            "the model returned the non-finite directional derivative NaN of `wild` (dvUnknown[1])",
        ),
        |i| {
            i.derivative(&[y[0], vr::<Linear>("wild")], &x, &[1.0; 2])
                .unwrap_err()
        },
    );
}

#[test]
fn fmi3_arguments_are_checked_with_a_message() {
    let (y, x) = (Y.map(vr3::<Linear>), X.map(vr3::<Linear>));
    let fresh = || Inst3::<Linear>::new("fmi3 arguments");
    for (which, f) in [
        (Partial3::Directional, "fmi3GetDirectionalDerivative: "),
        (Partial3::Adjoint, "fmi3GetAdjointDerivative: "),
    ] {
        let message = |m: &str| format!("{f}{m}");
        // seed: one per known (directional) or per unknown (adjoint).
        let n_seed = match which {
            Partial3::Directional => 2,
            Partial3::Adjoint => 3,
        };
        let seed = vec![1.0; n_seed];
        let d = |i: &Inst3<Linear>, u: &[u32], k: &[u32], s: &[f64]| {
            i.derivative(which, u, k, s).unwrap_err()
        };
        fresh().refuses(&message("unknowns[2]: unknown value reference 999"), |i| {
            d(i, &[y[0], y[1], 999], &x, &seed)
        });
        let time = FMI3_TIME_VR;
        fresh().refuses(
            &message("knowns[1]: `time` (value reference 0) is the independent variable"),
            |i| d(i, &y, &[x[0], time], &seed),
        );
        fresh().refuses(&message("unknowns[0]: `time` (value reference 0)"), |i| {
            d(i, &[time, y[1], y[2]], &x, &seed)
        });
        let n = vr3::<Linear>("n");
        fresh().refuses(
            &message(&format!(
                "knowns[0]: `n` (value reference {n}) is Int32, not Float64"
            )),
            |i| d(i, &y, &[n, x[1]], &seed),
        );
        let mut nan_seed = seed.clone();
        nan_seed[1] = f64::NAN;
        fresh().refuses(&message("seed[1] = NaN is not finite"), |i| {
            d(i, &y, &x, &nan_seed)
        });
        // Lengths: every variable is a scalar.
        let mut out = [0.0; 3];
        let (of_seed, of_result) = match which {
            Partial3::Directional => ("nKnowns = 2", "nUnknowns = 3"),
            Partial3::Adjoint => ("nUnknowns = 3", "nKnowns = 2"),
        };
        let n_out = 5 - n_seed;
        fresh().refuses(&message(&format!("nSeed = 1, but {of_seed}")), |i| {
            i.raw(
                which,
                Some(&y),
                Some(&x),
                Some(&seed),
                Some(&mut out),
                [3, 2, 1, n_out],
            )
        });
        fresh().refuses(
            &message(&format!("nSensitivity = 1, but {of_result}")),
            |i| {
                i.raw(
                    which,
                    Some(&y),
                    Some(&x),
                    Some(&seed),
                    Some(&mut out),
                    [3, 2, n_seed, 1],
                )
            },
        );
        // NULL arrays with a non-zero length.
        let lengths = [3, 2, n_seed, n_out];
        let cases: [(&str, [bool; 4]); 4] = [
            ("unknowns[] is NULL (n = 3)", [true, false, false, false]),
            ("knowns[] is NULL (n = 2)", [false, true, false, false]),
            ("seed[] is NULL", [false, false, true, false]),
            ("sensitivity[] is NULL", [false, false, false, true]),
        ];
        for (needle, [nu, nk, ns, no]) in cases {
            fresh().refuses(&message(needle), |i| {
                i.raw(
                    which,
                    (!nu).then_some(&y[..]),
                    (!nk).then_some(&x[..]),
                    (!ns).then_some(&seed[..]),
                    (!no).then_some(&mut out[..]),
                    lengths,
                )
            });
        }
        // The model's own refusal, named by it.
        fresh().refuses(&message("`y0` is not an input"), |i| {
            d(i, &y, &[x[0], y[0]], &seed)
        });
    }
    let wild = vr3::<Linear>("wild");
    Inst3::<Linear>::new("fmi3 wild").refuses(
        "fmi3GetAdjointDerivative: the model returned the non-finite partial derivative NaN \
         of `wild` by `x0` (unknowns[0], knowns[0])",
        |i| {
            i.derivative(Partial3::Adjoint, &[wild], &x, &[1.0])
                .unwrap_err()
        },
    );
}

#[test]
fn without_the_flag_the_functions_are_not_supported() {
    let i = Inst2::<Flagless>::new("flagless");
    let (y, x) = (Y.map(vr::<Flagless>), X.map(vr::<Flagless>));
    i.refuses(
        "fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=\"false\")",
        |i| i.derivative(&y, &x, &[1.0; 2]).unwrap_err(),
    );
    let (y, x) = (Y.map(vr3::<Flagless>), X.map(vr3::<Flagless>));
    let i = Inst3::<Flagless>::new("flagless3");
    i.refuses(
        "fmi3GetDirectionalDerivative: not supported (providesDirectionalDerivatives=\"false\")",
        |i| {
            i.derivative(Partial3::Directional, &y, &x, &[1.0; 2])
                .unwrap_err()
        },
    );
    let i = Inst3::<Flagless>::new("flagless3");
    i.refuses(
        "fmi3GetAdjointDerivative: not supported (providesAdjointDerivatives=\"false\")",
        |i| {
            i.derivative(Partial3::Adjoint, &y, &x, &[1.0; 3])
                .unwrap_err()
        },
    );
}

#[test]
fn the_state_machine_still_decides_first() {
    let (name, _) = unique("instantiated");
    let cname = CString::new(name.clone()).unwrap();
    let guid = CString::new(model_description::guid(Linear::info())).unwrap();
    let callbacks = f::fmi2CallbackFunctions {
        logger: Some(f::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    // Make sure the logger is installed.
    drop(Inst2::<Linear>::new("logger"));
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        abi::instantiate::<Linear>(
            cname.as_ptr(),
            f::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    let i = Inst2::<Linear> {
        c,
        name,
        _model: std::marker::PhantomData,
    };
    let (y, x) = (Y.map(vr::<Linear>), X.map(vr::<Linear>));
    i.refuses(
        "fmi2GetDirectionalDerivative: illegal call sequence (state",
        |i| i.derivative(&y, &x, &[1.0; 2]).unwrap_err(),
    );
}
