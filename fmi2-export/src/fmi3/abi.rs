//! The generic bodies of the FMI 3.0 `extern "C"` functions that
//! [`export_fmu!`](crate::export_fmu) emits: one per FMI 3.0 function, with the same
//! parameters, generic over the model. They share the layer with FMI 2.0
//! ([`crate::abi`]): the same instance, checks, hooks and FMU states.
//!
//! # Safety
//!
//! Every function has the contract of its C counterpart in the FMI 3.0 standard: the
//! instance pointer is NULL or was returned by an `fmi3Instantiate*` of the same model
//! and not freed, arrays have the stated lengths, FMU-state pointers came from this FMU,
//! and calls on one instance are not concurrent.

#![allow(clippy::missing_safety_doc)] // the contract is the standard's, stated once above
#![allow(clippy::too_many_arguments)] // the signatures are the standard's

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use fmi_sys::fmi3::*;

use super::state_machine::Function as F;
use super::values::{Boolean, Float64, Int32, Int64};
use crate::abi::{self as a, c_str, call, out, slice, slice_mut};
use crate::instance::derivatives::Partial;
use crate::instance::lifecycle::{InstantiateArgs, Resources, instantiate as new_instance};
use crate::instance::{Fault, Instance};
use crate::logging::Logger;
use crate::model::{Experiment, Interface, Model};
use crate::state_machine::Version;

/// `fmi3GetVersion`: `"3.0"`.
pub fn get_version<M: Model>() -> *const c_char {
    fmi3Version.as_ptr().cast()
}

/// The part of every `fmi3Instantiate*`: the logger and the checks of the layer.
unsafe fn instantiate<M: Model>(
    interface: Result<Interface, String>,
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the caller's contract: NULL or NUL-terminated strings.
    let (name, token, path) = unsafe {
        (
            c_str(instance_name),
            c_str(instantiation_token),
            c_str(resource_path),
        )
    };
    let args = InstantiateArgs {
        instance_name: name,
        interface,
        guid: token,
        resources: path.map_or(Resources::None, Resources::Path),
        visible,
        version: Version::Fmi3,
    };
    let create = || {
        let name = name.map(CStr::to_string_lossy);
        let logger = Logger::new3(
            log_message,
            environment,
            name.as_deref().unwrap_or(""),
            logging_on,
        );
        new_instance::<M>(logger, args)
    };
    match catch_unwind(AssertUnwindSafe(create)) {
        Ok(Some(instance)) => instance.into_component(),
        Ok(None) | Err(_) => ptr::null_mut(),
    }
}

/// `fmi3InstantiateModelExchange`.
pub unsafe fn instantiate_model_exchange<M: Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    unsafe {
        instantiate::<M>(
            Ok(Interface::ModelExchange),
            instance_name,
            instantiation_token,
            resource_path,
            visible,
            logging_on,
            environment,
            log_message,
        )
    }
}

