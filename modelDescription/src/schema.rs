//! Serde types mirroring the FMI 2.0 `modelDescription.xml` schema (the subset our FMUs
//! write), serialised with quick-xml: fields renamed `@name` are XML attributes, the
//! others child elements, in the order of the schema's `xs:sequence`.
//!
//! Attribute and element names are the schema's, so the field names are the schema's
//! camelCase too.

#![allow(non_snake_case)]

use serde::{Deserialize, Serialize};

/// The root element `<fmiModelDescription>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// Always `"2.0"`.
    #[serde(rename = "@fmiVersion")]
    pub fmiVersion: String,
    /// `modelName`.
    #[serde(rename = "@modelName")]
    pub modelName: String,
    /// `guid`, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
    #[serde(rename = "@guid")]
    pub guid: String,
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
    /// `"structured"` or `"flat"`.
    #[serde(rename = "@variableNamingConvention")]
    pub variableNamingConvention: String,
    /// `numberOfEventIndicators`.
    #[serde(rename = "@numberOfEventIndicators")]
    pub numberOfEventIndicators: usize,
    /// `<ModelExchange>`, if the FMU supports Model Exchange.
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub ModelExchange: Option<ModelExchange>,
    /// `<CoSimulation>`.
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub CoSimulation: Option<CoSimulation>,
    /// `<UnitDefinitions>`, if any variable has a unit.
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub UnitDefinitions: Option<UnitDefinitions>,
    /// `<TypeDefinitions>`, if there are enumeration types.
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub TypeDefinitions: Option<TypeDefinitions>,
    /// `<LogCategories>`.
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub LogCategories: Option<LogCategories>,
    /// `<DefaultExperiment>`.
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub DefaultExperiment: Option<DefaultExperiment>,
    /// `<ModelVariables>`.
    #[serde(rename = "ModelVariables")]
    pub ModelVariables: ModelVariables,
    /// `<ModelStructure>`.
    #[serde(rename = "ModelStructure")]
    pub ModelStructure: ModelStructure,
}

/// `<ModelExchange>` or `<CoSimulation>`: the capability flags of one interface. The
/// Co-Simulation-only attributes are `None` on `<ModelExchange>`, and the
/// Model-Exchange-only one is `None` on `<CoSimulation>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FmuInterface {
    /// `modelIdentifier`: the shared object's base name.
    #[serde(rename = "@modelIdentifier")]
    pub modelIdentifier: String,
    /// `needsExecutionTool`.
    #[serde(rename = "@needsExecutionTool")]
    pub needsExecutionTool: bool,
    /// `completedIntegratorStepNotNeeded` (Model Exchange only).
    #[serde(
        rename = "@completedIntegratorStepNotNeeded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub completedIntegratorStepNotNeeded: Option<bool>,
    /// `canHandleVariableCommunicationStepSize` (Co-Simulation only).
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub canHandleVariableCommunicationStepSize: Option<bool>,
    /// `canInterpolateInputs` (Co-Simulation only).
    #[serde(
        rename = "@canInterpolateInputs",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub canInterpolateInputs: Option<bool>,
    /// `maxOutputDerivativeOrder` (Co-Simulation only).
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub maxOutputDerivativeOrder: Option<u32>,
    /// `canRunAsynchronuously` (sic, the schema's spelling; Co-Simulation only).
    #[serde(
        rename = "@canRunAsynchronuously",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub canRunAsynchronuously: Option<bool>,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub canBeInstantiatedOnlyOncePerProcess: bool,
    /// `canNotUseMemoryManagementFunctions`.
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub canNotUseMemoryManagementFunctions: bool,
    /// `canGetAndSetFMUstate`.
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub canGetAndSetFMUstate: bool,
    /// `canSerializeFMUstate`.
    #[serde(rename = "@canSerializeFMUstate")]
    pub canSerializeFMUstate: bool,
    /// `providesDirectionalDerivative`.
    #[serde(rename = "@providesDirectionalDerivative")]
    pub providesDirectionalDerivative: bool,
}

/// `<ModelExchange>`.
pub type ModelExchange = FmuInterface;
/// `<CoSimulation>`.
pub type CoSimulation = FmuInterface;

/// `<UnitDefinitions>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitDefinitions {
    /// The `<Unit>` elements.
    #[serde(rename = "Unit", default)]
    pub Unit: Vec<Unit>,
}

/// `<Unit>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// The unit string variables refer to.
    #[serde(rename = "@name")]
    pub name: String,
    /// Its SI base-unit exponents (absent for the dimensionless `"1"`).
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub BaseUnit: Option<BaseUnit>,
}

