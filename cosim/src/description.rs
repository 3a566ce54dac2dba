//! What an importer reads from an FMU's `modelDescription.xml` (FMI 2.0, section 2.2):
//! the GUID, the Co-Simulation interface, the enumeration types, the default experiment
//! and the scalar variables with their type, causality and start value.
//!
//! The reading schema is permissive (serde + quick-xml; every optional attribute of the
//! standard is optional here, unknown elements are skipped), so third-party FMUs load; the
//! writer of our own FMUs is `model_description`.

#![allow(non_snake_case)]

use serde::Deserialize;

/// An error in a model description.
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// Not XML of the FMI 2.0 schema.
    #[error("modelDescription.xml: {0}")]
    Xml(#[from] quick_xml::DeError),
    /// Not an FMI 2.0 Co-Simulation FMU.
    #[error("modelDescription.xml: {0}")]
    Unsupported(String),
}

/// A variable's causality (FMI 2.0, 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `local`, the default.
    Local,
    /// `independent`.
    Independent,
}

/// The type of a variable, with the items of an Enumeration.
#[derive(Clone, Debug, PartialEq)]
pub enum Type {
    /// `Real`.
    Real,
    /// `Integer`.
    Integer,
    /// `Enumeration`: its items (name, value).
    Enumeration(Vec<(String, i32)>),
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
}

impl Type {
    /// The name of the type in the XML.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Enumeration(_) => "Enumeration",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }

    /// Whether values of the two types are exchanged by the same FMI call.
    pub fn same_call(&self, other: &Self) -> bool {
        let call = |t: &Self| match t {
            Self::Real => 0,
            Self::Integer | Self::Enumeration(_) => 1,
            Self::Boolean => 2,
            Self::String => 3,
        };
        call(self) == call(other)
    }
}

/// A start value.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// Of a Real.
    Real(f64),
    /// Of an Integer or Enumeration.
    Integer(i32),
    /// Of a Boolean.
    Boolean(bool),
    /// Of a String.
    String(String),
}

/// One `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// `name`.
    pub name: String,
    /// `valueReference`.
    pub vr: u32,
    /// `causality`.
    pub causality: Causality,
    /// `variability`, as written (default `continuous`).
    pub variability: String,
    /// The type.
    pub kind: Type,
    /// The start value, if declared.
    pub start: Option<Start>,
    /// The unit (of the variable, else of its declared type).
    pub unit: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: Option<f64>,
    /// `stopTime`.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`.
    pub step_size: Option<f64>,
}

/// The parts of a model description a co-simulation master needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    /// `modelName`.
    pub model_name: String,
    /// `guid`.
    pub guid: String,
    /// `<CoSimulation modelIdentifier>`: the name of the shared object.
    pub model_identifier: String,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_state: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step: bool,
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
    /// The variables, in the order of the XML.
    pub variables: Vec<Variable>,
}

impl Description {
    /// Reads the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, DescriptionError> {
        let md: Xml = quick_xml::de::from_str(xml)?;
        if md.fmiVersion != "2.0" {
            return Err(DescriptionError::Unsupported(format!(
                "fmiVersion {} (FMI 2.0 is read)",
                md.fmiVersion
            )));
        }
        let cs = md.CoSimulation.ok_or_else(|| {
            DescriptionError::Unsupported("no <CoSimulation>: not a Co-Simulation FMU".into())
        })?;
        let types = md.TypeDefinitions.map(|t| t.SimpleType).unwrap_or_default();
        let variables = md
            .ModelVariables
            .ScalarVariable
            .into_iter()
            .map(|v| v.variable(&types))
            .collect::<Result<_, _>>()?;
        let de = md.DefaultExperiment.unwrap_or_default();
        Ok(Self {
            model_name: md.modelName,
            guid: md.guid,
            model_identifier: cs.modelIdentifier,
            can_get_and_set_state: cs.canGetAndSetFMUstate.unwrap_or(false),
            variable_step: cs.canHandleVariableCommunicationStepSize.unwrap_or(false),
            default_experiment: DefaultExperiment {
                start_time: de.startTime,
                stop_time: de.stopTime,
                tolerance: de.tolerance,
                step_size: de.stepSize,
            },
            variables,
        })
    }

    /// The description a variable table writes (`model_description`: the XML our FMUs
    /// ship, read back as an importer reads it).
    pub fn of_table(info: &model_description::ModelInfo) -> Result<Self, DescriptionError> {
        let xml = model_description::model_description_xml(info)
            .map_err(|e| DescriptionError::Unsupported(e.to_string()))?;
        Self::parse(&xml)
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The variables of a causality, in the order of the XML.
    pub fn with_causality(&self, causality: Causality) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(move |v| v.causality == causality)
    }
}

