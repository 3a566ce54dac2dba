//! [`export_fmu!`](crate::export_fmu): the `extern "C"` entry points of an FMU.

/// Emit every function of the FMI 2.0 and FMI 3.0 Common, Co-Simulation and Model
/// Exchange interfaces for a type implementing [`Model`](crate::Model), as `#[no_mangle]`
/// `extern "C"` functions with the exact C signatures (checked at compile time against
/// the `fmi-sys` bindgen function-pointer types `fmi2…TYPE` and `fmi3…TYPE`). Each
/// forwards to the generic function of the same name in [`abi`](crate::abi) or
/// [`fmi3::abi`](crate::fmi3::abi). One shared object thus serves both versions; an
/// instance accepts the functions of the version that created it.
///
/// Invoke it once, in the root of a `crate-type = ["cdylib", "rlib"]` crate:
///
/// ```ignore
/// fmi2_export::export_fmu!(crate::MyModel);
/// ```
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::__export_fmi3!($model);
        $crate::__export_functions! { $model, fmi2, abi;
            fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE = get_types_platform() -> *const ::std::ffi::c_char;
            fmi2GetVersion: fmi2GetVersionTYPE = get_version() -> *const ::std::ffi::c_char;
            fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE = set_debug_logging(
                c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) -> fmi2Status;
            fmi2Instantiate: fmi2InstantiateTYPE = instantiate(
                instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String, fmuResourceLocation: fmi2String,
                functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component;
            fmi2FreeInstance: fmi2FreeInstanceTYPE = free_instance(c: fmi2Component) -> ();
            fmi2SetupExperiment: fmi2SetupExperimentTYPE = setup_experiment(
                c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real,
                stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE = enter_initialization_mode(c: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE = exit_initialization_mode(c: fmi2Component) -> fmi2Status;
            fmi2Terminate: fmi2TerminateTYPE = terminate(c: fmi2Component) -> fmi2Status;
            fmi2Reset: fmi2ResetTYPE = reset(c: fmi2Component) -> fmi2Status;
            fmi2GetReal: fmi2GetRealTYPE = get_real(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger: fmi2GetIntegerTYPE = get_integer(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean: fmi2GetBooleanTYPE = get_boolean(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString: fmi2GetStringTYPE = get_string(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status;
            fmi2SetReal: fmi2SetRealTYPE = set_real(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status;
            fmi2SetInteger: fmi2SetIntegerTYPE = set_integer(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean: fmi2SetBooleanTYPE = set_boolean(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status;
            fmi2SetString: fmi2SetStringTYPE = set_string(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate: fmi2GetFMUstateTYPE = get_fmu_state(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate: fmi2SetFMUstateTYPE = set_fmu_state(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate: fmi2FreeFMUstateTYPE = free_fmu_state(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE = serialized_fmu_state_size(
                c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE = serialize_fmu_state(
                c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) -> fmi2Status;
            fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE = deserialize_fmu_state(
                c: fmi2Component, serializedState: *const fmi2Byte, size: usize, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE = get_directional_derivative(
                c: fmi2Component, vUnknown_ref: *const fmi2ValueReference, nUnknown: usize,
                vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real,
                dvUnknown: *mut fmi2Real) -> fmi2Status;
            fmi2EnterEventMode: fmi2EnterEventModeTYPE = enter_event_mode(c: fmi2Component) -> fmi2Status;
            fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE = new_discrete_states(
                c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status;
            fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE = enter_continuous_time_mode(c: fmi2Component) -> fmi2Status;
            fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE = completed_integrator_step(
                c: fmi2Component, noSetFMUStatePriorToCurrentPoint: fmi2Boolean, enterEventMode: *mut fmi2Boolean,
                terminateSimulation: *mut fmi2Boolean) -> fmi2Status;
            fmi2SetTime: fmi2SetTimeTYPE = set_time(c: fmi2Component, time: fmi2Real) -> fmi2Status;
            fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE = set_continuous_states(
                c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetDerivatives: fmi2GetDerivativesTYPE = get_derivatives(
                c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE = get_event_indicators(
                c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) -> fmi2Status;
            fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE = get_continuous_states(
                c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE = get_nominals_of_continuous_states(
                c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE = set_real_input_derivatives(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer,
                value: *const fmi2Real) -> fmi2Status;
            fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE = get_real_output_derivatives(
                c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer,
                value: *mut fmi2Real) -> fmi2Status;
            fmi2DoStep: fmi2DoStepTYPE = do_step(
                c: fmi2Component, currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real,
                noSetFMUStatePriorToCurrentPoint: fmi2Boolean) -> fmi2Status;
            fmi2CancelStep: fmi2CancelStepTYPE = cancel_step(c: fmi2Component) -> fmi2Status;
            fmi2GetStatus: fmi2GetStatusTYPE = get_status(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus: fmi2GetRealStatusTYPE = get_real_status(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE = get_integer_status(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE = get_boolean_status(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus: fmi2GetStringStatusTYPE = get_string_status(
                c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;
        }
    };
}

/// The expansion of [`export_fmu!`](crate::export_fmu): for each row, the exported
/// function and a compile-time check that its type is the bindgen `fmi2…TYPE` (or
/// `fmi3…TYPE`); `$types` is the `fmi_sys` module of the version, `$abi` the module of
/// the generic bodies.
#[doc(hidden)]
#[macro_export]
macro_rules! __export_functions {
    ($model:ty, $types:ident, $abi:ident; $(
        $name:ident : $check:ident = $generic:ident ( $($arg:ident : $ty:ty),* $(,)? ) -> $ret:ty ;
    )*) => {
        // Inside an anonymous const so the `use` does not leak into the model crate;
        // `#[no_mangle]` functions are exported wherever they are defined.
        const _: () = {
            #[allow(unused_imports)]
            use $crate::fmi_sys::$types::*;
            $(
                #[doc = concat!("`", stringify!($name), "`, for [`", stringify!($model), "`].")]
                #[unsafe(no_mangle)]
                #[allow(non_snake_case)]
                pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                    // SAFETY: the importer upholds the standard's contract of this
                    // function, which is the contract of the generic function.
                    #[allow(unused_unsafe)]
                    unsafe { $crate::$abi::$generic::<$model>($($arg),*) }
                }
                const _: $check = Some($name);
            )*
        };
    };
}
