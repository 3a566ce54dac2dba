//! The checks every FMU crate runs on its shared object: the call-sequence matrix
//! (every function in every reachable state against [`super::standard`]), recovery from
//! the error states, panic safety (with the fault-injection build), and argument
//! validation. [`conformance_tests!`](crate::conformance_tests) turns them into
//! `#[test]`s.

use std::ffi::CString;
use std::ptr;

use super::*;

/// The reachable states of an interface, in the order the matrix visits them.
pub fn states(spec: &Spec, me: bool) -> Vec<State> {
    use State::*;
    let mut v = vec![Instantiated, InitializationMode];
    if me {
        v.extend([EventMode, ContinuousTimeMode]);
    } else {
        v.push(StepComplete);
        if spec.diverge.is_some() {
            v.push(StepFailed);
        }
    }
    v.extend([Terminated, Error, Fatal]);
    v
}

/// Functions that are allowed in a state but that no FMU of the layer provides (its
/// capability flags say so): `fmi2Error` is their answer wherever they are allowed.
const NOT_PROVIDED: [&str; 2] = [
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
];

/// Whether `function` is one the FMU does not provide: `NOT_PROVIDED`, and
/// `fmi2GetDirectionalDerivative` unless the model description declares
/// `providesDirectionalDerivative` (then a call with valid arguments must succeed).
pub fn not_provided(spec: &Spec, function: &str) -> bool {
    NOT_PROVIDED.contains(&function)
        || (function == "fmi2GetDirectionalDerivative" && !spec.info.directional_derivatives)
}

/// Every one of the 44 functions, in every reachable state of every interface, each on
/// a fresh instance: a call the standard's table forbids returns `fmi2Error`, logs
/// "illegal call sequence" and leaves the instance in the Error state (fatal stays
/// fatal); an allowed call is never refused for the sequence (with valid arguments,
/// only the functions the FMU does not provide return `fmi2Error`).
pub fn call_sequence_matrix(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let mut report = Vec::new();
    let (mut calls, mut allowed_n, mut forbidden_n, mut other_n) = (0, 0, 0, 0);
    for me in spec.interfaces() {
        let donor = Donor::new(fmu, me);
        let fault_donor = Donor::new(Fmu::fault_injection(spec), me);
        let table = if me { "ME" } else { "CS" };
        for state in states(spec, me) {
            let donor = if state == State::Fatal {
                &fault_donor
            } else {
                &donor
            };
            let (mut a, mut fb, mut other) = (0, 0, 0);
            for function in FUNCTIONS {
                let mut inst = fmu.reach("matrix", me, state).expect("reachable");
                let before = inst.logs().len();
                calls += 1;
                let s = match call(function, &mut inst, donor) {
                    Called::Status(s) => s,
                    Called::NoInstance | Called::Freed => {
                        other += 1;
                        continue;
                    }
                };
                let new = inst.logs_since(before);
                let illegal = s == ERROR && new.iter().any(|m| m.contains(ILLEGAL));
                let what = format!("{table} {state:?} {function} -> {s}: {new:#?}");
                if standard::allowed(me, state, function) {
                    a += 1;
                    assert!(!illegal, "allowed, but refused: {what}");
                    assert_ne!(s, FATAL, "{what}");
                    if s == ERROR {
                        assert!(not_provided(spec, function), "{what}");
                        assert!(!new.is_empty(), "an error without a log line: {what}");
                    }
                } else {
                    fb += 1;
                    assert!(illegal, "forbidden, but not refused: {what}");
                    if state == State::Fatal {
                        inst.assert_fatal_state();
                    } else {
                        inst.assert_error_state();
                    }
                }
            }
            allowed_n += a;
            forbidden_n += fb;
            other_n += other;
            report.push(format!(
                "{table} {state:?}: {a} allowed, {fb} forbidden, {other} without status"
            ));
        }
    }
    println!(
        "{}: {calls} calls, {allowed_n} allowed, {forbidden_n} forbidden, {other_n} without \
         status (fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate, fmi2FreeInstance)\n{}",
        spec.package,
        report.join("\n")
    );
}