/// `fmi3InstantiateCoSimulation`: without Event Mode, early return or intermediate
/// updates (`hasEventMode`, `mightReturnEarlyFromDoStep` and `providesIntermediateUpdate`
/// are false), so an importer that requires them gets NULL and a message.
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let interface = if event_mode_used {
        Err(
            "eventModeUsed = true, but this FMU has no Event Mode in Co-Simulation \
            (hasEventMode=\"false\")"
                .to_owned(),
        )
    } else if n_required_intermediate_variables > 0 {
        Err(format!(
            "{n_required_intermediate_variables} required intermediate variables, but this FMU \
                provides no intermediate update (providesIntermediateUpdate=\"false\")"
        ))
    } else {
        Ok(Interface::CoSimulation)
    };
    unsafe {
        instantiate::<M>(
            interface,
            instance_name,
            instantiation_token,
            resource_path,
            visible,
            logging_on,
            environment,
            log_message,
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: not provided (no `<ScheduledExecution>`); NULL
/// after a message.
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock_preemption: fmi3LockPreemptionCallback,
    _unlock_preemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    unsafe {
        instantiate::<M>(
            Err("this FMU does not support Scheduled Execution".into()),
            instance_name,
            instantiation_token,
            resource_path,
            visible,
            logging_on,
            environment,
            log_message,
        )
    }
}

/// `fmi3FreeInstance`.
pub unsafe fn free_instance<M: Model>(instance: fmi3Instance) {
    unsafe { a::free_instance::<M>(instance) }
}

/// `fmi3SetDebugLogging`.
pub unsafe fn set_debug_logging<M: Model>(
    instance: fmi3Instance,
    logging_on: fmi3Boolean,
    n_categories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe {
        a::set_debug_logging_as::<M>(
            instance,
            F::SetDebugLogging,
            logging_on,
            n_categories,
            categories,
        )
    }
}

/// `fmi3EnterInitializationMode`: FMI 2.0's `fmi2SetupExperiment` and
/// `fmi2EnterInitializationMode` in one call (the same hooks, in that order).
pub unsafe fn enter_initialization_mode<M: Model>(
    instance: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let experiment = Experiment {
        tolerance: tolerance_defined.then_some(tolerance),
        start_time,
        stop_time: stop_time_defined.then_some(stop_time),
    };
    unsafe {
        call::<M>(instance, F::EnterInitializationMode, |i| {
            i.setup_experiment(experiment)?;
            i.enter_initialization()
        })
    }
}

/// `fmi3ExitInitializationMode`: Step Mode (CS) or Event Mode (ME).
pub unsafe fn exit_initialization_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call::<M>(
            instance,
            F::ExitInitializationMode,
            Instance::exit_initialization,
        )
    }
}

/// `fmi3EnterEventMode` (Model Exchange).
pub unsafe fn enter_event_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe { call::<M>(instance, F::EnterEventMode, Instance::enter_event_mode) }
}

/// `fmi3Terminate`.
pub unsafe fn terminate<M: Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe { call::<M>(instance, F::Terminate, Instance::terminate) }
}

/// `fmi3Reset`.
pub unsafe fn reset<M: Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe { call::<M>(instance, F::Reset, Instance::reset) }
}

/// A `Get`/`Set` call whose `nValues` is not its number of value references: all
/// variables are scalars, so they must be equal.
#[cold]
#[inline(never)]
unsafe fn not_scalars<M: Model>(
    instance: fmi3Instance,
    f: F,
    nvr: usize,
    n_values: usize,
) -> fmi3Status {
    let message = format!(
        "nValues = {n_values}, but the {nvr} variables are scalars (nValues must be {nvr})"
    );
    unsafe { call::<M>(instance, f, |_| Err(Fault::error(message))) }
}

/// Emits `fmi3Get<Type>` / `fmi3Set<Type>` for the types of the table's variables.
macro_rules! get_set {
    ($($get:ident, $set:ident, $fget:ident, $fset:ident, $ty:ty, $c:ty, $doc:literal;)*) => {$(
        #[doc = concat!("`fmi3Get", $doc, "`.")]
        pub unsafe fn $get<M: Model>(
            instance: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *mut $c,
            n_values: usize,
        ) -> fmi3Status {
            if n_values != nvr {
                return unsafe { not_scalars::<M>(instance, F::$fget, nvr, n_values) };
            }
            unsafe { a::get::<M, $ty>(instance, F::$fget, vr, nvr, values.cast()) }
        }

        #[doc = concat!("`fmi3Set", $doc, "`.")]
        pub unsafe fn $set<M: Model>(
            instance: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *const $c,
            n_values: usize,
        ) -> fmi3Status {
            if n_values != nvr {
                return unsafe { not_scalars::<M>(instance, F::$fset, nvr, n_values) };
            }
            unsafe { a::set::<M, $ty>(instance, F::$fset, vr, nvr, values.cast()) }
        }
    )*};
}

