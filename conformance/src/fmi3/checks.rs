//! The FMI 3.0 checks every FMU crate runs on its shared object: the call-sequence
//! matrix (every function in every reachable state against [`super::standard`]),
//! recovery from the Error state, FMU states, panic safety (with the fault-injection
//! build), argument validation and instances on many threads.
//! [`conformance3_tests!`](crate::conformance3_tests) turns them into `#[test]`s.

use std::ffi::CString;
use std::ops::AddAssign;
use std::ptr;

use super::*;
use crate::fmi2;

/// The reachable states of an interface, in the order the matrix visits them.
pub fn states(spec: &Spec, me: bool) -> Vec<State> {
    use State::*;
    let mut v = vec![Instantiated, InitializationMode];
    if me {
        v.extend([EventMode, ContinuousTimeMode]);
    } else {
        v.push(StepMode);
        if spec.diverge.is_some() {
            v.push(StepDiscarded);
        }
    }
    v.extend([Terminated, Error, Fatal]);
    v
}

/// The partial-derivative functions: provided exactly when the model description
/// declares `providesDirectionalDerivatives` and `providesAdjointDerivatives`
/// ([`ModelInfo::directional_derivatives`](model_description::ModelInfo)).
pub const PARTIAL_DERIVATIVES: [&str; 2] =
    ["fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"];

/// Whether `function` is one the FMU does not provide: [`NOT_PROVIDED`], and
/// [`PARTIAL_DERIVATIVES`] unless the model description declares them (then a call
/// with valid arguments must succeed).
pub fn not_provided(spec: &Spec, function: &str) -> bool {
    NOT_PROVIDED.contains(&function)
        || (!spec.info.directional_derivatives && PARTIAL_DERIVATIVES.contains(&function))
}

/// Functions that are allowed in a state but that no FMU of the layer provides (its
/// capability flags say so, or it has nothing they could apply to): `fmi3Error`, with a
/// log line, is their answer wherever they are allowed.
pub const NOT_PROVIDED: [&str; 8] = [
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3GetOutputDerivatives",
    "fmi3EnterStepMode",
    "fmi3ActivateModelPartition",
];

/// Calls of the matrix, by outcome.
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    allowed: usize,
    forbidden: usize,
    without_status: usize,
}

impl Counts {
    fn calls(self) -> usize {
        self.allowed + self.forbidden + self.without_status
    }
}

impl AddAssign for Counts {
    fn add_assign(&mut self, o: Self) {
        self.allowed += o.allowed;
        self.forbidden += o.forbidden;
        self.without_status += o.without_status;
    }
}