/// `<BaseUnit>`: exponents of the SI base units; zero exponents are not written.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BaseUnit {
    /// Exponent of kilogram.
    #[serde(rename = "@kg", default, skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    /// Exponent of metre.
    #[serde(rename = "@m", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    /// Exponent of second.
    #[serde(rename = "@s", default, skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    /// Exponent of radian.
    #[serde(rename = "@rad", default, skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
}

/// `<TypeDefinitions>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TypeDefinitions {
    /// The `<SimpleType>` elements.
    #[serde(rename = "SimpleType", default)]
    pub SimpleType: Vec<SimpleType>,
}

/// `<SimpleType>` (only enumerations are declared).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimpleType {
    /// Type name, referenced by `declaredType`.
    #[serde(rename = "@name")]
    pub name: String,
    /// The enumeration.
    #[serde(rename = "Enumeration")]
    pub Enumeration: Enumeration,
}

/// `<Enumeration>` inside a `<SimpleType>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Enumeration {
    /// The items.
    #[serde(rename = "Item", default)]
    pub Item: Vec<Item>,
}

/// `<Item>` of an enumeration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Item {
    /// Item name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Item value (what Get/SetInteger exchange).
    #[serde(rename = "@value")]
    pub value: i32,
    /// Item description.
    #[serde(rename = "@description")]
    pub description: String,
}

/// `<LogCategories>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogCategories {
    /// The `<Category>` elements.
    #[serde(rename = "Category", default)]
    pub Category: Vec<Category>,
}

/// `<Category>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Category {
    /// Category name, as passed to `fmi2SetDebugLogging` and the logger.
    #[serde(rename = "@name")]
    pub name: String,
    /// What is logged under it.
    #[serde(rename = "@description")]
    pub description: String,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DefaultExperiment {
    /// `startTime` (s).
    #[serde(rename = "@startTime")]
    pub startTime: f64,
    /// `stopTime` (s).
    #[serde(rename = "@stopTime")]
    pub stopTime: f64,
    /// `tolerance`.
    #[serde(rename = "@tolerance")]
    pub tolerance: f64,
    /// `stepSize` (s).
    #[serde(rename = "@stepSize")]
    pub stepSize: f64,
}

/// `<ModelVariables>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    /// The variables; their 1-based position is the index `<ModelStructure>` refers to.
    #[serde(rename = "ScalarVariable", default)]
    pub ScalarVariable: Vec<ScalarVariable>,
}

/// `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScalarVariable {
    /// `name`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `valueReference`.
    #[serde(rename = "@valueReference")]
    pub valueReference: u32,
    /// `description`.
    #[serde(rename = "@description")]
    pub description: String,
    /// `causality`.
    #[serde(rename = "@causality")]
    pub causality: String,
    /// `variability`.
    #[serde(rename = "@variability")]
    pub variability: String,
    /// `initial`, where written.
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
    /// The type element.
    #[serde(rename = "$value")]
    pub kind: TypeElement,
}

/// The type element of a `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TypeElement {
    /// `<Real>`.
    Real(RealType),
    /// `<Integer>`.
    Integer(IntegerType),
    /// `<Boolean>`.
    Boolean(BooleanType),
    /// `<Enumeration>`.
    Enumeration(EnumerationVariable),
}

/// `<Real>` attributes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RealType {
    /// `unit`.
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// `min`.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<String>,
    /// `max`.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<String>,
    /// `start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// `derivative`: 1-based index of the state this is the derivative of.
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<usize>,
}

/// `<Integer>` attributes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegerType {
    /// `min`.
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    /// `max`.
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    /// `start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<Boolean>` attributes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BooleanType {
    /// `start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// `<Enumeration>` attributes of a variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnumerationVariable {
    /// `declaredType`: a `<SimpleType>` name.
    #[serde(rename = "@declaredType")]
    pub declaredType: String,
    /// `start`.
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<ModelStructure>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelStructure {
    /// `<Outputs>`, if there are outputs.
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub Outputs: Option<Unknowns>,
    /// `<Derivatives>`, if there are states.
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub Derivatives: Option<Unknowns>,
    /// `<InitialUnknowns>`, if there are any.
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub InitialUnknowns: Option<Unknowns>,
}

/// A list of `<Unknown>` elements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unknowns {
    /// The unknowns.
    #[serde(rename = "Unknown", default)]
    pub Unknown: Vec<Unknown>,
}

/// `<Unknown>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unknown {
    /// 1-based index into `<ModelVariables>`.
    #[serde(rename = "@index")]
    pub index: usize,
    /// Space-separated 1-based indices of the knowns it depends on; absent = all.
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub dependencies: Option<String>,
}
