//! The generic bodies of the `extern "C"` functions that [`crate::export_fmu!`] emits:
//! one function per FMI 2.0 function, with the same parameters, generic over the model.
//!
//! Each turns its C arguments into references and slices (NULL with a non-zero length
//! is `fmi2Error`, logged), then runs the safe logic of the instance inside
//! [`catch_unwind`], so no panic crosses the C boundary. A NULL or foreign instance
//! pointer is `fmi2Error` (there is no logger to report it to).
//!
//! # Safety
//!
//! Every function has the contract of its C counterpart in the FMI 2.0 standard: the
//! instance pointer is NULL or was returned by `fmi2Instantiate` of the same model and
//! not freed, arrays have the stated lengths, FMU-state pointers came from this FMU, and
//! calls on one instance are not concurrent.

#![allow(clippy::missing_safety_doc)] // the contract is the standard's, stated once above

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use fmi_sys::fmi2::*;

use crate::instance::derivatives::Partial;
use crate::instance::lifecycle::{InstantiateArgs, Resources, instantiate as new_instance};
use crate::instance::values::{Boolean, Integer, Real, ValueType};
use crate::instance::{Fault, Instance, Outcome, Snapshot, fmu_state};
use crate::logging::Logger;
use crate::model::{Experiment, Interface, Model};
use crate::state_machine::{Call, Function as F, Version};

const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// Run `body` on the instance behind `c` as function `f` (of either version: their
/// status codes are the same numbers of the same C type).
pub(crate) unsafe fn call<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    // SAFETY: the caller's contract (see the module documentation).
    let Some(instance) = (unsafe { Instance::<M>::from_component(c) }) else {
        return ERROR;
    };
    // `run` catches panics of the body; this catches any in the layer itself.
    catch_unwind(AssertUnwindSafe(|| instance.run(f, body).to_fmi2()))
        .unwrap_or(fmi2Status_fmi2Fatal)
}

/// `n` elements at `p`; NULL is only allowed for `n = 0`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    match (n, p.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(Fault::error(format!("{what} is NULL (n = {n})"))),
        // SAFETY: the caller passes `n` valid elements at `p`.
        (_, false) => Ok(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// `n` writable elements at `p`; NULL is only allowed for `n = 0`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    match (n, p.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(Fault::error(format!("{what} is NULL (n = {n})"))),
        // SAFETY: the caller passes `n` writable elements at `p`.
        (_, false) => Ok(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}

/// The output argument at `p`, which must not be NULL.
pub(crate) unsafe fn out<'a, T>(p: *mut T, what: &str) -> Outcome<&'a mut T> {
    // SAFETY: a non-NULL `p` is a valid output argument.
    unsafe { p.as_mut() }.ok_or_else(|| Fault::error(format!("{what} is NULL")))
}

/// A C string argument, or `None` for NULL.
pub(crate) unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a CStr> {
    // SAFETY: a non-NULL `p` is a NUL-terminated string.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
}

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn get_types_platform<M: Model>() -> *const c_char {
    fmi2TypesPlatform.as_ptr().cast()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn get_version<M: Model>() -> *const c_char {
    fmi2Version.as_ptr().cast()
}

/// `fmi2Instantiate`.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: the caller's contract: NULL or valid callbacks and strings.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return ptr::null_mut();
    };
    // FMI 2.0: the logger is required; without one nothing could ever be reported.
    if functions.logger.is_none() {
        return ptr::null_mut();
    }
    let (name, guid, location) = unsafe {
        (
            c_str(instance_name),
            c_str(fmu_guid),
            c_str(fmu_resource_location),
        )
    };
    let args = InstantiateArgs {
        instance_name: name,
        interface: match fmu_type {
            fmi_sys::fmi2::fmi2Type_fmi2CoSimulation => Ok(Interface::CoSimulation),
            fmi_sys::fmi2::fmi2Type_fmi2ModelExchange => Ok(Interface::ModelExchange),
            other => Err(format!("unknown fmuType {other}")),
        },
        guid,
        resources: location.map_or(Resources::None, Resources::Uri),
        visible: visible != 0,
        version: Version::Fmi2,
    };
    let create = || {
        let name = name.map(CStr::to_string_lossy);
        let logger = Logger::new(functions, name.as_deref().unwrap_or(""), logging_on != 0);
        new_instance::<M>(logger, args)
    };
    match catch_unwind(AssertUnwindSafe(create)) {
        Ok(Some(instance)) => instance.into_component(),
        Ok(None) | Err(_) => ptr::null_mut(),
    }
}