/// Every one of the 75 functions, in every reachable state of every interface, each on
/// a fresh instance: a call the standard forbids returns `fmi3Error`, logs
/// "`<function>`: illegal call sequence (state `<state>`)" and leaves the instance in
/// the Error state (Fatal stays Fatal); an allowed call is never refused for the
/// sequence (with valid arguments, only the functions the FMU does not provide return
/// `fmi3Error`, with a log line).
pub fn call_sequence_matrix3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let (mut report, mut failures) = (Vec::new(), Vec::new());
    for me in spec.interfaces() {
        let table = if me { "ME" } else { "CS" };
        assert_eq!(standard::functions(me), FUNCTIONS3, "{table} table rows");
        let donor = Donor::new(fmu, me);
        let fault_donor = Donor::new(Fmu::fault_injection(spec), me);
        let mut total = Counts::default();
        let mut lines = Vec::new();
        for state in states(spec, me) {
            let donor = if state == State::Fatal {
                &fault_donor
            } else {
                &donor
            };
            let counts = matrix_column(fmu, me, state, donor, &mut failures);
            lines.push(format!(
                "  {table} {state:?}: {} allowed, {} forbidden, {} without status",
                counts.allowed, counts.forbidden, counts.without_status
            ));
            total += counts;
        }
        report.push(format!(
            "{} FMI 3.0 {table}: {} calls, {} allowed, {} forbidden, {} without status \
             (fmi3GetVersion, fmi3Instantiate*, fmi3FreeInstance)\n{}",
            spec.package,
            total.calls(),
            total.allowed,
            total.forbidden,
            total.without_status,
            lines.join("\n")
        ));
    }
    println!("{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "{} cells disagree with the standard:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The matrix's column of `state`: every function on a fresh instance; the cells that
/// disagree with the standard are added to `failures`.
fn matrix_column(
    fmu: &Fmu,
    me: bool,
    state: State,
    donor: &Donor,
    failures: &mut Vec<String>,
) -> Counts {
    let mut counts = Counts::default();
    for function in FUNCTIONS3 {
        match matrix_cell(fmu, me, state, function, donor) {
            Ok(None) => counts.without_status += 1,
            Ok(Some(true)) => counts.allowed += 1,
            Ok(Some(false)) => counts.forbidden += 1,
            Err(failure) => failures.push(failure),
        }
    }
    counts
}

/// Check one cell: `Some(allowed)`, or `None` for a function without a status; `Err`
/// says how the FMU disagrees with the standard.
fn matrix_cell(
    fmu: &Fmu,
    me: bool,
    state: State,
    function: &str,
    donor: &Donor,
) -> Result<Option<bool>, String> {
    let mut inst = fmu.reach("matrix3", me, state).expect("reachable");
    let before = inst.logs().len();
    let Called::Status(s) = call(function, &mut inst, donor) else {
        return Ok(None);
    };
    let new = inst.logs_since(before);
    let illegal = s == ERROR && new.iter().any(|m| m.contains(ILLEGAL));
    let table = if me { "ME" } else { "CS" };
    let what = format!("{table} {state:?} {function} -> {s}: {new:?}");
    let fail = |why: &str| Err(format!("{why}: {what}"));
    if standard::allowed(me, state, function) {
        if illegal {
            return fail("allowed, but refused");
        }
        if s == FATAL || (s == ERROR && !not_provided(fmu.spec, function)) {
            return fail("allowed, valid arguments, but failed");
        }
        if s == ERROR && new.is_empty() {
            return fail("an error without a log line");
        }
        return Ok(Some(true));
    }
    if !illegal {
        return fail("forbidden, but not refused");
    }
    let line = format!("{function}: {ILLEGAL} (state {state:?})");
    if !new.iter().any(|m| m.contains(&line)) {
        return fail(&format!("{line:?} not logged"));
    }
    if state == State::Fatal {
        inst.assert_fatal_state();
    } else {
        inst.assert_error_state();
    }
    Ok(Some(false))
}

/// The bits of `values` (for comparisons that must be bit for bit).
fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// A run from Instantiated with the spec's input at 0.5: (CS) the output after each of
/// five steps, (ME) the derivatives and the output in Continuous-Time Mode.
fn rerun(i: &mut Inst) -> Vec<u64> {
    let (b, spec) = (&i.fmu.b, i.fmu.spec);
    let (input, output) = (vr3(spec, spec.input), vr3(spec, spec.output));
    i.initialized();
    if i.me {
        i.ok(unsafe { b.fmi3EnterContinuousTimeMode(i.c) });
        i.ok(i.set_f64(input, 0.5));
        let mut dx = vec![0.0; spec.info.n_states];
        i.ok(unsafe { b.fmi3GetContinuousStateDerivatives(i.c, dx.as_mut_ptr(), dx.len()) });
        dx.push(i.get_f64(output).unwrap());
        return bits(&dx);
    }
    i.ok(i.set_f64(input, 0.5));
    let out: Vec<f64> = (0..5)
        .map(|_| {
            i.step_ok();
            i.get_f64(output).unwrap()
        })
        .collect();
    bits(&out)
}

/// In Instantiated every Real with a start value reads as it ("Get variable start
/// values", FMI 3.0.2 section 2.3.2; after `fmi3Reset` "all variables have their
/// default values").
fn start_values_read_back(i: &Inst) {
    let info = i.fmu.spec.info;
    for v in info.reals() {
        if let model_description::Kind::Real {
            start: Some(start), ..
        } = v.kind
        {
            let got = i.get_f64(info.fmi3_vr(v)).map(f64::to_bits);
            assert_eq!(got, Ok(start.to_bits()), "{}: {:#?}", v.name, i.logs());
        }
    }
}

/// An instance some way into a run (input set, a step taken), then put in the Error
/// state by an argument error.
fn error_mid_run(fmu: &Fmu, me: bool) -> Inst<'_> {
    let spec = fmu.spec;
    let input = vr3(spec, spec.input);
    let mut i = fmu.instance("reset3", me);
    i.initialized();
    i.ok(i.set_f64(input, 0.75));
    if me {
        i.ok(unsafe { fmu.b.fmi3EnterContinuousTimeMode(i.c) });
        euler_step(&mut i);
        i.expect(ERROR, "is not finite", |i| i.set_f64(input, f64::NAN));
    } else {
        i.step_ok();
        i.expect(ERROR, "communicationStepSize", |i| {
            i.do_step(i.time, -1.0).status
        });
    }
    i.assert_error_state();
    i
}