get_set! {
    get_float64, set_float64, GetFloat64, SetFloat64, Float64, fmi3Float64, "Float64";
    get_int32, set_int32, GetInt32, SetInt32, Int32, fmi3Int32, "Int32";
    get_int64, set_int64, GetInt64, SetInt64, Int64, fmi3Int64, "Int64 (Enumerations)";
    // C `bool` is read and written as a byte: a byte other than 0 or 1 is no UB here.
    get_boolean, set_boolean, GetBoolean, SetBoolean, Boolean, fmi3Boolean, "Boolean";
}

/// A `Get`/`Set` of a type no variable has: no value reference is valid.
unsafe fn absent<M: Model>(
    instance: fmi3Instance,
    f: F,
    vr: *const fmi3ValueReference,
    nvr: usize,
    type_name: &str,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, f, |i| {
            match slice(vr, nvr, "valueReferences[]")?.first() {
                None => Ok(()),
                Some(&vr) => Err(Fault::error(i.no_variable3(vr, type_name))),
            }
        })
    }
}

/// Emits the `Get`/`Set` functions of types without variables.
macro_rules! absent_types {
    ($($name:ident, $f:ident, $doc:literal, ($($arg:ident : $t:ty),*);)*) => {$(
        #[doc = concat!("`fmi3", stringify!($f), "`: no ", $doc, " variables exist.")]
        pub unsafe fn $name<M: Model>(
            instance: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            $(_: $t),*
        ) -> fmi3Status {
            unsafe { absent::<M>(instance, F::$f, vr, nvr, $doc) }
        }
    )*};
}

absent_types! {
    get_float32, GetFloat32, "Float32", (a: *mut fmi3Float32, b: usize);
    set_float32, SetFloat32, "Float32", (a: *const fmi3Float32, b: usize);
    get_int8, GetInt8, "Int8", (a: *mut fmi3Int8, b: usize);
    set_int8, SetInt8, "Int8", (a: *const fmi3Int8, b: usize);
    get_uint8, GetUInt8, "UInt8", (a: *mut fmi3UInt8, b: usize);
    set_uint8, SetUInt8, "UInt8", (a: *const fmi3UInt8, b: usize);
    get_int16, GetInt16, "Int16", (a: *mut fmi3Int16, b: usize);
    set_int16, SetInt16, "Int16", (a: *const fmi3Int16, b: usize);
    get_uint16, GetUInt16, "UInt16", (a: *mut fmi3UInt16, b: usize);
    set_uint16, SetUInt16, "UInt16", (a: *const fmi3UInt16, b: usize);
    get_uint32, GetUInt32, "UInt32", (a: *mut fmi3UInt32, b: usize);
    set_uint32, SetUInt32, "UInt32", (a: *const fmi3UInt32, b: usize);
    get_uint64, GetUInt64, "UInt64", (a: *mut fmi3UInt64, b: usize);
    set_uint64, SetUInt64, "UInt64", (a: *const fmi3UInt64, b: usize);
    get_string, GetString, "String", (a: *mut fmi3String, b: usize);
    set_string, SetString, "String", (a: *const fmi3String, b: usize);
    get_binary, GetBinary, "Binary", (a: *mut usize, b: *mut fmi3Binary, c: usize);
    set_binary, SetBinary, "Binary", (a: *const usize, b: *const fmi3Binary, c: usize);
    get_clock, GetClock, "Clock", (a: *mut fmi3Clock);
    set_clock, SetClock, "Clock", (a: *const fmi3Clock);
    get_interval_decimal, GetIntervalDecimal, "Clock", (a: *mut fmi3Float64, b: *mut fmi3IntervalQualifier);
    get_interval_fraction, GetIntervalFraction, "Clock", (a: *mut fmi3UInt64, b: *mut fmi3UInt64, c: *mut fmi3IntervalQualifier);
    get_shift_decimal, GetShiftDecimal, "Clock", (a: *mut fmi3Float64);
    get_shift_fraction, GetShiftFraction, "Clock", (a: *mut fmi3UInt64, b: *mut fmi3UInt64);
    set_interval_decimal, SetIntervalDecimal, "Clock", (a: *const fmi3Float64);
    set_interval_fraction, SetIntervalFraction, "Clock", (a: *const fmi3UInt64, b: *const fmi3UInt64);
    set_shift_decimal, SetShiftDecimal, "Clock", (a: *const fmi3Float64);
    set_shift_fraction, SetShiftFraction, "Clock", (a: *const fmi3UInt64, b: *const fmi3UInt64);
}