/// `fmi2FreeInstance`: NULL is a no-op; any state is accepted (the instance is freed).
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: the caller's contract; `c` is not used afterwards.
    if let Some(instance) = unsafe { Instance::<M>::from_component_owned(c) } {
        let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
    }
}

/// `fmi2SetDebugLogging`.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set_debug_logging_as::<M>(
            c,
            F::SetDebugLogging,
            logging_on != 0,
            n_categories,
            categories,
        )
    }
}

/// `fmi*SetDebugLogging` of either version.
pub(crate) unsafe fn set_debug_logging_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    logging_on: bool,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |i| {
            let mut names = Vec::with_capacity(n_categories);
            for (k, &p) in slice(categories, n_categories, "categories[]")?
                .iter()
                .enumerate()
            {
                let name =
                    c_str(p).ok_or_else(|| Fault::error(format!("categories[{k}] is NULL")))?;
                names.push(
                    name.to_str()
                        .map_err(|_| Fault::error(format!("categories[{k}] is not UTF-8")))?,
                );
            }
            i.set_debug_logging(logging_on, &names)
        })
    }
}

/// `fmi2SetupExperiment`.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let experiment = Experiment {
        tolerance: (tolerance_defined != 0).then_some(tolerance),
        start_time,
        stop_time: (stop_time_defined != 0).then_some(stop_time),
    };
    unsafe { call::<M>(c, F::SetupExperiment, |i| i.setup_experiment(experiment)) }
}

/// `fmi2EnterInitializationMode`.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            F::EnterInitializationMode,
            Instance::enter_initialization,
        )
    }
}

/// `fmi2ExitInitializationMode`.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, F::ExitInitializationMode, Instance::exit_initialization) }
}

/// `fmi2Terminate`.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, F::Terminate, Instance::terminate) }
}

/// `fmi2Reset`.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, F::Reset, Instance::reset) }
}

/// `fmi*Get*` of type `T`.
pub(crate) unsafe fn get<M: Model, T: ValueType<M>>(
    c: fmi2Component,
    f: impl Into<Call>,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |i| {
            i.get_values::<T>(slice(vr, nvr, "vr[]")?, slice_mut(value, nvr, "value[]")?)
        })
    }
}

/// `fmi*Set*` of type `T`.
pub(crate) unsafe fn set<M: Model, T: ValueType<M>>(
    c: fmi2Component,
    f: impl Into<Call>,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T::C,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |i| {
            i.set_values::<T>(slice(vr, nvr, "vr[]")?, slice(value, nvr, "value[]")?)
        })
    }
}

/// `fmi2GetReal`.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { get::<M, Real>(c, F::GetReal, vr, nvr, value) }
}

/// `fmi2GetInteger` (Integer and Enumeration variables).
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { get::<M, Integer>(c, F::GetInteger, vr, nvr, value) }
}

/// `fmi2GetBoolean`.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { get::<M, Boolean>(c, F::GetBoolean, vr, nvr, value) }
}

/// `fmi2GetString`: no String variables exist.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::GetString, |i| {
            slice_mut(value, nvr, "value[]")?;
            i.no_strings(slice(vr, nvr, "vr[]")?)
        })
    }
}

/// `fmi2SetReal`.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { set::<M, Real>(c, F::SetReal, vr, nvr, value) }
}

/// `fmi2SetInteger` (Integer and Enumeration variables).
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe { set::<M, Integer>(c, F::SetInteger, vr, nvr, value) }
}

/// `fmi2SetBoolean`.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe { set::<M, Boolean>(c, F::SetBoolean, vr, nvr, value) }
}

/// `fmi2SetString`: no String variables exist.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::SetString, |i| {
            slice(value, nvr, "value[]")?;
            i.no_strings(slice(vr, nvr, "vr[]")?)
        })
    }
}

/// `fmi2GetFMUstate`: a new snapshot, or the one in `*state` overwritten.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { get_fmu_state_as::<M>(c, F::GetFMUstate, state) }
}

/// `fmi*GetFMUstate` of either version.
pub(crate) unsafe fn get_fmu_state_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe { call::<M>(c, f, |i| store(out(state, "FMUstate")?, i.snapshot())) }
}