/// After an `fmi3Error` the instance allows only what the Error state allows; then
/// `fmi3Reset` brings it back to Instantiated (start values read back) and a rerun gives
/// the same results, bit for bit, as a fresh instance.
pub fn error_then_reset_reruns3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for me in spec.interfaces() {
        let expected = rerun(&mut fmu.instance("reference3", me));
        let mut i = error_mid_run(fmu, me);
        i.ok(unsafe { fmu.b.fmi3Reset(i.c) });
        start_values_read_back(&i);
        // Instantiated: fmi3ExitInitializationMode is not allowed there.
        assert!(i.illegal(|i| unsafe { fmu.b.fmi3ExitInitializationMode(i.c) }));
        i.assert_error_state();
        i.ok(unsafe { fmu.b.fmi3Reset(i.c) });
        i.time = 0.0;
        assert_eq!(rerun(&mut i), expected, "{:#?}", i.logs());
    }
}

// ---------------------------------------------------------------- FMU states

/// One explicit Euler step of the spec's size through the Model Exchange functions.
fn euler_step(i: &mut Inst) {
    let b = &i.fmu.b;
    let (nx, h) = (i.fmu.spec.info.n_states, i.fmu.spec.step);
    let (mut x, mut dx) = (vec![0.0; nx], vec![0.0; nx]);
    i.ok(unsafe { b.fmi3GetContinuousStates(i.c, x.as_mut_ptr(), nx) });
    i.ok(unsafe { b.fmi3GetContinuousStateDerivatives(i.c, dx.as_mut_ptr(), nx) });
    for (x, dx) in x.iter_mut().zip(&dx) {
        *x += h * dx;
    }
    i.time += h;
    i.ok(unsafe { b.fmi3SetTime(i.c, i.time) });
    i.ok(unsafe { b.fmi3SetContinuousStates(i.c, x.as_ptr(), nx) });
    let (mut enter, mut terminate) = (true, true);
    i.ok(unsafe { b.fmi3CompletedIntegratorStep(i.c, false, &mut enter, &mut terminate) });
    assert!(!enter && !terminate);
}

/// `n` steps (CS `fmi3DoStep`, ME Euler): the output and `time` after each, as bits.
fn advance(i: &mut Inst, n: usize) -> Vec<u64> {
    let output = vr3(i.fmu.spec, i.fmu.spec.output);
    let mut out = Vec::new();
    for _ in 0..n {
        if i.me {
            euler_step(i);
        } else {
            i.step_ok();
        }
        out.push(i.get_f64(output).unwrap());
        out.push(i.get_f64(model_description::FMI3_TIME_VR).unwrap());
    }
    bits(&out)
}

/// Get a state, step, serialise and deserialise it, set it, step again: the same
/// outputs, bit for bit (from the copy and from the original).
fn round_trip(fmu: &Fmu, me: bool) {
    let b = &fmu.b;
    let mut i = fmu.instance("state3", me);
    i.initialized();
    if me {
        i.ok(unsafe { b.fmi3EnterContinuousTimeMode(i.c) });
    }
    i.ok(i.set_f64(vr3(fmu.spec, fmu.spec.input), 0.25));
    advance(&mut i, 3);
    let (saved, t) = (i.get_state(), i.time);
    let ahead = advance(&mut i, 5);
    let copy = i.deserialize(&i.serialize(saved)).expect("its own bytes");
    for s in [copy, saved] {
        i.ok(unsafe { b.fmi3SetFMUState(i.c, s) });
        i.time = t;
        assert_eq!(advance(&mut i, 5), ahead, "me = {me}: {:#?}", i.logs());
    }
    i.free_state(copy);
    i.free_state(saved);
}