/// A function whose capability the model description declares false.
unsafe fn unsupported<M: Model>(instance: fmi3Instance, f: F, capability: &str) -> fmi3Status {
    unsafe { call::<M>(instance, f, |i| i.unsupported(capability)) }
}

/// `fmi3GetNumberOfVariableDependencies`: not provided.
pub unsafe fn get_number_of_variable_dependencies<M: Model>(
    instance: fmi3Instance,
    _vr: fmi3ValueReference,
    _n: *mut usize,
) -> fmi3Status {
    let f = F::GetNumberOfVariableDependencies;
    unsafe { unsupported::<M>(instance, f, "providesPerElementDependencies=\"false\"") }
}

/// `fmi3GetVariableDependencies`: not provided.
pub unsafe fn get_variable_dependencies<M: Model>(
    instance: fmi3Instance,
    _dependent: fmi3ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _element_indices_of_independents: *mut usize,
    _dependency_kinds: *mut fmi3DependencyKind,
    _n_dependencies: usize,
) -> fmi3Status {
    let f = F::GetVariableDependencies;
    unsafe { unsupported::<M>(instance, f, "providesPerElementDependencies=\"false\"") }
}

/// `fmi3GetFMUState`.
pub unsafe fn get_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe { a::get_fmu_state_as::<M>(instance, F::GetFMUState, state) }
}

/// `fmi3SetFMUState`.
pub unsafe fn set_fmu_state<M: Model>(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe { a::set_fmu_state_as::<M>(instance, F::SetFMUState, state) }
}

/// `fmi3FreeFMUState`.
pub unsafe fn free_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe { a::free_fmu_state_as::<M>(instance, F::FreeFMUState, state) }
}

/// `fmi3SerializedFMUStateSize`.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe {
        a::serialized_fmu_state_size_as::<M>(instance, F::SerializedFMUStateSize, state, size)
    }
}

/// `fmi3SerializeFMUState`.
pub unsafe fn serialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        a::serialize_fmu_state_as::<M>(instance, F::SerializeFMUState, state, bytes.cast(), size)
    }
}

/// `fmi3DeserializeFMUState`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        a::deserialize_fmu_state_as::<M>(
            instance,
            F::DeserializeFMUState,
            bytes.cast(),
            size,
            state,
        )
    }
}

/// `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative` (FMI 3.0 section
/// 2.2.11): the lengths, the arrays, then the shared layer (value references resolved to
/// Float64 variables, seeds checked, the model's [`Model::directional_derivative`]).
unsafe fn partial_derivative<M: Model>(
    instance: fmi3Instance,
    partial: Partial,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    let f = match partial {
        Partial::Fmi3Adjoint => F::GetAdjointDerivative,
        _ => F::GetDirectionalDerivative,
    };
    unsafe {
        call::<M>(instance, f, |i| {
            i.provides_partials(partial)?;
            partial.check_lengths(n_unknowns, n_knowns, n_seed, n_sensitivity)?;
            let unknowns = slice(unknowns, n_unknowns, "unknowns[]")?;
            let knowns = slice(knowns, n_knowns, "knowns[]")?;
            // A copy, as in FMI 2.0's `get_directional_derivative`: the seed may be the
            // sensitivity's array.
            let seed = slice(seed, n_seed, "seed[]")?.to_vec();
            let sensitivity = slice_mut(sensitivity, n_sensitivity, "sensitivity[]")?;
            match partial {
                Partial::Fmi3Adjoint => i.adjoint_derivative(unknowns, knowns, &seed, sensitivity),
                _ => i.directional_derivative(partial, unknowns, knowns, &seed, sensitivity),
            }
        })
    }
}