/// Put `snapshot` into `*state`: a new handle if it is NULL, else overwriting the
/// snapshot it points to (the standard lets the importer pass one for reuse).
unsafe fn store<M: Model>(state: &mut fmi2FMUstate, snapshot: Snapshot<M>) -> Outcome {
    if state.is_null() {
        *state = Box::new(snapshot).into_handle();
    } else {
        // SAFETY: the caller's contract.
        *unsafe { snapshot_at::<M>(*state) }? = snapshot;
    }
    Ok(())
}

/// The snapshot behind a non-NULL handle, or an error naming it foreign.
unsafe fn snapshot_at<'a, M: Model>(state: fmi2FMUstate) -> Outcome<&'a mut Snapshot<M>> {
    // SAFETY: the caller's contract.
    unsafe { Snapshot::from_handle(state) }
        .ok_or_else(|| Fault::error("FMUstate is NULL or not an FMU state of this model"))
}

/// `fmi2SetFMUstate`.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { set_fmu_state_as::<M>(c, F::SetFMUstate, state) }
}

/// `fmi*SetFMUstate` of either version.
pub(crate) unsafe fn set_fmu_state_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    state: fmi2FMUstate,
) -> fmi2Status {
    unsafe { call::<M>(c, f, |i| i.restore(snapshot_at::<M>(state)?)) }
}

/// `fmi2FreeFMUstate`: frees `*state` (NULL is a no-op) and sets it to NULL.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { free_fmu_state_as::<M>(c, F::FreeFMUstate, state) }
}

/// `fmi*FreeFMUstate` of either version.
pub(crate) unsafe fn free_fmu_state_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |_| {
            let state = out(state, "FMUstate")?;
            if !state.is_null() && !Snapshot::<M>::free(*state) {
                return Err(Fault::error("*FMUstate is not an FMU state of this model"));
            }
            *state = ptr::null_mut();
            Ok(())
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe { serialized_fmu_state_size_as::<M>(c, F::SerializedFMUstateSize, state, size) }
}

/// `fmi*SerializedFMUstateSize` of either version.
pub(crate) unsafe fn serialized_fmu_state_size_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |_| {
            *out(size, "size")? = fmu_state::serialize(snapshot_at::<M>(state)?).len();
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be the one `fmi2SerializedFMUstateSize` returned.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe { serialize_fmu_state_as::<M>(c, F::SerializeFMUstate, state, bytes, size) }
}

/// `fmi*SerializeFMUstate` of either version.
pub(crate) unsafe fn serialize_fmu_state_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |_| {
            let data = fmu_state::serialize(snapshot_at::<M>(state)?);
            if size != data.len() {
                return Err(Fault::error(format!(
                    "size {size} is not the serialized size {}",
                    data.len()
                )));
            }
            let target = slice_mut(bytes.cast::<u8>(), size, "serializedState")?;
            target.copy_from_slice(&data);
            Ok(())
        })
    }
}

/// `fmi2DeSerializeFMUstate`: a new snapshot, or the one in `*state` overwritten.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe { deserialize_fmu_state_as::<M>(c, F::DeSerializeFMUstate, bytes, size, state) }
}

/// `fmi*DeSerializeFMUstate` of either version.
pub(crate) unsafe fn deserialize_fmu_state_as<M: Model>(
    c: fmi2Component,
    f: impl Into<Call>,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |i| {
            let state = out(state, "FMUstate")?;
            store(
                state,
                i.deserialize(slice(bytes.cast::<u8>(), size, "serializedState")?)?,
            )
        })
    }
}

/// `fmi2GetDirectionalDerivative` (FMI 2.0 section 2.1.9): `dvUnknown[i]` = Σ_j
/// ∂`vUnknown_ref[i]`/∂`vKnown_ref[j]` · `dvKnown[j]`, from
/// [`Model::directional_derivative`]. Every reference must be a Real variable's and every
/// seed finite; a model whose table does not declare `directional_derivatives` answers
/// "not supported" (`providesDirectionalDerivative="false"`).
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    v_unknown_ref: *const fmi2ValueReference,
    n_unknown: usize,
    v_known_ref: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    let partial = Partial::Fmi2Directional;
    unsafe {
        call::<M>(c, F::GetDirectionalDerivative, |i| {
            i.provides_partials(partial)?;
            // A copy, so that an importer passing one array as seed and result reads
            // no value the call has written (and no reference aliases a mutable one).
            let seed = slice(dv_known, n_known, "dvKnown[]")?.to_vec();
            i.directional_derivative(
                partial,
                slice(v_unknown_ref, n_unknown, "vUnknown_ref[]")?,
                slice(v_known_ref, n_known, "vKnown_ref[]")?,
                &seed,
                slice_mut(dv_unknown, n_unknown, "dvUnknown[]")?,
            )
        })
    }
}