/// Serialised states that are not this FMU's, or not of this interface: `fmi3Error`
/// with a message, never a crash.
fn foreign_and_garbage_states(fmu: &Fmu) {
    let b = &fmu.b;
    let mut source = fmu.reach("source3", false, State::StepMode).unwrap();
    source.step_ok();
    let state = source.get_state();
    let real = source.serialize(state);
    let mut flipped = real.clone();
    flipped[real.len() / 2] ^= 0x40;
    let cases: [(&str, Vec<u8>); 5] = [
        ("empty", Vec::new()),
        ("zeros", vec![0; 64]),
        ("text", b"not an FMU state, just some bytes".to_vec()),
        ("truncated", real[..real.len() / 2].to_vec()),
        ("flipped", flipped),
    ];
    for (what, bytes) in cases {
        let i = fmu.reach(what, false, State::StepMode).unwrap();
        let mut s: fmi3FMUState = ptr::null_mut();
        i.expect(ERROR, "rejected serialized FMU state", |i| unsafe {
            b.fmi3DeserializeFMUState(i.c, bytes.as_ptr(), bytes.len(), &mut s)
        });
        assert!(s.is_null(), "{what}");
    }
    let i = fmu.reach("null state", false, State::StepMode).unwrap();
    i.expect(ERROR, "FMUstate", |i| unsafe {
        b.fmi3SetFMUState(i.c, ptr::null_mut())
    });
    if fmu.spec.info.model_exchange {
        other_interface_states(fmu, &real, state);
    }
    source.free_state(state);
}

/// A Co-Simulation state (bytes, handle) on a Model Exchange instance and the reverse.
fn other_interface_states(fmu: &Fmu, cs_bytes: &[u8], cs_state: fmi3FMUState) {
    let b = &fmu.b;
    let me = fmu.reach("me state", true, State::EventMode).unwrap();
    let me_state = me.get_state();
    let me_bytes = me.serialize(me_state);
    me.free_state(me_state);
    for (interface, bytes) in [(true, cs_bytes), (false, me_bytes.as_slice())] {
        let i = fmu
            .reach("other interface", interface, State::Instantiated)
            .unwrap();
        let mut s: fmi3FMUState = ptr::null_mut();
        i.expect(ERROR, "cannot be restored here", |i| unsafe {
            b.fmi3DeserializeFMUState(i.c, bytes.as_ptr(), bytes.len(), &mut s)
        });
    }
    me.expect(ERROR, "taken from a CoSimulation instance", |i| unsafe {
        b.fmi3SetFMUState(i.c, cs_state)
    });
}

/// FMU states round-trip bit for bit in every interface; foreign or garbage bytes are
/// refused.
pub fn fmu_state_round_trip3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for me in spec.interfaces() {
        round_trip(fmu, me);
    }
    foreign_and_garbage_states(fmu);
}

// ---------------------------------------------------------------- panic safety

/// A panic inside a call (where the model's hooks run) returns `fmi3Fatal` with a log
/// line naming the function, the process goes on, the instance then refuses everything
/// (only `fmi3FreeInstance` remains), and other instances are unaffected.
pub fn panic_becomes_fatal3(spec: &'static Spec) {
    let fmu = Fmu::fault_injection(spec);
    for me in spec.interfaces() {
        let donor = Donor::new(fmu, me);
        let mut bystander = fmu.instance("bystander3", me);
        bystander.initialized();
        let (function, state) = if me {
            ("fmi3GetContinuousStateDerivatives", State::EventMode)
        } else {
            ("fmi3DoStep", State::StepMode)
        };
        let name = format!(
            "{}{function}/{}",
            fmi2_export_fault_prefix(),
            unique_name("panic3")
        );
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
        for other in FUNCTIONS3 {
            let before = i.logs().len();
            if let Called::Status(s) = call(other, &mut i, &donor) {
                let refused = i.logs_since(before).iter().any(|m| m.contains(ILLEGAL));
                assert!(s == ERROR && refused, "{function} then {other}: {s}");
            }
        }
        i.free();
        let Called::Status(s) = call(function, &mut bystander, &donor) else {
            unreachable!()
        };
        bystander.ok(s);
    }
}

// ---------------------------------------------------------------- argument validation

/// A `fmi3*` call on an instance with the input's value reference.
type Case = fn(&Fmi3Binding, fmi3Instance, u32) -> fmi3Status;