/// After an `fmi2Error` the instance allows only what the Error column allows; then
/// `fmi2Reset` brings it back to Instantiated and a re-initialised run gives the same
/// results, bit for bit, as a fresh instance.
pub fn error_then_reset_reruns(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for me in spec.interfaces() {
        let run = |i: &mut Inst| -> Vec<f64> {
            i.initialized();
            if me {
                i.ok(unsafe { fmu.b.fmi2EnterContinuousTimeMode(i.c) });
                let mut dx = vec![0.0; spec.info.n_states];
                i.ok(unsafe { fmu.b.fmi2GetDerivatives(i.c, dx.as_mut_ptr(), dx.len()) });
                dx.push(i.get_real(spec.output).unwrap());
                dx
            } else {
                i.ok(i.set_real(spec.input, 0.5));
                (0..5)
                    .map(|_| {
                        i.step_ok();
                        i.get_real(spec.output).unwrap()
                    })
                    .collect()
            }
        };
        let expected = run(&mut fmu.instance("reference", me));
        let mut i = fmu.reach("reset", me, State::Error).unwrap();
        i.assert_error_state();
        i.ok(unsafe { fmu.b.fmi2Reset(i.c) });
        // Instantiated: fmi2GetReal is not allowed there, fmi2SetupExperiment is.
        let mut v = 0.0;
        assert!(i.illegal(|i| unsafe { fmu.b.fmi2GetReal(i.c, &spec.input, 1, &mut v) }));
        i.ok(unsafe { fmu.b.fmi2Reset(i.c) });
        i.time = 0.0;
        assert_eq!(run(&mut i), expected, "{:#?}", i.logs());
    }
}

/// From the Error state, `fmi2SetFMUstate` with a state taken before the error resumes
/// the simulation (FMI 2.0 section 2.1.3, `fmi2Error`).
pub fn error_then_set_fmu_state_resumes(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let mut i = fmu.reach("restore", false, State::StepComplete).unwrap();
    i.step_ok();
    let saved = i.get_state();
    let t = i.time;
    i.step_ok();
    let expected = i.get_real(spec.output).unwrap();
    i.expect(ERROR, "communicationStepSize", |i| unsafe {
        fmu.b.fmi2DoStep(i.c, i.time, 0.0, 1)
    });
    i.assert_error_state();
    i.ok(unsafe { fmu.b.fmi2SetFMUstate(i.c, saved) });
    i.time = t;
    i.step_ok();
    assert_eq!(i.get_real(spec.output), Ok(expected));
    let mut saved = saved;
    i.ok(unsafe { fmu.b.fmi2FreeFMUstate(i.c, &mut saved) });
}

/// stepFailed (after `fmi2Discard`): the status functions answer (terminated, last
/// successful time), `fmi2DoStep` is refused, `fmi2Terminate` and `fmi2Reset` work.
pub fn step_failed_reports_and_resets(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let Some(mut i) = fmu.reach("failed", false, State::StepFailed) else {
        return;
    };
    assert!(
        i.logs().iter().any(|(_, m)| m.contains("discarded")),
        "{:#?}",
        i.logs()
    );
    let mut terminated = 0;
    i.ok(unsafe {
        fmu.b
            .fmi2GetBooleanStatus(i.c, f::fmi2StatusKind_fmi2Terminated, &mut terminated)
    });
    assert_eq!(terminated, 1);
    let mut t = f64::NAN;
    i.ok(unsafe {
        fmu.b
            .fmi2GetRealStatus(i.c, f::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)
    });
    assert_eq!(t, i.time);
    i.ok(unsafe { fmu.b.fmi2Terminate(i.c) });
    i.ok(unsafe { fmu.b.fmi2Reset(i.c) });
    i.time = 0.0;
    i.initialized();
    i.step_ok();
}

// ---------------------------------------------------------------- panic safety

