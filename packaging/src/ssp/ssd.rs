//! The serde tree of `SystemStructure.ssd` (SSP 1.0 System Structure Description).

#![allow(non_snake_case)]

use serde::Serialize;

/// `<ssd:SystemStructureDescription>`, the root of `SystemStructure.ssd`.
#[derive(Clone, Debug, Serialize)]
#[serde(rename = "ssd:SystemStructureDescription")]
pub struct SystemStructureDescription {
    #[serde(rename = "@xmlns:ssd")]
    pub(super) xmlns_ssd: &'static str,
    #[serde(rename = "@xmlns:ssc")]
    pub(super) xmlns_ssc: &'static str,
    /// `"1.0"`.
    #[serde(rename = "@version")]
    pub version: &'static str,
    /// The system structure's name.
    #[serde(rename = "@name")]
    pub name: String,
    /// `generationTool`.
    #[serde(rename = "@generationTool")]
    pub generationTool: &'static str,
    /// `license`.
    #[serde(rename = "@license")]
    pub license: String,
    /// The root system.
    #[serde(rename = "ssd:System")]
    pub System: System,
    /// The units the connectors use.
    #[serde(rename = "ssd:Units", skip_serializing_if = "Option::is_none")]
    pub Units: Option<Units>,
    /// Start and stop time.
    #[serde(rename = "ssd:DefaultExperiment")]
    pub DefaultExperiment: DefaultExperiment,
}

/// `<ssd:System>`.
#[derive(Clone, Debug, Serialize)]
pub struct System {
    /// `name`.
    #[serde(rename = "@name")]
    pub name: String,
    /// `description`.
    #[serde(rename = "@description")]
    pub description: String,
    /// The components.
    #[serde(rename = "ssd:Elements")]
    pub Elements: Elements,
    /// The connections.
    #[serde(rename = "ssd:Connections")]
    pub Connections: Connections,
}

/// `<ssd:Elements>`.
#[derive(Clone, Debug, Serialize)]
pub struct Elements {
    /// The components.
    #[serde(rename = "ssd:Component")]
    pub Component: Vec<SsdComponent>,
}

/// `<ssd:Component>`: one FMU.
#[derive(Clone, Debug, Serialize)]
pub struct SsdComponent {
    /// Element name.
    #[serde(rename = "@name")]
    pub name: String,
    /// `application/x-fmu-sharedlibrary`.
    #[serde(rename = "@type")]
    pub r#type: &'static str,
    /// The FMU inside the archive.
    #[serde(rename = "@source")]
    pub source: String,
    /// `CoSimulation`.
    #[serde(rename = "@implementation")]
    pub implementation: &'static str,
    /// The wired variables.
    #[serde(rename = "ssd:Connectors")]
    pub Connectors: Connectors,
    /// The parameter set, if any.
    #[serde(
        rename = "ssd:ParameterBindings",
        skip_serializing_if = "Option::is_none"
    )]
    pub ParameterBindings: Option<ParameterBindings>,
}

/// `<ssd:Connectors>`.
#[derive(Clone, Debug, Serialize)]
pub struct Connectors {
    /// The connectors.
    #[serde(rename = "ssd:Connector")]
    pub Connector: Vec<Connector>,
}

/// `<ssd:Connector>`.
#[derive(Clone, Debug, Serialize)]
pub struct Connector {
    /// The FMU variable's name.
    #[serde(rename = "@name")]
    pub name: &'static str,
    /// `input` or `output` (the variable's causality).
    #[serde(rename = "@kind")]
    pub kind: &'static str,
    /// The type element.
    #[serde(rename = "$value")]
    pub r#type: ConnectorType,
}

/// The type element of a connector (`ssc:GTypeChoice`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ConnectorType {
    /// `<ssc:Real unit="…"/>`.
    #[serde(rename = "ssc:Real")]
    Real {
        /// The unit, declared in `<ssd:Units>`.
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
    },
    /// `<ssc:Integer/>`.
    #[serde(rename = "ssc:Integer")]
    Integer {},
    /// `<ssc:Boolean/>`.
    #[serde(rename = "ssc:Boolean")]
    Boolean {},
}

/// `<ssd:ParameterBindings>`.
#[derive(Clone, Debug, Serialize)]
pub struct ParameterBindings {
    /// The bindings.
    #[serde(rename = "ssd:ParameterBinding")]
    pub ParameterBinding: Vec<ParameterBinding>,
}

/// `<ssd:ParameterBinding>` of a parameter file in the archive.
#[derive(Clone, Debug, Serialize)]
pub struct ParameterBinding {
    /// `application/x-ssp-parameter-set`.
    #[serde(rename = "@type")]
    pub r#type: &'static str,
    /// The `.ssv` inside the archive (resolved against the `.ssd`).
    #[serde(rename = "@source")]
    pub source: String,
}

/// `<ssd:Connections>`.
#[derive(Clone, Debug, Serialize)]
pub struct Connections {
    /// The connections.
    #[serde(rename = "ssd:Connection")]
    pub Connection: Vec<SsdConnection>,
}

/// `<ssd:Connection>`.
#[derive(Clone, Debug, Serialize)]
pub struct SsdConnection {
    /// Source element.
    #[serde(rename = "@startElement")]
    pub startElement: String,
    /// Source connector.
    #[serde(rename = "@startConnector")]
    pub startConnector: &'static str,
    /// Sink element.
    #[serde(rename = "@endElement")]
    pub endElement: String,
    /// Sink connector.
    #[serde(rename = "@endConnector")]
    pub endConnector: &'static str,
}

/// `<ssd:Units>` / `<ssv:Units>`: a list of `<ssc:Unit>`.
#[derive(Clone, Debug, Serialize)]
pub struct Units {
    /// The units.
    #[serde(rename = "ssc:Unit")]
    pub Unit: Vec<Unit>,
}

/// `<ssc:Unit>`.
#[derive(Clone, Debug, Serialize)]
pub struct Unit {
    /// The unit string, as in the FMUs' `<UnitDefinitions>`.
    #[serde(rename = "@name")]
    pub name: &'static str,
    /// SI base-unit exponents.
    #[serde(rename = "ssc:BaseUnit")]
    pub BaseUnit: BaseUnit,
}

/// `<ssc:BaseUnit>`; zero exponents are left out (their default).
#[derive(Clone, Debug, Serialize)]
pub struct BaseUnit {
    /// Exponent of kg.
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    /// Exponent of m.
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    /// Exponent of s.
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    /// Exponent of rad.
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
}

/// `<ssd:DefaultExperiment>`.
#[derive(Clone, Debug, Serialize)]
pub struct DefaultExperiment {
    /// Start time, in s.
    #[serde(rename = "@startTime")]
    pub startTime: f64,
    /// Stop time, in s.
    #[serde(rename = "@stopTime")]
    pub stopTime: f64,
}