/// NULL arrays with a non-zero length: `fmi3Error`, logged.
fn null_arrays3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let input = vr3(spec, spec.input);
    let cases: [(&str, Case); 9] = [
        ("GetFloat64 vr", |b, c, _| unsafe {
            b.fmi3GetFloat64(c, ptr::null(), 1, &mut 0.0, 1)
        }),
        ("GetFloat64 values", |b, c, vr| unsafe {
            b.fmi3GetFloat64(c, &vr, 1, ptr::null_mut(), 1)
        }),
        ("SetFloat64 vr", |b, c, _| unsafe {
            b.fmi3SetFloat64(c, ptr::null(), 1, &0.0, 1)
        }),
        ("SetFloat64 values", |b, c, vr| unsafe {
            b.fmi3SetFloat64(c, &vr, 1, ptr::null(), 1)
        }),
        ("GetInt32 vr", |b, c, _| unsafe {
            b.fmi3GetInt32(c, ptr::null(), 1, &mut 0, 1)
        }),
        ("GetInt64 vr", |b, c, _| unsafe {
            b.fmi3GetInt64(c, ptr::null(), 1, &mut 0, 1)
        }),
        ("SetBoolean vr", |b, c, _| unsafe {
            b.fmi3SetBoolean(c, ptr::null(), 1, &false, 1)
        }),
        ("GetFloat32 vr", |b, c, _| unsafe {
            b.fmi3GetFloat32(c, ptr::null(), 1, &mut 0.0, 1)
        }),
        ("DoStep terminateSimulation", |b, c, _| unsafe {
            let (mut e, mut r, mut t) = (false, false, 0.0);
            b.fmi3DoStep(c, 0.0, 1e-3, true, &mut e, ptr::null_mut(), &mut r, &mut t)
        }),
    ];
    for (what, case) in cases {
        let i = fmu.reach(what, false, State::StepMode).unwrap();
        i.expect(ERROR, "is NULL", |i| case(&fmu.b, i.c, input));
    }
    if spec.info.model_exchange {
        let i = fmu
            .reach("derivatives NULL", true, State::EventMode)
            .unwrap();
        let nx = spec.info.n_states;
        i.expect(ERROR, "is NULL", |i| unsafe {
            fmu.b
                .fmi3GetContinuousStateDerivatives(i.c, ptr::null_mut(), nx)
        });
    }
}

/// `nValues` other than `nValueReferences` (all variables are scalars).
fn value_count_mismatch3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let input = vr3(spec, spec.input);
    let i = fmu.reach("nValues", false, State::StepMode).unwrap();
    let mut v = [0.0; 2];
    i.expect(ERROR, "nValues = 2", |i| unsafe {
        fmu.b.fmi3GetFloat64(i.c, &input, 1, v.as_mut_ptr(), 2)
    });
    let i = fmu.reach("nValues", false, State::StepMode).unwrap();
    i.expect(ERROR, "nValues = 0", |i| unsafe {
        fmu.b.fmi3SetFloat64(i.c, &input, 1, v.as_ptr(), 0)
    });
}

/// Unknown value references, and a Float64's used with the functions of other types:
/// the message names the variable and its type.
fn unknown_and_wrong_type_references3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let b = &fmu.b;
    let fresh = || fmu.reach("vr3", false, State::StepMode).unwrap();
    let unknown = 999_999;
    fresh().expect(ERROR, "unknown value reference 999999", |i| unsafe {
        b.fmi3GetFloat64(i.c, &unknown, 1, &mut 0.0, 1)
    });
    fresh().expect(ERROR, "unknown value reference 999999", |i| unsafe {
        b.fmi3SetFloat64(i.c, &unknown, 1, &0.0, 1)
    });
    let vr = vr3(spec, spec.input);
    let name = format!("`{}`", real_name(spec, spec.input));
    let is = |ty| [name.as_str(), "Float64", ty];
    fresh().expect_all(ERROR, &is("Int32"), |i| unsafe {
        b.fmi3GetInt32(i.c, &vr, 1, &mut 0, 1)
    });
    fresh().expect_all(ERROR, &is("Int64"), |i| unsafe {
        b.fmi3GetInt64(i.c, &vr, 1, &mut 0, 1)
    });
    fresh().expect_all(ERROR, &is("Boolean"), |i| unsafe {
        b.fmi3GetBoolean(i.c, &vr, 1, &mut false, 1)
    });
    fresh().expect_all(ERROR, &is("Int32"), |i| unsafe {
        b.fmi3SetInt32(i.c, &vr, 1, &1, 1)
    });
    fresh().expect_all(ERROR, &is("Float32"), |i| unsafe {
        b.fmi3GetFloat32(i.c, &vr, 1, &mut 0.0, 1)
    });
}