/// Functions made to panic (fault-injection build), with the state they are called in.
fn panicking_calls(me: bool) -> Vec<(&'static str, State)> {
    use State::*;
    let mut v = vec![
        ("fmi2SetupExperiment", Instantiated),
        ("fmi2ExitInitializationMode", InitializationMode),
        ("fmi2SetReal", Instantiated),
        ("fmi2GetReal", InitializationMode),
        ("fmi2GetFMUstate", Instantiated),
    ];
    if me {
        v.extend([
            ("fmi2GetDerivatives", EventMode),
            ("fmi2SetContinuousStates", ContinuousTimeMode),
            ("fmi2EnterContinuousTimeMode", EventMode),
        ]);
    } else {
        v.extend([
            ("fmi2DoStep", StepComplete),
            ("fmi2Terminate", StepComplete),
        ]);
    }
    v
}

/// A panic inside a call (where the model's hooks run) returns `fmi2Fatal` with a log
/// line, the process goes on, the instance then refuses everything (only
/// `fmi2FreeInstance` remains), and other instances are unaffected.
pub fn panic_becomes_fatal(spec: &'static Spec) {
    let fmu = Fmu::fault_injection(spec);
    for me in spec.interfaces() {
        let donor = Donor::new(fmu, me);
        let mut bystander = fmu.reach("bystander", me, State::Instantiated).unwrap();
        bystander.initialized();
        for (function, state) in panicking_calls(me) {
            let name = format!("{}{function}", fmi2_export_fault_prefix());
            let mut i = fmu.reach_named(&name, me, state).unwrap();
            let before = i.logs().len();
            let Called::Status(s) = call(function, &mut i, &donor) else {
                unreachable!()
            };
            let new = i.logs_since(before);
            assert_eq!(s, FATAL, "{function}: {new:#?}");
            assert!(
                new.iter()
                    .any(|m| m.contains(function) && m.contains("panic")),
                "{function}: {new:#?}"
            );
            i.assert_fatal_state();
            for other in FUNCTIONS {
                let before = i.logs().len();
                if let Called::Status(s) = call(other, &mut i, &donor) {
                    let refused = i.logs_since(before).iter().any(|m| m.contains(ILLEGAL));
                    assert!(s == ERROR && refused, "{function} then {other}: {s}");
                }
            }
            i.free();
        }
        if !me {
            bystander.step_ok();
        }
    }
}

/// The product build has no fault injection: the magic instance name does nothing.
pub fn product_has_no_fault_injection(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for function in ["fmi2ExitInitializationMode", "fmi2DoStep", "fmi2GetReal"] {
        let mut i = fmu.named(&format!("{}{function}", fmi2_export_fault_prefix()), false);
        i.initialized();
        i.step_ok();
        i.get_real(spec.output).unwrap();
    }
}

// ---------------------------------------------------------------- argument validation

/// The name of the variable `vr` of base type Real.
fn real_name(spec: &Spec, vr: u32) -> &'static str {
    spec.info.real(vr).expect("a Real variable").name
}

/// NULL instance: every function that takes one returns `fmi2Error` (there is no logger
/// to report to) and nothing crashes.
pub fn null_instance(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for me in spec.interfaces() {
        let donor = Donor::new(fmu, me);
        let mut null = Inst {
            fmu,
            c: ptr::null_mut(),
            name: "NULL".into(),
            me,
            time: 0.0,
        };
        for function in FUNCTIONS {
            if let Called::Status(s) = call(function, &mut null, &donor) {
                assert_eq!(s, ERROR, "{function}(NULL)");
            }
        }
        // fmi2FreeInstance(NULL) on drop: a no-op.
    }
}

