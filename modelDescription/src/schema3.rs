//! Serde types mirroring the FMI 3.0 `modelDescription.xml` schema (the subset our FMUs
//! write), as [`crate::schema`] does for FMI 2.0. The elements FMI 3.0 kept unchanged
//! (`<UnitDefinitions>`, `<LogCategories>`, `<DefaultExperiment>`) are the FMI 2.0 types.

#![allow(non_snake_case)]
// The fields are the schema's attributes and elements, documented by the standard.
#![allow(missing_docs)]

use serde::Serialize;

use crate::schema::{DefaultExperiment, LogCategories, UnitDefinitions};

/// The root element `<fmiModelDescription fmiVersion="3.0">`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// Always `"3.0"`.
    #[serde(rename = "@fmiVersion")]
    pub fmiVersion: String,
    /// `modelName`.
    #[serde(rename = "@modelName")]
    pub modelName: String,
    /// `instantiationToken`: the table's GUID, as the FMI 2.0 description's `guid`.
    #[serde(rename = "@instantiationToken")]
    pub instantiationToken: String,
    /// `description`.
    #[serde(rename = "@description")]
    pub description: String,
    /// `author`.
    #[serde(rename = "@author")]
    pub author: String,
    /// `version`.
    #[serde(rename = "@version")]
    pub version: String,
    /// `license`.
    #[serde(rename = "@license")]
    pub license: String,
    /// `generationTool`.
    #[serde(rename = "@generationTool")]
    pub generationTool: String,
    /// `"structured"`.
    #[serde(rename = "@variableNamingConvention")]
    pub variableNamingConvention: String,
    /// `<ModelExchange>`, if the FMU supports Model Exchange.
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    pub ModelExchange: Option<Interface>,
    /// `<CoSimulation>`.
    #[serde(rename = "CoSimulation")]
    pub CoSimulation: Interface,
    /// `<UnitDefinitions>`, if any variable has a unit.
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    pub UnitDefinitions: Option<UnitDefinitions>,
    /// `<TypeDefinitions>`, if there are enumeration types.
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    pub TypeDefinitions: Option<TypeDefinitions>,
    /// `<LogCategories>`.
    #[serde(rename = "LogCategories")]
    pub LogCategories: LogCategories,
    /// `<DefaultExperiment>`.
    #[serde(rename = "DefaultExperiment")]
    pub DefaultExperiment: DefaultExperiment,
    /// `<ModelVariables>`.
    #[serde(rename = "ModelVariables")]
    pub ModelVariables: ModelVariables,
    /// `<ModelStructure>`.
    #[serde(rename = "ModelStructure")]
    pub ModelStructure: ModelStructure,
}

/// `<ModelExchange>` or `<CoSimulation>`: the attributes of both (`None` is not written).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Interface {
    #[serde(rename = "@modelIdentifier")]
    pub modelIdentifier: String,
    #[serde(rename = "@needsExecutionTool")]
    pub needsExecutionTool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub canBeInstantiatedOnlyOncePerProcess: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    pub canGetAndSetFMUState: bool,
    #[serde(rename = "@canSerializeFMUState")]
    pub canSerializeFMUState: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    pub providesDirectionalDerivatives: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    pub providesAdjointDerivatives: bool,
    #[serde(rename = "@providesPerElementDependencies")]
    pub providesPerElementDependencies: bool,
    /// ME.
    #[serde(
        rename = "@needsCompletedIntegratorStep",
        skip_serializing_if = "Option::is_none"
    )]
    pub needsCompletedIntegratorStep: Option<bool>,
    /// ME and CS.
    #[serde(rename = "@providesEvaluateDiscreteStates")]
    pub providesEvaluateDiscreteStates: bool,
    /// CS.
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        skip_serializing_if = "Option::is_none"
    )]
    pub canHandleVariableCommunicationStepSize: Option<bool>,
    /// CS.
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        skip_serializing_if = "Option::is_none"
    )]
    pub maxOutputDerivativeOrder: Option<u32>,
    /// CS.
    #[serde(
        rename = "@providesIntermediateUpdate",
        skip_serializing_if = "Option::is_none"
    )]
    pub providesIntermediateUpdate: Option<bool>,
    /// CS.
    #[serde(
        rename = "@mightReturnEarlyFromDoStep",
        skip_serializing_if = "Option::is_none"
    )]
    pub mightReturnEarlyFromDoStep: Option<bool>,
    /// CS.
    #[serde(
        rename = "@canReturnEarlyAfterIntermediateUpdate",
        skip_serializing_if = "Option::is_none"
    )]
    pub canReturnEarlyAfterIntermediateUpdate: Option<bool>,
    /// CS.
    #[serde(rename = "@hasEventMode", skip_serializing_if = "Option::is_none")]
    pub hasEventMode: Option<bool>,
}

/// `<TypeDefinitions>`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TypeDefinitions {
    #[serde(rename = "Float64Type")]
    pub Float64Type: Vec<Float64Type>,
    #[serde(rename = "EnumerationType")]
    pub EnumerationType: Vec<EnumerationType>,
}

/// `<Float64Type name unit>`: a unit as a type, which a variable names as its
/// `declaredType` (what importers that read the unit only from a declared type, such as
/// rust-fmi's fmi-sim, need; the standard allows both).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Float64Type {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@unit")]
    pub unit: String,
}

/// `<EnumerationType name>` with its items.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnumerationType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Item")]
    pub Item: Vec<crate::schema::Item>,
}

/// `<ModelVariables>`: the variables, each an element named after its type.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelVariables {
    #[serde(rename = "$value")]
    pub variables: Vec<Variable>,
}

/// The attributes every variable has.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Common {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub valueReference: u32,
    #[serde(rename = "@description")]
    pub description: String,
    #[serde(rename = "@causality")]
    pub causality: String,
    #[serde(rename = "@variability")]
    pub variability: String,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
}

/// One variable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Variable {
    /// `<Float64>`.
    Float64 {
        #[serde(flatten)]
        common: Common,
        /// The [`Float64Type`] of its unit.
        #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
        declaredType: Option<String>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<f64>,
        /// The value reference of the state this is the derivative of.
        #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
        derivative: Option<u32>,
    },
    /// `<Int32>`.
    Int32 {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<i32>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<i32>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    /// `<Boolean>`.
    Boolean {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
    /// `<Enumeration>` (accessed with `fmi3GetInt64` / `fmi3SetInt64`).
    Enumeration {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@declaredType")]
        declaredType: String,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
}

/// `<ModelStructure>`: outputs, state derivatives, initial unknowns, in that order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelStructure {
    #[serde(rename = "$value")]
    pub unknowns: Vec<Unknown>,
}

/// An element of `<ModelStructure>`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Unknown {
    /// `<Output>`.
    Output(Dependency),
    /// `<ContinuousStateDerivative>`.
    ContinuousStateDerivative(Dependency),
    /// `<InitialUnknown>`.
    InitialUnknown(Dependency),
}

/// The attributes of an unknown: its value reference and, unless it depends on every
/// known, the value references it depends on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dependency {
    #[serde(rename = "@valueReference")]
    pub valueReference: u32,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    pub dependencies: Option<String>,
}