/// `time` (value reference 0) is the independent variable: readable as a Float64, never
/// settable, and not of another type.
fn time_is_the_independent_variable3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let time = model_description::FMI3_TIME_VR;
    for state in [State::Instantiated, State::StepMode] {
        let i = fmu.reach("time3", false, state).unwrap();
        i.expect(ERROR, "`time` is the independent variable", |i| {
            i.set_f64(time, 1.0)
        });
    }
    let mut i = fmu.reach("time3", false, State::StepMode).unwrap();
    i.step_ok();
    i.step_ok();
    assert_eq!(i.get_f64(time).map(f64::to_bits), Ok(i.time.to_bits()));
    i.expect_all(ERROR, &["`time`", "Float64", "Int32"], |i| unsafe {
        fmu.b.fmi3GetInt32(i.c, &time, 1, &mut 0, 1)
    });
}

/// NaN and ±Inf for an input (in Step Mode) and a parameter (in Instantiated).
fn non_finite_values3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let mut cases = vec![(State::StepMode, spec.input)];
    cases.extend(spec.fixed_parameter.map(|p| (State::Instantiated, p)));
    for (state, vr) in cases {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let i = fmu.reach("nonfinite3", false, state).unwrap();
            i.expect_all(ERROR, &["is not finite", real_name(spec, vr)], |i| {
                i.set_f64(vr3(spec, vr), value)
            });
        }
    }
}

/// `r` is refused: NULL, and an error logged with its environment containing `needle`.
#[track_caller]
fn refused_instantiation(fmu: &Fmu, r: &Request, needle: &str) {
    let c = fmu.instantiate_raw(r);
    assert!(c.is_null(), "{r:?}");
    let log = logs(r.environment);
    assert!(
        log.iter().any(|(s, m)| *s == ERROR && m.contains(needle)),
        "{r:?}: no error containing {needle:?}: {log:#?}"
    );
}

/// Wrong or NULL instantiation token, empty or NULL instance name.
fn bad_instantiation_arguments3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    for me in spec.interfaces() {
        let request = || Request::new(spec, "bad request", me);
        let r = Request {
            token: Some(wrong.clone()),
            ..request()
        };
        refused_instantiation(fmu, &r, "instantiationToken {00000000");
        let r = Request {
            token: None,
            ..request()
        };
        refused_instantiation(fmu, &r, "instantiationToken NULL");
        let r = Request {
            name: Some(CString::default()),
            ..request()
        };
        refused_instantiation(fmu, &r, "instanceName is empty");
        let r = Request {
            name: None,
            ..request()
        };
        refused_instantiation(fmu, &r, "instanceName is NULL");
    }
}

/// What this FMU does not provide: Event Mode and intermediate update in Co-Simulation,
/// Model Exchange (the controller), Scheduled Execution.
fn unsupported_instantiation3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let r = Request {
        event_mode_used: true,
        ..Request::new(spec, "event mode", false)
    };
    refused_instantiation(fmu, &r, "hasEventMode");
    let r = Request {
        required_intermediate: vec![vr3(spec, spec.input)],
        ..Request::new(spec, "intermediate", false)
    };
    refused_instantiation(fmu, &r, "providesIntermediateUpdate");
    if !spec.info.model_exchange {
        let r = Request::new(spec, "as ME", true);
        refused_instantiation(fmu, &r, "does not support Model Exchange");
    }
    let (c, env) = instantiate_scheduled_execution(fmu, "scheduled");
    assert!(c.is_null());
    let log = logs(env);
    assert!(
        log.iter()
            .any(|(s, m)| *s == ERROR && m.contains("does not support Scheduled Execution")),
        "{log:#?}"
    );
}