/// NULL `vr[]` or `value[]` with `nvr > 0`: `fmi2Error`, logged, for all eight get/set
/// functions.
pub fn null_arrays(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let vr = [spec.input];
    for null_vr in [true, false] {
        let vr_p = if null_vr { ptr::null() } else { vr.as_ptr() };
        let needle = if null_vr {
            "vr[] is NULL"
        } else {
            "value[] is NULL"
        };
        type Call = unsafe fn(&Fmi2Binding, fmi2Component, *const u32) -> fmi2Status;
        let calls: [(&str, Call); 8] = [
            ("GetReal", |b, c, vr| unsafe {
                b.fmi2GetReal(
                    c,
                    vr,
                    1,
                    if vr.is_null() {
                        &mut 0.0
                    } else {
                        ptr::null_mut()
                    },
                )
            }),
            ("GetInteger", |b, c, vr| unsafe {
                b.fmi2GetInteger(
                    c,
                    vr,
                    1,
                    if vr.is_null() {
                        &mut 0
                    } else {
                        ptr::null_mut()
                    },
                )
            }),
            ("GetBoolean", |b, c, vr| unsafe {
                b.fmi2GetBoolean(
                    c,
                    vr,
                    1,
                    if vr.is_null() {
                        &mut 0
                    } else {
                        ptr::null_mut()
                    },
                )
            }),
            ("GetString", |b, c, vr| unsafe {
                let mut s: f::fmi2String = ptr::null();
                b.fmi2GetString(
                    c,
                    vr,
                    1,
                    if vr.is_null() {
                        &mut s
                    } else {
                        ptr::null_mut()
                    },
                )
            }),
            ("SetReal", |b, c, vr| unsafe {
                b.fmi2SetReal(c, vr, 1, if vr.is_null() { &0.0 } else { ptr::null() })
            }),
            ("SetInteger", |b, c, vr| unsafe {
                b.fmi2SetInteger(c, vr, 1, if vr.is_null() { &0 } else { ptr::null() })
            }),
            ("SetBoolean", |b, c, vr| unsafe {
                b.fmi2SetBoolean(c, vr, 1, if vr.is_null() { &0 } else { ptr::null() })
            }),
            ("SetString", |b, c, vr| unsafe {
                b.fmi2SetString(
                    c,
                    vr,
                    1,
                    if vr.is_null() {
                        &c"".as_ptr()
                    } else {
                        ptr::null()
                    },
                )
            }),
        ];
        for (name, f) in calls {
            let i = fmu.reach(name, false, State::StepComplete).unwrap();
            i.expect(ERROR, needle, |i| unsafe { f(&fmu.b, i.c, vr_p) });
        }
    }
}

/// Unknown value references, and a Real's reference used with the other base types.
pub fn unknown_and_wrong_type_references(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let unknown = 999_999;
    let b = &fmu.b;
    let fresh = || fmu.reach("vr", false, State::StepComplete).unwrap();
    fresh().expect(ERROR, "unknown Real value reference 999999", |i| unsafe {
        b.fmi2GetReal(i.c, &unknown, 1, &mut 0.0)
    });
    fresh().expect(ERROR, "unknown Real value reference 999999", |i| unsafe {
        b.fmi2SetReal(i.c, &unknown, 1, &0.0)
    });
    // The input's reference is a Real, and no Integer/Boolean/String has it.
    let (vr, name) = (spec.input, real_name(spec, spec.input));
    let is_real = format!("`{name}` is Real");
    fresh().expect(ERROR, &is_real, |i| unsafe {
        b.fmi2GetInteger(i.c, &vr, 1, &mut 0)
    });
    fresh().expect(ERROR, &is_real, |i| unsafe {
        b.fmi2GetBoolean(i.c, &vr, 1, &mut 0)
    });
    fresh().expect(ERROR, &is_real, |i| unsafe {
        let mut s: f::fmi2String = ptr::null();
        b.fmi2GetString(i.c, &vr, 1, &mut s)
    });
    fresh().expect(ERROR, &is_real, |i| unsafe {
        b.fmi2SetInteger(i.c, &vr, 1, &1)
    });
}

/// What may not be set: an output after initialisation (and a calculated one ever), a
/// fixed parameter after initialisation, a calculatedParameter ever.
pub fn variables_that_may_not_be_set(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let cannot = |state: State, vr: u32| {
        let i = fmu.reach("set", false, state).unwrap();
        let name = format!("cannot set `{}`", real_name(spec, vr));
        i.expect(ERROR, &name, |i| i.set_real(vr, 1.0));
    };
    cannot(State::StepComplete, spec.output);
    if let Some(p) = spec.fixed_parameter {
        cannot(State::StepComplete, p);
        // ... but it can be set before.
        let i = fmu.reach("set", false, State::Instantiated).unwrap();
        i.ok(i.set_real(p, real_start(spec, p)));
    }
    if let Some(p) = spec.calculated_parameter {
        for state in [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
        ] {
            cannot(state, p);
        }
    }
}

