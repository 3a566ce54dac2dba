//! The FMI 3.0 writer: the same [`ModelInfo`] as the FMI 2.0 one ([`crate::xml`]) →
//! [`schema3`](crate::schema3) types → `modelDescription.xml` with `fmiVersion="3.0"`.
//!
//! What differs from FMI 2.0, and how the table maps to it:
//! - value references are unique over all variables: [`ModelInfo::fmi3_vr`];
//! - the independent variable `time` is declared (value reference [`FMI3_TIME_VR`]);
//! - Real → `Float64`, Integer → `Int32`, Enumeration → `Enumeration` (accessed as
//!   Int64), Boolean → `Boolean`; `derivative` and `<ModelStructure>` name value
//!   references, not indices;
//! - a Real's unit is its `declaredType`, a `<Float64Type>` named as the unit (the
//!   standard allows a `unit` attribute too; some importers, rust-fmi's fmi-sim among
//!   them, read units only from a declared type);
//! - capability flags: `providesDirectionalDerivatives` and `providesAdjointDerivatives`
//!   are both [`ModelInfo::directional_derivatives`] (section 2.2.11, "Getting Partial
//!   Derivatives": the layer builds the adjoint from the model's directional derivatives);
//!   everything else optional that the layer does not provide is declared false
//!   (`fmi2_export`'s FMI 3.0 functions answer it with `fmi3Error`).

use crate::schema3 as s;
use crate::xml::{
    default_experiment, integer_bound, log_categories, real_bound, serialize, type_items,
    unit_definitions,
};
use crate::{
    Dependencies, DescriptionError, FMI3_TIME_VR, GENERATION_TOOL, Kind, ModelInfo, Unknown, guid,
    validate,
};

/// The complete FMI 3.0 `modelDescription.xml` of `info` (UTF-8, with XML declaration),
/// after [`validate`] accepted it.
pub fn model_description3_xml(info: &ModelInfo) -> Result<String, DescriptionError> {
    serialize(&model_description3(info)?, info)
}

/// The serde tree of `info`'s FMI 3.0 description, after [`validate`] accepted it.
pub fn model_description3(info: &ModelInfo) -> Result<s::FmiModelDescription, DescriptionError> {
    validate(info)?;
    Ok(s::FmiModelDescription {
        fmiVersion: "3.0".into(),
        modelName: info.model_name.into(),
        instantiationToken: guid(info),
        description: info.description.into(),
        author: info.author.into(),
        version: info.version.into(),
        license: info.license.into(),
        generationTool: GENERATION_TOOL.into(),
        variableNamingConvention: "structured".into(),
        ModelExchange: info.model_exchange.then(|| interface(info, false)),
        CoSimulation: interface(info, true),
        UnitDefinitions: unit_definitions(info),
        TypeDefinitions: type_definitions(info),
        LogCategories: log_categories(),
        DefaultExperiment: default_experiment(info),
        ModelVariables: s::ModelVariables {
            variables: std::iter::once(time())
                .chain(info.variables.iter().map(|v| variable(info, v)))
                .collect(),
        },
        ModelStructure: model_structure(info),
    })
}

/// A `<Float64Type>` per unit (named as the unit), and the enumeration types.
fn type_definitions(info: &ModelInfo) -> Option<s::TypeDefinitions> {
    let units: std::collections::BTreeSet<&str> = info.reals().filter_map(|v| v.unit()).collect();
    let definitions = s::TypeDefinitions {
        Float64Type: (units.into_iter())
            .map(|u| s::Float64Type {
                name: u.into(),
                unit: u.into(),
            })
            .collect(),
        EnumerationType: (info.enumerations.iter())
            .map(|e| s::EnumerationType {
                name: e.name.into(),
                Item: type_items(e),
            })
            .collect(),
    };
    let empty = definitions.Float64Type.is_empty() && definitions.EnumerationType.is_empty();
    (!empty).then_some(definitions)
}