/// `logMessage = NULL` is accepted: the instance works, errors are still errors, and
/// nothing is logged (there is nowhere to).
fn null_log_callback3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    for me in spec.interfaces() {
        let r = Request {
            log: false,
            ..Request::new(spec, "no logger", me)
        };
        let env = r.environment;
        let mut i = fmu.with(r);
        i.initialized();
        i.ok(i.set_f64(vr3(spec, spec.input), 0.1));
        if me {
            i.ok(unsafe { fmu.b.fmi3EnterContinuousTimeMode(i.c) });
            euler_step(&mut i);
        } else {
            i.step_ok();
            assert_eq!(i.do_step(i.time, -1.0).status, ERROR);
        }
        assert_eq!(i.set_f64(vr3(spec, spec.input), f64::NAN), ERROR);
        i.ok(unsafe { fmu.b.fmi3Reset(i.c) });
        assert!(logs(env).is_empty(), "{:#?}", logs(env));
    }
}

/// An instance of one version's functions refuses the other version's, with a message.
fn other_version_instances_are_refused3(spec: &'static Spec) {
    let (fmu2, fmu3) = (fmi2::Fmu::product(spec), Fmu::product(spec));
    let input3 = vr3(spec, spec.input);
    let mut i2 = fmu2.instance("fmi2 instance", false);
    i2.initialized();
    let calls: [(&str, Case); 3] = [
        ("fmi3GetFloat64", |b, c, vr| unsafe {
            b.fmi3GetFloat64(c, &vr, 1, &mut 0.0, 1)
        }),
        ("fmi3Terminate", |b, c, _| unsafe { b.fmi3Terminate(c) }),
        ("fmi3DoStep", |b, c, _| unsafe {
            let (mut e, mut r, mut t, mut l) = (false, false, false, 0.0);
            b.fmi3DoStep(c, 0.0, 1e-3, true, &mut e, &mut r, &mut t, &mut l)
        }),
    ];
    for (function, case) in calls {
        let needle = format!("{function}: this instance was created by the Fmi2 interface");
        i2.expect(fmi2::ERROR, &needle, |i| case(&fmu3.b, i.c, input3));
    }
    let i3 = fmu3.instance("fmi3 instance", false);
    let input2 = spec.input;
    i3.expect(
        ERROR,
        "fmi2SetReal: this instance was created by the Fmi3",
        |i| unsafe { fmu2.b.fmi2SetReal(i.c, &input2, 1, &0.0) },
    );
}

/// `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative` (FMI 3.0 section
/// 2.2.11). Not declared: `fmi3Error`, "not supported". Declared: [`Spec::partial`] is
/// computed (a finite value) after initialisation in every interface; an unknown value
/// reference, `time`, a non-finite seed, NULL arrays with a non-zero length and an
/// `nSeed` or `nSensitivity` other than the scalars' counts are `fmi3Error` with a
/// message naming the argument, never a crash.
fn partial_derivatives3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let b = &fmu.b;
    let (unknown, known) = spec.partial();
    let (unknown, known) = (vr3(spec, unknown), vr3(spec, known));
    let fresh = || fmu.reach("partials3", false, State::StepMode).unwrap();
    type Partial = unsafe fn(
        &Fmi3Binding,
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
    let functions: [(&str, Partial); 2] = [
        (
            "fmi3GetDirectionalDerivative",
            |b, c, u, nu, k, nk, s, ns, o, no| unsafe {
                b.fmi3GetDirectionalDerivative(c, u, nu, k, nk, s, ns, o, no)
            },
        ),
        (
            "fmi3GetAdjointDerivative",
            |b, c, u, nu, k, nk, s, ns, o, no| unsafe {
                b.fmi3GetAdjointDerivative(c, u, nu, k, nk, s, ns, o, no)
            },
        ),
    ];
    let mut out = [f64::NAN; 2];
    for (name, f) in functions {
        // One unknown, one known, one seed, one result, unless told otherwise.
        let call = |i: &Inst, u: *const u32, k: *const u32, s: *const f64, o: *mut f64| unsafe {
            f(b, i.c, u, 1, k, 1, s, 1, o, 1)
        };
        let o = out.as_mut_ptr();
        if !spec.info.directional_derivatives {
            fresh().expect(ERROR, &format!("{name}: not supported"), |i| {
                call(i, &unknown, &known, &1.0, o)
            });
            continue;
        }
        for me in spec.interfaces() {
            let state = if me {
                State::EventMode
            } else {
                State::StepMode
            };
            let i = fmu.reach("partials3", me, state).unwrap();
            i.ok(call(&i, &unknown, &known, &1.0, o));
            assert!(out[0].is_finite(), "{name}: {out:?}");
        }
        let bad = 999_999;
        let message = |m: &str| format!("{name}: {m}");
        fresh().expect(
            ERROR,
            &message("unknowns[0]: unknown value reference 999999"),
            |i| call(i, &bad, &known, &1.0, o),
        );
        let time = model_description::FMI3_TIME_VR;
        fresh().expect(
            ERROR,
            &message("knowns[0]: `time` (value reference 0)"),
            |i| call(i, &unknown, &time, &1.0, o),
        );
        for seed in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            fresh().expect(
                ERROR,
                &message(&format!("seed[0] = {seed} is not finite")),
                |i| call(i, &unknown, &known, &seed, o),
            );
        }
        for (needle, [nu, nk, ns, no]) in [
            ("unknowns[] is NULL", [true, false, false, false]),
            ("knowns[] is NULL", [false, true, false, false]),
            ("seed[] is NULL", [false, false, true, false]),
            ("sensitivity[] is NULL", [false, false, false, true]),
        ] {
            fresh().expect(ERROR, &message(needle), |i| {
                call(
                    i,
                    if nu { ptr::null() } else { &unknown },
                    if nk { ptr::null() } else { &known },
                    if ns { ptr::null() } else { &1.0 },
                    if no { ptr::null_mut() } else { o },
                )
            });
        }
        // Every variable is a scalar: one seed and one result per reference.
        let seeds = [1.0; 2];
        fresh().expect(ERROR, &message("nSeed = 2"), |i| unsafe {
            f(b, i.c, &unknown, 1, &known, 1, seeds.as_ptr(), 2, o, 1)
        });
        fresh().expect(ERROR, &message("nSensitivity = 2"), |i| unsafe {
            f(b, i.c, &unknown, 1, &known, 1, seeds.as_ptr(), 1, o, 2)
        });
    }
}