#[derive(Deserialize)]
struct Xml {
    #[serde(rename = "@fmiVersion")]
    fmiVersion: String,
    #[serde(rename = "@modelName", default)]
    modelName: String,
    #[serde(rename = "@guid")]
    guid: String,
    CoSimulation: Option<XmlCoSimulation>,
    TypeDefinitions: Option<XmlTypeDefinitions>,
    DefaultExperiment: Option<XmlDefaultExperiment>,
    ModelVariables: XmlModelVariables,
}

#[derive(Deserialize)]
struct XmlCoSimulation {
    #[serde(rename = "@modelIdentifier")]
    modelIdentifier: String,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    canHandleVariableCommunicationStepSize: Option<bool>,
    #[serde(rename = "@canGetAndSetFMUstate")]
    canGetAndSetFMUstate: Option<bool>,
}

#[derive(Deserialize)]
struct XmlTypeDefinitions {
    #[serde(default)]
    SimpleType: Vec<XmlSimpleType>,
}

#[derive(Deserialize)]
struct XmlSimpleType {
    #[serde(rename = "@name")]
    name: String,
    Real: Option<XmlUnit>,
    Enumeration: Option<XmlEnumeration>,
}

#[derive(Deserialize)]
struct XmlUnit {
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

#[derive(Deserialize)]
struct XmlEnumeration {
    #[serde(default)]
    Item: Vec<XmlItem>,
}

#[derive(Deserialize)]
struct XmlItem {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: i32,
}

#[derive(Default, Deserialize)]
struct XmlDefaultExperiment {
    #[serde(rename = "@startTime")]
    startTime: Option<f64>,
    #[serde(rename = "@stopTime")]
    stopTime: Option<f64>,
    #[serde(rename = "@tolerance")]
    tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    stepSize: Option<f64>,
}

#[derive(Deserialize)]
struct XmlModelVariables {
    #[serde(default)]
    ScalarVariable: Vec<XmlScalarVariable>,
}

#[derive(Deserialize)]
struct XmlScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    valueReference: u32,
    #[serde(rename = "@causality")]
    causality: Option<String>,
    #[serde(rename = "@variability")]
    variability: Option<String>,
    Real: Option<XmlTyped<f64>>,
    Integer: Option<XmlTyped<i32>>,
    Enumeration: Option<XmlTyped<i32>>,
    Boolean: Option<XmlTyped<bool>>,
    String: Option<XmlTyped<String>>,
}

#[derive(Deserialize)]
struct XmlTyped<T> {
    #[serde(rename = "@start")]
    start: Option<T>,
    #[serde(rename = "@declaredType")]
    declaredType: Option<String>,
    #[serde(rename = "@unit")]
    unit: Option<String>,
}

impl XmlScalarVariable {
    fn variable(self, types: &[XmlSimpleType]) -> Result<Variable, DescriptionError> {
        let declared = |name: &Option<String>| {
            name.as_ref()
                .and_then(|n| types.iter().find(|t| &t.name == n))
        };
        let bad = |what: String| DescriptionError::Unsupported(format!("{}: {what}", self.name));
        let (kind, start, unit) = if let Some(r) = &self.Real {
            let unit = r.unit.clone().or_else(|| {
                declared(&r.declaredType)
                    .and_then(|t| t.Real.as_ref())
                    .and_then(|u| u.unit.clone())
            });
            (Type::Real, r.start.map(Start::Real), unit)
        } else if let Some(i) = &self.Integer {
            (Type::Integer, i.start.map(Start::Integer), None)
        } else if let Some(e) = &self.Enumeration {
            let t = declared(&e.declaredType)
                .and_then(|t| t.Enumeration.as_ref())
                .ok_or_else(|| {
                    bad(format!(
                        "Enumeration of undeclared type {:?}",
                        e.declaredType
                    ))
                })?;
            let items = t.Item.iter().map(|i| (i.name.clone(), i.value)).collect();
            (Type::Enumeration(items), e.start.map(Start::Integer), None)
        } else if let Some(b) = &self.Boolean {
            (Type::Boolean, b.start.map(Start::Boolean), None)
        } else if let Some(s) = &self.String {
            (Type::String, s.start.clone().map(Start::String), None)
        } else {
            return Err(bad("no type element".into()));
        };
        let causality = match self.causality.as_deref().unwrap_or("local") {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            other => return Err(bad(format!("causality {other:?}"))),
        };
        Ok(Variable {
            name: self.name,
            vr: self.valueReference,
            causality,
            variability: self.variability.unwrap_or_else(|| "continuous".into()),
            kind,
            start,
            unit,
        })
    }
}