/// The capability flags (the same for every FMU of this workspace but the two derivative
/// flags, [`ModelInfo::directional_derivatives`]).
fn interface(info: &ModelInfo, co_simulation: bool) -> s::Interface {
    let cs = |v| co_simulation.then_some(v);
    s::Interface {
        modelIdentifier: info.model_identifier.into(),
        needsExecutionTool: false,
        canBeInstantiatedOnlyOncePerProcess: false,
        canGetAndSetFMUState: true,
        canSerializeFMUState: true,
        providesDirectionalDerivatives: info.directional_derivatives,
        providesAdjointDerivatives: info.directional_derivatives,
        providesPerElementDependencies: false,
        needsCompletedIntegratorStep: (!co_simulation).then_some(false),
        providesEvaluateDiscreteStates: false,
        canHandleVariableCommunicationStepSize: cs(true),
        maxOutputDerivativeOrder: co_simulation.then_some(0),
        providesIntermediateUpdate: cs(false),
        mightReturnEarlyFromDoStep: cs(false),
        canReturnEarlyAfterIntermediateUpdate: cs(false),
        hasEventMode: cs(false),
    }
}

/// `<Float64 name="time" causality="independent">`.
fn time() -> s::Variable {
    s::Variable::Float64 {
        common: s::Common {
            name: "time".into(),
            valueReference: FMI3_TIME_VR,
            description: "Simulation time".into(),
            causality: "independent".into(),
            variability: "continuous".into(),
            initial: None,
        },
        declaredType: None,
        min: None,
        max: None,
        start: None,
        derivative: None,
    }
}

fn variable(info: &ModelInfo, v: &crate::Variable) -> s::Variable {
    let common = s::Common {
        name: v.name.into(),
        valueReference: info.fmi3_vr(v),
        description: v.description.into(),
        causality: v.causality.as_str().into(),
        variability: v.variability.as_str().into(),
        initial: v.initial.map(|i| i.as_str().into()),
    };
    match v.kind {
        Kind::Real {
            unit,
            start,
            derivative_of,
        } => s::Variable::Float64 {
            common,
            declaredType: unit.map(Into::into),
            min: v.bounds.min.map(real_bound),
            max: v.bounds.max.map(real_bound),
            start,
            derivative: derivative_of
                .and_then(|vr| info.real(vr))
                .map(|d| info.fmi3_vr(d)),
        },
        Kind::Integer { start } => s::Variable::Int32 {
            common,
            min: v.bounds.min.map(integer_bound),
            max: v.bounds.max.map(integer_bound),
            start,
        },
        Kind::Boolean { start } => s::Variable::Boolean { common, start },
        Kind::Enumeration { type_name, start } => s::Variable::Enumeration {
            common,
            declaredType: type_name.into(),
            start,
        },
    }
}

fn model_structure(info: &ModelInfo) -> s::ModelStructure {
    // Unknowns and their dependencies are Reals (validate() checked that they exist).
    let vr3 = |vr: u32| info.real(vr).map_or(vr, |v| info.fmi3_vr(v));
    let dependency = |u: &Unknown| s::Dependency {
        valueReference: vr3(u.vr),
        dependencies: match &u.dependencies {
            Dependencies::All => None,
            Dependencies::On(deps) => {
                let mut d: Vec<u32> = deps.iter().map(|&vr| vr3(vr)).collect();
                d.sort_unstable();
                Some(d.iter().map(u32::to_string).collect::<Vec<_>>().join(" "))
            }
        },
    };
    let st = &info.structure;
    let mut initial: Vec<s::Dependency> = st.initial_unknowns.iter().map(dependency).collect();
    initial.sort_by_key(|d| d.valueReference);
    let outputs = st.outputs.iter().map(|u| s::Unknown::Output(dependency(u)));
    // The order of the derivatives is the order of the state vector: kept.
    let derivatives =
        (st.derivatives.iter()).map(|u| s::Unknown::ContinuousStateDerivative(dependency(u)));
    s::ModelStructure {
        unknowns: outputs
            .chain(derivatives)
            .chain(initial.into_iter().map(s::Unknown::InitialUnknown))
            .collect(),
    }
}