/// Argument validation: each case returns the documented status with a log message
/// naming what was wrong.
pub fn arguments3(spec: &'static Spec) {
    null_arrays3(spec);
    value_count_mismatch3(spec);
    unknown_and_wrong_type_references3(spec);
    time_is_the_independent_variable3(spec);
    non_finite_values3(spec);
    bad_instantiation_arguments3(spec);
    unsupported_instantiation3(spec);
    null_log_callback3(spec);
    other_version_instances_are_refused3(spec);
    partial_derivatives3(spec);
}

// ---------------------------------------------------------------- threads

/// 64 threads, each with its own Co-Simulation instance, 100 steps with an input that
/// depends on the thread (four values): equal inputs give bit-identical outputs, the
/// same as one instance alone.
pub fn threads3(spec: &'static Spec) {
    let fmu = Fmu::product(spec);
    let (input, output) = (vr3(spec, spec.input), vr3(spec, spec.output));
    let run = move |k: usize| -> Vec<u64> {
        let mut i = fmu.instance(&format!("thread3-{k}"), false);
        i.initialized();
        i.ok(i.set_f64(input, 0.1 * (k % 4) as f64));
        let out: Vec<f64> = (0..100)
            .map(|_| {
                i.step_ok();
                i.get_f64(output).unwrap()
            })
            .collect();
        bits(&out)
    };
    let results: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..64).map(|k| s.spawn(move || run(k))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, r) in results.iter().enumerate() {
        assert_eq!(r, &results[k % 4], "thread {k}");
    }
    for (k, r) in results.iter().take(4).enumerate() {
        assert_eq!(r, &run(k), "input group {k}, one instance alone");
    }
}

/// One `#[test]` per FMI 3.0 check, for the FMU `spec()` (a `fn() -> &'static Spec`);
/// the names end in 3, beside the FMI 2.0 ones of
/// [`conformance_tests!`](crate::conformance_tests).
#[macro_export]
macro_rules! conformance3_tests {
    ($spec:path) => {
        $crate::conformance3_tests!(@tests $spec;
            call_sequence_matrix3 error_then_reset_reruns3 fmu_state_round_trip3
            panic_becomes_fatal3 arguments3 threads3);
    };
    (@tests $spec:path; $($name:ident)*) => {
        $(
            #[test]
            fn $name() {
                $crate::fmi3::checks::$name($spec());
            }
        )*
    };
}