/// `fmi3GetDirectionalDerivative`: `sensitivity[i]` = Σ_j ∂`unknowns[i]`/∂`knowns[j]` ·
/// `seed[j]` (`nSeed` = `nKnowns`, `nSensitivity` = `nUnknowns`: every variable is a
/// scalar); `time` and variables other than Float64 have no partial derivatives here.
/// Not provided (`providesDirectionalDerivatives="false"`) unless the table declares
/// `directional_derivatives`.
pub unsafe fn get_directional_derivative<M: Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    let partial = Partial::Fmi3Directional;
    unsafe {
        partial_derivative::<M>(
            instance,
            partial,
            unknowns,
            n_unknowns,
            knowns,
            n_knowns,
            seed,
            n_seed,
            sensitivity,
            n_sensitivity,
        )
    }
}

/// `fmi3GetAdjointDerivative`: `sensitivity[j]` = Σ_i `seed[i]` ·
/// ∂`unknowns[i]`/∂`knowns[j]` (`nSeed` = `nUnknowns`, `nSensitivity` = `nKnowns`),
/// built exactly from the model's directional derivatives. Not provided
/// (`providesAdjointDerivatives="false"`) unless the table declares
/// `directional_derivatives`.
pub unsafe fn get_adjoint_derivative<M: Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    let partial = Partial::Fmi3Adjoint;
    unsafe {
        partial_derivative::<M>(
            instance,
            partial,
            unknowns,
            n_unknowns,
            knowns,
            n_knowns,
            seed,
            n_seed,
            sensitivity,
            n_sensitivity,
        )
    }
}

/// `fmi3EnterConfigurationMode`: there are no structural parameters.
pub unsafe fn enter_configuration_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let f = F::EnterConfigurationMode;
    unsafe { unsupported::<M>(instance, f, "no structural parameters") }
}

/// `fmi3ExitConfigurationMode`: Configuration Mode is never entered.
pub unsafe fn exit_configuration_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let f = F::ExitConfigurationMode;
    unsafe { unsupported::<M>(instance, f, "no structural parameters") }
}

/// `fmi3EvaluateDiscreteStates`: not provided.
pub unsafe fn evaluate_discrete_states<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let f = F::EvaluateDiscreteStates;
    unsafe { unsupported::<M>(instance, f, "providesEvaluateDiscreteStates=\"false\"") }
}

/// `fmi3UpdateDiscreteStates` (Model Exchange): no events, so nothing changes and the
/// event iteration ends at once.
pub unsafe fn update_discrete_states<M: Model>(
    instance: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::UpdateDiscreteStates, |_| {
            let flags = [
                (discrete_states_need_update, "discreteStatesNeedUpdate"),
                (terminate_simulation, "terminateSimulation"),
                (nominals_changed, "nominalsOfContinuousStatesChanged"),
                (values_changed, "valuesOfContinuousStatesChanged"),
                (next_event_time_defined, "nextEventTimeDefined"),
            ];
            for (p, name) in flags {
                *out(p.cast::<u8>(), name)? = 0;
            }
            *out(next_event_time, "nextEventTime")? = 0.0;
            Ok(())
        })
    }
}

/// `fmi3EnterContinuousTimeMode`.
pub unsafe fn enter_continuous_time_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    let f = F::EnterContinuousTimeMode;
    unsafe { call::<M>(instance, f, Instance::enter_continuous_time_mode) }
}

/// `fmi3CompletedIntegratorStep`: never enter Event Mode, never terminate.
pub unsafe fn completed_integrator_step<M: Model>(
    instance: fmi3Instance,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::CompletedIntegratorStep, |_| {
            *out(enter_event_mode.cast::<u8>(), "enterEventMode")? = 0;
            *out(terminate_simulation.cast::<u8>(), "terminateSimulation")? = 0;
            Ok(())
        })
    }
}

/// `fmi3SetTime`.
pub unsafe fn set_time<M: Model>(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    unsafe { call::<M>(instance, F::SetTime, |i| i.set_time(time)) }
}