/// The start value of the Real `vr` from the table.
fn real_start(spec: &Spec, vr: u32) -> f64 {
    match spec.info.real(vr).map(|v| v.kind) {
        Some(model_description::Kind::Real { start: Some(s), .. }) => s,
        _ => panic!("no Real with a start value at {vr}"),
    }
}

/// NaN and ±Inf for an input (after initialisation) and a parameter (before).
pub fn non_finite_values(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let mut cases = vec![(State::StepComplete, spec.input)];
    cases.extend(spec.fixed_parameter.map(|p| (State::Instantiated, p)));
    for (state, vr) in cases {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let i = fmu.reach("nonfinite", false, state).unwrap();
            i.expect(ERROR, "is not finite", |i| i.set_real(vr, value));
        }
    }
}

/// A fixed parameter out of its declared bounds (-1 for one that must be > 0) is refused
/// when it is set, with a message naming it and the bound; the instance is then in the
/// Error state, and fmi2Reset recovers it.
pub fn invalid_parameter_is_refused(spec: &'static Spec) {
    let Some(p) = spec.fixed_parameter else {
        return;
    };
    let fmu = Fmu::product(spec);
    let i = fmu.reach("badparam", false, State::Instantiated).unwrap();
    let message = format!(
        "-1.0 is out of bounds for `{}`: it must be > 0",
        real_name(spec, p)
    );
    i.expect(ERROR, &message, |i| i.set_real(p, -1.0));
    i.assert_error_state();
    i.ok(unsafe { fmu.b.fmi2Reset(i.c) });
    i.ok(i.set_real(p, 1.0));
}

/// Zero, negative, NaN and infinite step sizes; a NaN or wrong communication point.
pub fn bad_steps(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for h in [0.0, -spec.step, f64::NAN, f64::INFINITY] {
        let i = fmu.reach("h", false, State::StepComplete).unwrap();
        i.expect(ERROR, "communicationStepSize", |i| unsafe {
            fmu.b.fmi2DoStep(i.c, 0.0, h, 1)
        });
    }
    for t in [f64::NAN, 1.0, -1.0] {
        let i = fmu.reach("t", false, State::StepComplete).unwrap();
        i.expect(ERROR, "currentCommunicationPoint", |i| unsafe {
            fmu.b.fmi2DoStep(i.c, t, spec.step, 1)
        });
    }
}

/// A step that would end after the stop time of `fmi2SetupExperiment`.
pub fn step_past_stop_time(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let mut i = fmu.instance("stop", false);
    i.ok(i.setup(Some(1.5 * spec.step)));
    i.ok(unsafe { fmu.b.fmi2EnterInitializationMode(i.c) });
    i.ok(unsafe { fmu.b.fmi2ExitInitializationMode(i.c) });
    i.step_ok();
    i.expect(ERROR, "stopTime", |i| unsafe {
        fmu.b.fmi2DoStep(i.c, i.time, spec.step, 1)
    });
}

/// Resource URIs with spaces or percent-encoding (and `visible = true`) instantiate.
pub fn unusual_resource_uris_and_visible(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let guid = spec.guid();
    for (uri, visible) in [
        (c"file:///tmp/my%20fmu/resources", false),
        (c"file:///tmp/my fmu/resources", false),
        (c"file:///tmp/%E2%82%AC%25/resources/", false),
        (c"file:/tmp/x/resources", false),
        (c"file:///tmp/x/resources", true),
    ] {
        let name = format!("uri {}", uri.to_string_lossy());
        let c = fmu.instantiate_raw(
            Some(&name),
            false,
            Some(&guid),
            Some(uri),
            Some(&callbacks()),
            visible,
        );
        assert!(!c.is_null(), "{uri:?}: {:#?}", logs(&name));
        let mut i = Inst {
            fmu,
            c,
            name,
            me: false,
            time: 0.0,
        };
        i.initialized();
        i.step_ok();
    }
}