/// `fmi2EnterEventMode`.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, F::EnterEventMode, Instance::enter_event_mode) }
}

/// `fmi2NewDiscreteStates`: no events; every flag false.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::NewDiscreteStates, |i| {
            *out(event_info, "fmi2eventInfo")? = i.new_discrete_states()?;
            Ok(())
        })
    }
}

/// `fmi2EnterContinuousTimeMode`.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            F::EnterContinuousTimeMode,
            Instance::enter_continuous_time_mode,
        )
    }
}

/// `fmi2CompletedIntegratorStep`: never enter event mode, never terminate.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::CompletedIntegratorStep, |_| {
            let enter = out(enter_event_mode, "enterEventMode")?;
            let terminate = out(terminate_simulation, "terminateSimulation")?;
            (*enter, *terminate) = (0, 0);
            Ok(())
        })
    }
}

/// `fmi2SetTime`.
pub unsafe fn set_time<M: Model>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { call::<M>(c, F::SetTime, |i| i.set_time(time)) }
}

/// `fmi2SetContinuousStates`.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::SetContinuousStates, |i| {
            i.set_continuous_states(slice(x, nx, "x[]")?)
        })
    }
}

/// `fmi2GetDerivatives`.
pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::GetDerivatives, |i| {
            i.get_derivatives(slice_mut(derivatives, nx, "derivatives[]")?)
        })
    }
}

/// `fmi2GetEventIndicators`.
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    event_indicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::GetEventIndicators, |i| {
            i.get_event_indicators(slice_mut(event_indicators, ni, "eventIndicators[]")?)
        })
    }
}

/// `fmi2GetContinuousStates`.
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::GetContinuousStates, |i| {
            i.get_continuous_states(slice_mut(x, nx, "x[]")?)
        })
    }
}

/// `fmi2GetNominalsOfContinuousStates`.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::GetNominalsOfContinuousStates, |i| {
            i.get_nominals(slice_mut(x_nominal, nx, "x_nominal[]")?)
        })
    }
}

/// `fmi2SetRealInputDerivatives`: not provided (`canInterpolateInputs="false"`).
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::SetRealInputDerivatives, |i| {
            i.unsupported("canInterpolateInputs=\"false\"")
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder="0"`).
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::GetRealOutputDerivatives, |i| {
            i.unsupported("maxOutputDerivativeOrder=\"0\"")
        })
    }
}

/// `fmi2DoStep`.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, F::DoStep, |i| {
            i.do_step(current_communication_point, communication_step_size)
        })
    }
}

/// `fmi2CancelStep`: there is never a step to cancel.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, F::CancelStep, |i| {
            i.unsupported("no asynchronous step to cancel")
        })
    }
}

/// Write a status value obtained by `get`.
unsafe fn status<M: Model, T>(
    c: fmi2Component,
    f: F,
    value: *mut T,
    get: impl FnOnce(&Instance<M>) -> Outcome<T>,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |i| {
            let value = out(value, "value")?;
            *value = get(i)?;
            Ok(())
        })
    }
}

/// `fmi2GetStatus`: `fmi2Discard` (no asynchronous steps).
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { status::<M, _>(c, F::GetStatus, value, |i| i.get_status(s)) }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime`.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { status::<M, _>(c, F::GetRealStatus, value, |i| i.get_real_status(s)) }
}

/// `fmi2GetIntegerStatus`: `fmi2Discard` (no Integer status kinds).
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        status::<M, _>(c, F::GetIntegerStatus, value, |i| {
            Err(i.no_status(s, "Integer"))
        })
    }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated`.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { status::<M, _>(c, F::GetBooleanStatus, value, |i| i.get_boolean_status(s)) }
}

/// `fmi2GetStringStatus`: `fmi2Discard` (no pending status).
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        status::<M, _>(c, F::GetStringStatus, value, |i| {
            Err(i.no_status(s, "String"))
        })
    }
}