/// `fmi3SetContinuousStates`.
pub unsafe fn set_continuous_states<M: Model>(
    instance: fmi3Instance,
    x: *const fmi3Float64,
    nx: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::SetContinuousStates, |i| {
            i.set_continuous_states(slice(x, nx, "continuousStates[]")?)
        })
    }
}

/// `fmi3GetContinuousStateDerivatives`.
pub unsafe fn get_continuous_state_derivatives<M: Model>(
    instance: fmi3Instance,
    dx: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::GetContinuousStateDerivatives, |i| {
            i.get_derivatives(slice_mut(dx, nx, "derivatives[]")?)
        })
    }
}

/// `fmi3GetEventIndicators`.
pub unsafe fn get_event_indicators<M: Model>(
    instance: fmi3Instance,
    z: *mut fmi3Float64,
    nz: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::GetEventIndicators, |i| {
            i.get_event_indicators(slice_mut(z, nz, "eventIndicators[]")?)
        })
    }
}

/// `fmi3GetContinuousStates`.
pub unsafe fn get_continuous_states<M: Model>(
    instance: fmi3Instance,
    x: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::GetContinuousStates, |i| {
            i.get_continuous_states(slice_mut(x, nx, "continuousStates[]")?)
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::GetNominalsOfContinuousStates, |i| {
            i.get_nominals(slice_mut(nominals, nx, "nominals[]")?)
        })
    }
}

/// `fmi3GetNumberOfEventIndicators`.
pub unsafe fn get_number_of_event_indicators<M: Model>(
    instance: fmi3Instance,
    n: *mut usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::GetNumberOfEventIndicators, |_| {
            *out(n, "nEventIndicators")? = M::info().n_event_indicators;
            Ok(())
        })
    }
}

/// `fmi3GetNumberOfContinuousStates`.
pub unsafe fn get_number_of_continuous_states<M: Model>(
    instance: fmi3Instance,
    n: *mut usize,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::GetNumberOfContinuousStates, |_| {
            *out(n, "nContinuousStates")? = M::info().n_states;
            Ok(())
        })
    }
}

/// `fmi3EnterStepMode`: only from Event Mode, which Co-Simulation never enters here.
pub unsafe fn enter_step_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    unsafe { unsupported::<M>(instance, F::EnterStepMode, "hasEventMode=\"false\"") }
}

/// `fmi3GetOutputDerivatives`: not provided.
pub unsafe fn get_output_derivatives<M: Model>(
    instance: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _n_values: usize,
) -> fmi3Status {
    let f = F::GetOutputDerivatives;
    unsafe { unsupported::<M>(instance, f, "maxOutputDerivativeOrder=\"0\"") }
}

/// `fmi3DoStep`: FMI 2.0's `fmi2DoStep`, with its outcome in the output arguments: no
/// event handling, no early return; `terminateSimulation` after a discarded step, and
/// `lastSuccessfulTime` the FMU's time after the call.
pub unsafe fn do_step<M: Model>(
    instance: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, F::DoStep, |i| {
            let event = out(event_handling_needed.cast::<u8>(), "eventHandlingNeeded")?;
            let terminate = out(terminate_simulation.cast::<u8>(), "terminateSimulation")?;
            let early = out(early_return.cast::<u8>(), "earlyReturn")?;
            let last = out(last_successful_time, "lastSuccessfulTime")?;
            let result = i.do_step(current_communication_point, communication_step_size);
            (*event, *early) = (0, 0);
            *terminate = u8::from(i.layer.terminated);
            *last = i.layer.time;
            result
        })
    }
}

/// `fmi3ActivateModelPartition`: Scheduled Execution only.
pub unsafe fn activate_model_partition<M: Model>(
    instance: fmi3Instance,
    _clock_reference: fmi3ValueReference,
    _activation_time: fmi3Float64,
) -> fmi3Status {
    let f = F::ActivateModelPartition;
    unsafe { unsupported::<M>(instance, f, "no Scheduled Execution") }
}