/// Wrong or NULL GUID, NULL or empty instance name: NULL, with a log line.
pub fn bad_instantiation_arguments(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let guid = spec.guid();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let cb = callbacks();
    let null = |name: &str, guid: Option<&std::ffi::CStr>, needle: &str| {
        let c = fmu.instantiate_raw(Some(name), false, guid, None, Some(&cb), false);
        assert!(c.is_null());
        assert!(
            logs(name)
                .iter()
                .any(|(l, m)| *l == log::Level::Error && m.contains(needle)),
            "{name}: {:#?}",
            logs(name)
        );
    };
    null("wrong guid", Some(&wrong), "fmuGUID");
    null("null guid", None, "fmuGUID NULL");
    null("", Some(&guid), "instanceName is empty");
    let c = fmu.instantiate_raw(None, false, Some(&guid), None, Some(&cb), false);
    assert!(c.is_null());
    assert!(
        logs("")
            .iter()
            .any(|(_, m)| m.contains("instanceName is NULL"))
    );
}

/// An FMU without Model Exchange instantiated as one: NULL, with a log line.
pub fn model_exchange_when_not_provided(spec: &'static Spec) {
    if spec.info.model_exchange {
        return;
    }
    let fmu = Fmu::product(spec);
    let guid = spec.guid();
    let name = "as ME";
    let c = fmu.instantiate_raw(
        Some(name),
        true,
        Some(&guid),
        None,
        Some(&callbacks()),
        false,
    );
    assert!(c.is_null());
    assert!(
        logs(name)
            .iter()
            .any(|(_, m)| m.contains("does not support Model Exchange")),
        "{:#?}",
        logs(name)
    );
}

/// NULL callbacks struct, or a NULL logger in it: NULL, no crash (nothing to log to).
pub fn null_callbacks_or_logger(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let guid = spec.guid();
    for me in spec.interfaces() {
        let c = fmu.instantiate_raw(Some("no callbacks"), me, Some(&guid), None, None, false);
        assert!(c.is_null());
        let no_logger = f::fmi2CallbackFunctions {
            logger: None,
            ..callbacks()
        };
        let c = fmu.instantiate_raw(
            Some("no logger"),
            me,
            Some(&guid),
            None,
            Some(&no_logger),
            false,
        );
        assert!(c.is_null());
    }
}

/// `fmi2SetDebugLogging` with an unknown category: `fmi2Error`, logged; known ones and
/// none at all are accepted.
pub fn debug_logging_categories(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let i = fmu.instance("logging", false);
    let known = [c"logEvents".as_ptr(), c"logStatusError".as_ptr()];
    i.ok(unsafe {
        fmu.b
            .fmi2SetDebugLogging(i.c, 1, known.len(), known.as_ptr())
    });
    i.ok(unsafe { fmu.b.fmi2SetDebugLogging(i.c, 0, 0, ptr::null()) });
    let bogus = [c"logEvents".as_ptr(), c"logBogus".as_ptr()];
    i.expect(ERROR, "unknown log category `logBogus`", |i| unsafe {
        fmu.b
            .fmi2SetDebugLogging(i.c, 1, bogus.len(), bogus.as_ptr())
    });
    let i = fmu.instance("logging", false);
    i.expect(ERROR, "categories[] is NULL", |i| unsafe {
        fmu.b.fmi2SetDebugLogging(i.c, 1, 2, ptr::null())
    });
}

