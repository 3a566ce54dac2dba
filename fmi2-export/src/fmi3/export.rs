//! The FMI 3.0 rows of [`export_fmu!`](crate::export_fmu): every function of the FMI 3.0
//! headers, with its C signature, and the generic body in [`super::abi`] it forwards to.

/// The FMI 3.0 half of [`export_fmu!`](crate::export_fmu).
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3 {
    ($model:ty) => {
        $crate::__export_functions! { $model, fmi3, abi3;
            fmi3GetVersion: fmi3GetVersionTYPE = get_version() -> *const ::std::ffi::c_char;
            fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE = set_debug_logging(
                instance: fmi3Instance, loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String) -> fmi3Status;
            fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE = instantiate_model_exchange(
                instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean,
                loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback) -> fmi3Instance;
            fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE = instantiate_co_simulation(
                instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean,
                loggingOn: fmi3Boolean, eventModeUsed: fmi3Boolean, earlyReturnAllowed: fmi3Boolean,
                requiredIntermediateVariables: *const fmi3ValueReference, nRequiredIntermediateVariables: usize,
                instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback,
                intermediateUpdate: fmi3IntermediateUpdateCallback) -> fmi3Instance;
            fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE = instantiate_scheduled_execution(
                instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean,
                loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback,
                clockUpdate: fmi3ClockUpdateCallback, lockPreemption: fmi3LockPreemptionCallback,
                unlockPreemption: fmi3UnlockPreemptionCallback) -> fmi3Instance;
            fmi3FreeInstance: fmi3FreeInstanceTYPE = free_instance(instance: fmi3Instance) -> ();
            fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE = enter_initialization_mode(
                instance: fmi3Instance, toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64,
                stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64) -> fmi3Status;
            fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE = exit_initialization_mode(instance: fmi3Instance) -> fmi3Status;
            fmi3EnterEventMode: fmi3EnterEventModeTYPE = enter_event_mode(instance: fmi3Instance) -> fmi3Status;
            fmi3Terminate: fmi3TerminateTYPE = terminate(instance: fmi3Instance) -> fmi3Status;
            fmi3Reset: fmi3ResetTYPE = reset(instance: fmi3Instance) -> fmi3Status;
            fmi3GetFloat32: fmi3GetFloat32TYPE = get_float32(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float32, nValues: usize) -> fmi3Status;
            fmi3GetFloat64: fmi3GetFloat64TYPE = get_float64(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3GetInt8: fmi3GetInt8TYPE = get_int8(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int8, nValues: usize) -> fmi3Status;
            fmi3GetUInt8: fmi3GetUInt8TYPE = get_uint8(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt8, nValues: usize) -> fmi3Status;
            fmi3GetInt16: fmi3GetInt16TYPE = get_int16(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int16, nValues: usize) -> fmi3Status;
            fmi3GetUInt16: fmi3GetUInt16TYPE = get_uint16(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt16, nValues: usize) -> fmi3Status;
            fmi3GetInt32: fmi3GetInt32TYPE = get_int32(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, nValues: usize) -> fmi3Status;
            fmi3GetUInt32: fmi3GetUInt32TYPE = get_uint32(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt32, nValues: usize) -> fmi3Status;
            fmi3GetInt64: fmi3GetInt64TYPE = get_int64(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int64, nValues: usize) -> fmi3Status;
            fmi3GetUInt64: fmi3GetUInt64TYPE = get_uint64(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt64, nValues: usize) -> fmi3Status;
            fmi3GetBoolean: fmi3GetBooleanTYPE = get_boolean(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, nValues: usize) -> fmi3Status;
            fmi3GetString: fmi3GetStringTYPE = get_string(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3String, nValues: usize) -> fmi3Status;
            fmi3GetBinary: fmi3GetBinaryTYPE = get_binary(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, valueSizes: *mut usize,
                values: *mut fmi3Binary, nValues: usize) -> fmi3Status;
            fmi3GetClock: fmi3GetClockTYPE = get_clock(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Clock) -> fmi3Status;
            fmi3SetFloat32: fmi3SetFloat32TYPE = set_float32(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float32, nValues: usize) -> fmi3Status;
            fmi3SetFloat64: fmi3SetFloat64TYPE = set_float64(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3SetInt8: fmi3SetInt8TYPE = set_int8(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int8, nValues: usize) -> fmi3Status;
            fmi3SetUInt8: fmi3SetUInt8TYPE = set_uint8(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt8, nValues: usize) -> fmi3Status;
            fmi3SetInt16: fmi3SetInt16TYPE = set_int16(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int16, nValues: usize) -> fmi3Status;
            fmi3SetUInt16: fmi3SetUInt16TYPE = set_uint16(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt16, nValues: usize) -> fmi3Status;
            fmi3SetInt32: fmi3SetInt32TYPE = set_int32(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, nValues: usize) -> fmi3Status;
            fmi3SetUInt32: fmi3SetUInt32TYPE = set_uint32(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt32, nValues: usize) -> fmi3Status;
            fmi3SetInt64: fmi3SetInt64TYPE = set_int64(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int64, nValues: usize) -> fmi3Status;
            fmi3SetUInt64: fmi3SetUInt64TYPE = set_uint64(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt64, nValues: usize) -> fmi3Status;
            fmi3SetBoolean: fmi3SetBooleanTYPE = set_boolean(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean, nValues: usize) -> fmi3Status;
            fmi3SetString: fmi3SetStringTYPE = set_string(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3String, nValues: usize) -> fmi3Status;
            fmi3SetBinary: fmi3SetBinaryTYPE = set_binary(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, valueSizes: *const usize,
                values: *const fmi3Binary, nValues: usize) -> fmi3Status;
            fmi3SetClock: fmi3SetClockTYPE = set_clock(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Clock) -> fmi3Status;
            fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE = get_number_of_variable_dependencies(
                instance: fmi3Instance, valueReference: fmi3ValueReference, nDependencies: *mut usize) -> fmi3Status;
            fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE = get_variable_dependencies(
                instance: fmi3Instance, dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize,
                independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize,
                dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize) -> fmi3Status;
            fmi3GetFMUState: fmi3GetFMUStateTYPE = get_fmu_state(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3SetFMUState: fmi3SetFMUStateTYPE = set_fmu_state(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status;
            fmi3FreeFMUState: fmi3FreeFMUStateTYPE = free_fmu_state(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE = serialized_fmu_state_size(
                instance: fmi3Instance, FMUState: fmi3FMUState, size: *mut usize) -> fmi3Status;
            fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE = serialize_fmu_state(
                instance: fmi3Instance, FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize) -> fmi3Status;
            fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE = deserialize_fmu_state(
                instance: fmi3Instance, serializedState: *const fmi3Byte, size: usize, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE = get_directional_derivative(
                instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize,
                knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize,
                sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status;
            fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE = get_adjoint_derivative(
                instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize,
                knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize,
                sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status;
            fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE = enter_configuration_mode(instance: fmi3Instance) -> fmi3Status;
            fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE = exit_configuration_mode(instance: fmi3Instance) -> fmi3Status;
            fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE = get_interval_decimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *mut fmi3Float64,
                qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE = get_interval_fraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64,
                resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE = get_shift_decimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *mut fmi3Float64) -> fmi3Status;
            fmi3GetShiftFraction: fmi3GetShiftFractionTYPE = get_shift_fraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64,
                resolutions: *mut fmi3UInt64) -> fmi3Status;
            fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE = set_interval_decimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *const fmi3Float64) -> fmi3Status;
            fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE = set_interval_fraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64,
                resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE = set_shift_decimal(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *const fmi3Float64) -> fmi3Status;
            fmi3SetShiftFraction: fmi3SetShiftFractionTYPE = set_shift_fraction(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64,
                resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE = evaluate_discrete_states(instance: fmi3Instance) -> fmi3Status;
            fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE = update_discrete_states(
                instance: fmi3Instance, discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean,
                nominalsOfContinuousStatesChanged: *mut fmi3Boolean, valuesOfContinuousStatesChanged: *mut fmi3Boolean,
                nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64) -> fmi3Status;
            fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE = enter_continuous_time_mode(instance: fmi3Instance) -> fmi3Status;
            fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE = completed_integrator_step(
                instance: fmi3Instance, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean) -> fmi3Status;
            fmi3SetTime: fmi3SetTimeTYPE = set_time(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
            fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE = set_continuous_states(
                instance: fmi3Instance, continuousStates: *const fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE = get_continuous_state_derivatives(
                instance: fmi3Instance, derivatives: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE = get_event_indicators(
                instance: fmi3Instance, eventIndicators: *mut fmi3Float64, nEventIndicators: usize) -> fmi3Status;
            fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE = get_continuous_states(
                instance: fmi3Instance, continuousStates: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE = get_nominals_of_continuous_states(
                instance: fmi3Instance, nominals: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE = get_number_of_event_indicators(
                instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status;
            fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE = get_number_of_continuous_states(
                instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status;
            fmi3EnterStepMode: fmi3EnterStepModeTYPE = enter_step_mode(instance: fmi3Instance) -> fmi3Status;
            fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE = get_output_derivatives(
                instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, orders: *const fmi3Int32,
                values: *mut fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3DoStep: fmi3DoStepTYPE = do_step(
                instance: fmi3Instance, currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64,
                noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean,
                lastSuccessfulTime: *mut fmi3Float64) -> fmi3Status;
            fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE = activate_model_partition(
                instance: fmi3Instance, clockReference: fmi3ValueReference, activationTime: fmi3Float64) -> fmi3Status;
        }
    };
}