/// `fmi2GetDirectionalDerivative` (FMI 2.0 section 2.1.9). Not declared: `fmi2Error`,
/// "not supported", whatever the arguments. Declared: [`Spec::partial`] is computed (a
/// finite value) after initialisation in every interface, and an unknown value
/// reference, a non-finite seed and each NULL array with a non-zero length are
/// `fmi2Error` with a message naming the argument, never a crash.
pub fn directional_derivative_arguments(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let b = &fmu.b;
    let (unknown, known) = spec.partial();
    let fresh = || fmu.reach("partials", false, State::StepComplete).unwrap();
    let call = |i: &Inst, u: *const u32, k: *const u32, seed: *const f64, out: *mut f64| unsafe {
        b.fmi2GetDirectionalDerivative(i.c, u, 1, k, 1, seed, out)
    };
    let mut out = [f64::NAN];
    if !spec.info.directional_derivatives {
        fresh().expect(ERROR, "not supported (providesDirectionalDerivative", |i| {
            call(i, &unknown, &known, &1.0, out.as_mut_ptr())
        });
        return;
    }
    for me in spec.interfaces() {
        let state = if me {
            State::EventMode
        } else {
            State::StepComplete
        };
        let i = fmu.reach("partials", me, state).unwrap();
        i.ok(call(&i, &unknown, &known, &1.0, out.as_mut_ptr()));
        assert!(out[0].is_finite(), "{}: {out:?}", i.name);
    }
    let bad = 999_999;
    fresh().expect(
        ERROR,
        "vUnknown_ref[0]: unknown Real value reference 999999",
        |i| call(i, &bad, &known, &1.0, out.as_mut_ptr()),
    );
    fresh().expect(
        ERROR,
        "vKnown_ref[0]: unknown Real value reference 999999",
        |i| call(i, &unknown, &bad, &1.0, out.as_mut_ptr()),
    );
    for seed in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let needle = format!("dvKnown[0] = {seed} is not finite");
        fresh().expect(ERROR, &needle, |i| {
            call(i, &unknown, &known, &seed, out.as_mut_ptr())
        });
    }
    let cases: [(&str, [bool; 4]); 4] = [
        ("vUnknown_ref[] is NULL", [true, false, false, false]),
        ("vKnown_ref[] is NULL", [false, true, false, false]),
        ("dvKnown[] is NULL", [false, false, true, false]),
        ("dvUnknown[] is NULL", [false, false, false, true]),
    ];
    for (needle, [u, k, s, o]) in cases {
        fresh().expect(ERROR, needle, |i| {
            call(
                i,
                if u { ptr::null() } else { &unknown },
                if k { ptr::null() } else { &known },
                if s { ptr::null() } else { &1.0 },
                if o { ptr::null_mut() } else { out.as_mut_ptr() },
            )
        });
    }
}

/// The argument-validation cases, by test name (for the report).
pub const ARGUMENT_CASES: [&str; 15] = [
    "null_instance",
    "null_arrays",
    "unknown_and_wrong_type_references",
    "variables_that_may_not_be_set",
    "non_finite_values",
    "invalid_parameter_is_refused",
    "bad_steps",
    "step_past_stop_time",
    "unusual_resource_uris_and_visible",
    "bad_instantiation_arguments",
    "model_exchange_when_not_provided",
    "null_callbacks_or_logger",
    "debug_logging_categories",
    "directional_derivative_arguments",
    "panic_becomes_fatal",
];

/// One `#[test]` per check, for the FMU `spec()` (a `fn() -> &'static Spec`).
#[macro_export]
macro_rules! conformance_tests {
    ($spec:path) => {
        $crate::conformance_tests!(@tests $spec;
            call_sequence_matrix error_then_reset_reruns error_then_set_fmu_state_resumes
            step_failed_reports_and_resets panic_becomes_fatal product_has_no_fault_injection
            null_instance null_arrays unknown_and_wrong_type_references
            variables_that_may_not_be_set non_finite_values invalid_parameter_is_refused
            bad_steps step_past_stop_time unusual_resource_uris_and_visible
            bad_instantiation_arguments model_exchange_when_not_provided null_callbacks_or_logger
            debug_logging_categories directional_derivative_arguments);
    };
    (@tests $spec:path; $($name:ident)*) => {
        $(
            #[test]
            fn $name() {
                $crate::fmi2::checks::$name($spec());
            }
        )*
    };
}
