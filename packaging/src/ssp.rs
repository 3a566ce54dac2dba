//! `dist/FlexibleSpaceRobot_IFSM.ssp`: the closed loop as an SSP 1.0 system
//! (System Structure and Parameterization, <https://ssp-standard.org>).
//!
//! The archive holds
//!
//! - `SystemStructure.ssd`: one system with the components `plant`
//!   (`resources/FlexibleSpaceRobot.fmu`) and `controller` (`resources/IfsmController.fmu`),
//!   a connector for every wired variable and the connections;
//! - `resources/*.fmu`: the two FMUs as written to `dist/`;
//! - `resources/paper.ssv`: the parameter set `paper` (every parameter of both FMUs at
//!   its start value, i.e. the paper's Sec. 5 scenario with controller mode IFSM), bound
//!   to both components through `ssd:ParameterBindings`.
//!
//! The wiring is computed, never listed: [`connections`] connects every output of one
//! component to the input of the same name of another (the rule of `spacerobot.cosim`),
//! from the components' variable tables. The parameters are the tables' `parameter`
//! variables with their start values ([`parameters`]).
//!
//! Choices made for the importers this archive is tested with (tests/test_ssp.py):
//!
//! - Elements use the prefixes `ssd:`, `ssc:`, `ssv:` exactly: ecos (ecospy 0.7.2) reads
//!   the XML by prefixed name, not by namespace (with another prefix it reports
//!   "Unsupported SSP version: ''").
//! - Every connector carries its type and unit (`<ssc:Real unit="rad"/>`), the units
//!   declared in `<ssd:Units>`.
//! - Enumeration parameters (`mode`, `trajectory`, `integrator`) are written as
//!   `ssv:Integer` with the item's value (the value `fmi2SetInteger` takes): ecos 0.7.2
//!   rejects the whole archive on an `ssv:Enumeration` ("Unknown XML node in
//!   ssv:Parameter encountered!").
//! - The one parameter set is bound to each component with bare names (SSP: a
//!   component's parameter names are its variable names; a value whose name the
//!   component does not have is ignored). The two FMUs' parameter names are disjoint
//!   ([`parameter_values`] checks), so no value reaches the wrong component.

#![allow(non_snake_case)]

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;

use model_description::{BaseType, Causality, Kind, ModelInfo, Variable, units};
use serde::Serialize;

/// Namespace of `SystemStructure.ssd` (prefix `ssd`).
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// Namespace of the common types (prefix `ssc`).
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// Namespace of parameter value files (prefix `ssv`).
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// `generationTool` of the files written here.
pub const GENERATION_TOOL: &str = concat!(
    "packaging ",
    env!("CARGO_PKG_VERSION"),
    " (Rust, quick-xml)"
);

/// One FMU of the system.
#[derive(Clone, Copy, Debug)]
pub struct Component<'a> {
    /// The element name in the system (`plant`, `controller`).
    pub name: &'a str,
    /// The FMU's variable table.
    pub info: &'a ModelInfo,
}

impl Component<'_> {
    /// The FMU's path inside the archive: `resources/<modelIdentifier>.fmu`.
    pub fn source(&self) -> String {
        format!("resources/{}.fmu", self.info.model_identifier)
    }
}

/// One connection: output `name` of `from` feeds the input `name` of `to`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Connection {
    /// Element name of the component whose output it is.
    pub from: String,
    /// Element name of the component whose input it is.
    pub to: String,
    /// The variable name (the same on both sides).
    pub name: &'static str,
}

/// The wiring rule: every output of a component feeds the input of the same name of
/// every other component. Both must have the same base type and unit, and no input may
/// be fed twice; otherwise the error names the variable. Ordered by source component,
/// then by the source's variable table.
pub fn connections(components: &[Component]) -> Result<Vec<Connection>, String> {
    let mut fed: BTreeMap<(&str, &str), &str> = BTreeMap::new();
    let mut out = Vec::new();
    for from in components {
        for output in outputs(from.info) {
            for to in components.iter().filter(|c| c.name != from.name) {
                let Some(input) = to
                    .info
                    .variables
                    .iter()
                    .find(|v| v.name == output.name && v.causality == Causality::Input)
                else {
                    continue;
                };
                if output.kind.base_type() != input.kind.base_type() {
                    return Err(format!(
                        "{}.{} is {} but {}.{} is {}",
                        from.name,
                        output.name,
                        output.kind.base_type().name(),
                        to.name,
                        input.name,
                        input.kind.base_type().name()
                    ));
                }
                if output.unit() != input.unit() {
                    return Err(format!(
                        "{}.{} has unit {:?} but {}.{} has unit {:?}",
                        from.name,
                        output.name,
                        output.unit(),
                        to.name,
                        input.name,
                        input.unit()
                    ));
                }
                if let Some(other) = fed.insert((to.name, input.name), from.name) {
                    return Err(format!(
                        "{}.{} would be fed by both {other} and {}",
                        to.name, input.name, from.name
                    ));
                }
                out.push(Connection {
                    from: from.name.to_owned(),
                    to: to.name.to_owned(),
                    name: output.name,
                });
            }
        }
    }
    Ok(out)
}

fn outputs(info: &ModelInfo) -> impl Iterator<Item = &'static Variable> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
}

/// A parameter value of the `.ssv`.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `ssv:Real`, with the variable's unit.
    Real(f64, Option<&'static str>),
    /// `ssv:Integer` (Integer variables, and Enumerations by item value).
    Integer(i32),
    /// `ssv:Boolean`.
    Boolean(bool),
}

/// The parameters of a variable table (causality `parameter`) with their start values.
pub fn parameters(info: &ModelInfo) -> Vec<(&'static str, Value)> {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| {
            let value = match v.kind {
                Kind::Real { unit, start, .. } => Value::Real(start?, unit),
                Kind::Integer { start } | Kind::Enumeration { start, .. } => Value::Integer(start?),
                Kind::Boolean { start } => Value::Boolean(start?),
            };
            Some((v.name, value))
        })
        .collect()
}

// ----------------------------------------------------------------- SSD serde tree

/// `<ssd:SystemStructureDescription>`, the root of `SystemStructure.ssd`.
#[derive(Clone, Debug, Serialize)]
#[serde(rename = "ssd:SystemStructureDescription")]
pub struct SystemStructureDescription {
    #[serde(rename = "@xmlns:ssd")]
    xmlns_ssd: &'static str,
    #[serde(rename = "@xmlns:ssc")]
    xmlns_ssc: &'static str,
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

// ----------------------------------------------------------------- SSV serde tree

/// `<ssv:ParameterSet>`, the root of a `.ssv` file.
#[derive(Clone, Debug, Serialize)]
#[serde(rename = "ssv:ParameterSet")]
pub struct ParameterSet {
    #[serde(rename = "@xmlns:ssv")]
    xmlns_ssv: &'static str,
    #[serde(rename = "@xmlns:ssc")]
    xmlns_ssc: &'static str,
    /// `"1.0"`.
    #[serde(rename = "@version")]
    pub version: &'static str,
    /// The set's name (ecos: the name `init(parameter_set=…)` selects).
    #[serde(rename = "@name")]
    pub name: String,
    /// `generationTool`.
    #[serde(rename = "@generationTool")]
    pub generationTool: &'static str,
    /// The values.
    #[serde(rename = "ssv:Parameters")]
    pub Parameters: Parameters,
    /// The units the Real values use.
    #[serde(rename = "ssv:Units", skip_serializing_if = "Option::is_none")]
    pub Units: Option<Units>,
}

/// `<ssv:Parameters>`.
#[derive(Clone, Debug, Serialize)]
pub struct Parameters {
    /// The values.
    #[serde(rename = "ssv:Parameter")]
    pub Parameter: Vec<Parameter>,
}

/// `<ssv:Parameter>`.
#[derive(Clone, Debug, Serialize)]
pub struct Parameter {
    /// The variable name.
    #[serde(rename = "@name")]
    pub name: &'static str,
    /// The typed value.
    #[serde(rename = "$value")]
    pub value: ParameterValue,
}

/// The typed value of an `<ssv:Parameter>`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ParameterValue {
    /// `<ssv:Real value="…" unit="…"/>`.
    #[serde(rename = "ssv:Real")]
    Real {
        /// The value.
        #[serde(rename = "@value")]
        value: f64,
        /// The unit, declared in `<ssv:Units>`.
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
    },
    /// `<ssv:Integer value="…"/>`.
    #[serde(rename = "ssv:Integer")]
    Integer {
        /// The value.
        #[serde(rename = "@value")]
        value: i32,
    },
    /// `<ssv:Boolean value="…"/>`.
    #[serde(rename = "ssv:Boolean")]
    Boolean {
        /// The value.
        #[serde(rename = "@value")]
        value: bool,
    },
}

// ----------------------------------------------------------------- builders

/// What the archive is called and says about itself.
#[derive(Clone, Copy, Debug)]
pub struct SystemInfo<'a> {
    /// `name` of the system structure and of its root system.
    pub name: &'a str,
    /// `description` of the root system.
    pub description: &'a str,
    /// The parameter set's name (`paper`).
    pub parameter_set: &'a str,
    /// Its path in the archive (`resources/paper.ssv`).
    pub parameter_source: &'a str,
    /// Licence text of the archive.
    pub license: &'a str,
}

fn units(names: impl IntoIterator<Item = &'static str>) -> Result<Option<Units>, String> {
    let names: BTreeSet<&'static str> = names.into_iter().collect();
    let nonzero = |e: i32| (e != 0).then_some(e);
    let list = names
        .into_iter()
        .map(|name| {
            let b = units::base_units(name).ok_or_else(|| format!("unknown unit {name:?}"))?;
            Ok(Unit {
                name,
                BaseUnit: BaseUnit {
                    kg: nonzero(b.kg),
                    m: nonzero(b.m),
                    s: nonzero(b.s),
                    rad: nonzero(b.rad),
                },
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((!list.is_empty()).then_some(Units { Unit: list }))
}

fn connector_type(v: &Variable) -> ConnectorType {
    match v.kind.base_type() {
        BaseType::Real => ConnectorType::Real { unit: v.unit() },
        BaseType::Boolean => ConnectorType::Boolean {},
        _ => ConnectorType::Integer {},
    }
}

/// The serde tree of `SystemStructure.ssd`: the components with a connector for every
/// variable in [`connections`] (in variable-table order) and the binding of the
/// parameter set, the connections, the connectors' units and the default experiment
/// (the first component's start and stop time).
pub fn system_structure(
    system: &SystemInfo,
    components: &[Component],
) -> Result<SystemStructureDescription, String> {
    let first = components.first().ok_or("a system needs components")?;
    let wiring = connections(components)?;
    let mut used_units = Vec::new();
    let elements = components
        .iter()
        .map(|c| {
            let wired = |v: &Variable| {
                wiring.iter().any(|w| {
                    w.name == v.name
                        && ((w.from == c.name && v.causality == Causality::Output)
                            || (w.to == c.name && v.causality == Causality::Input))
                })
            };
            let connectors: Vec<Connector> = c
                .info
                .variables
                .iter()
                .filter(|v| wired(v))
                .map(|v| {
                    used_units.extend(v.unit());
                    Connector {
                        name: v.name,
                        kind: v.causality.as_str(),
                        r#type: connector_type(v),
                    }
                })
                .collect();
            SsdComponent {
                name: c.name.to_owned(),
                r#type: "application/x-fmu-sharedlibrary",
                source: c.source(),
                implementation: "CoSimulation",
                Connectors: Connectors {
                    Connector: connectors,
                },
                ParameterBindings: Some(ParameterBindings {
                    ParameterBinding: vec![ParameterBinding {
                        r#type: "application/x-ssp-parameter-set",
                        source: system.parameter_source.to_owned(),
                    }],
                }),
            }
        })
        .collect();
    let ex = first.info.default_experiment;
    Ok(SystemStructureDescription {
        xmlns_ssd: NS_SSD,
        xmlns_ssc: NS_SSC,
        version: "1.0",
        name: system.name.to_owned(),
        generationTool: GENERATION_TOOL,
        license: system.license.to_owned(),
        System: System {
            name: system.name.to_owned(),
            description: system.description.to_owned(),
            Elements: Elements {
                Component: elements,
            },
            Connections: Connections {
                Connection: wiring
                    .iter()
                    .map(|w| SsdConnection {
                        startElement: w.from.clone(),
                        startConnector: w.name,
                        endElement: w.to.clone(),
                        endConnector: w.name,
                    })
                    .collect(),
            },
        },
        Units: units(used_units)?,
        DefaultExperiment: DefaultExperiment {
            startTime: ex.start_time,
            stopTime: ex.stop_time,
        },
    })
}

/// The serde tree of the `.ssv`: [`parameters`] of every component under its bare
/// name. Fails if two components share a parameter name (SSP would apply the value to
/// both).
pub fn parameter_values(
    system: &SystemInfo,
    components: &[Component],
) -> Result<ParameterSet, String> {
    let mut owner: BTreeMap<&str, &str> = BTreeMap::new();
    let mut list = Vec::new();
    let mut used_units = Vec::new();
    for c in components {
        for (name, value) in parameters(c.info) {
            if let Some(other) = owner.insert(name, c.name) {
                return Err(format!(
                    "parameter {name} exists in both {other} and {}: one parameter set bound to \
                        both would set it in both",
                    c.name
                ));
            }
            let value = match value {
                Value::Real(value, unit) => {
                    used_units.extend(unit);
                    ParameterValue::Real { value, unit }
                }
                Value::Integer(value) => ParameterValue::Integer { value },
                Value::Boolean(value) => ParameterValue::Boolean { value },
            };
            list.push(Parameter { name, value });
        }
    }
    Ok(ParameterSet {
        xmlns_ssv: NS_SSV,
        xmlns_ssc: NS_SSC,
        version: "1.0",
        name: system.parameter_set.to_owned(),
        generationTool: GENERATION_TOOL,
        Parameters: Parameters { Parameter: list },
        Units: units(used_units)?,
    })
}

/// A serde tree as an XML document (UTF-8, with declaration, indented).
pub fn to_xml<T: Serialize>(tree: &T) -> Result<String, String> {
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut xml);
    ser.indent(' ', 2);
    tree.serialize(ser)
        .map_err(|e| format!("XML serialisation failed: {e}"))?;
    xml.push('\n');
    Ok(xml)
}

/// Writes the `.ssp` archive to `path`: `SystemStructure.ssd`, the `.ssv` and each
/// component's FMU (`fmus[i]` is the content of `components[i]`'s FMU).
pub fn write_ssp(
    path: &std::path::Path,
    system: &SystemInfo,
    components: &[Component],
    fmus: &[Vec<u8>],
) -> Result<(), String> {
    if fmus.len() != components.len() {
        return Err("one FMU per component".into());
    }
    let ssd = to_xml(&system_structure(system, components)?)?;
    let ssv = to_xml(&parameter_values(system, components)?)?;
    let mut entries = vec![
        ("SystemStructure.ssd".to_owned(), ssd.into_bytes()),
        (system.parameter_source.to_owned(), ssv.into_bytes()),
    ];
    for (c, fmu) in components.iter().zip(fmus) {
        entries.push((c.source(), fmu.clone()));
    }
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| err(&e))?;
        zip.write_all(&data).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{DefaultExperiment as Dex, ModelStructure};
    use quick_xml::XmlVersion;
    use quick_xml::events::Event;

    fn plant() -> Component<'static> {
        Component {
            name: "plant",
            info: fmu_plant::variables::info(),
        }
    }

    fn controller() -> Component<'static> {
        Component {
            name: "controller",
            info: fmu_controller::variables::info(),
        }
    }

    const SYSTEM: SystemInfo<'static> = SystemInfo {
        name: "Test",
        description: "test system",
        parameter_set: "paper",
        parameter_source: "resources/paper.ssv",
        license: "MIT",
    };

    /// (element name, attributes) of every start/empty element of a document.
    fn elements(xml: &str) -> Vec<(String, BTreeMap<String, String>)> {
        let mut reader = quick_xml::Reader::from_str(xml);
        let mut out = Vec::new();
        loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Start(e) | Event::Empty(e) => {
                    let attrs = e
                        .attributes()
                        .map(|a| {
                            let a = a.expect("attribute");
                            (
                                a.key.into_inner().to_owned(),
                                a.normalized_value(XmlVersion::Implicit1_0)
                                    .unwrap()
                                    .into_owned(),
                            )
                        })
                        .collect();
                    out.push((e.name().into_inner().to_owned(), attrs));
                }
                Event::Eof => break,
                _ => {}
            }
        }
        out
    }

    #[test]
    fn the_loop_is_20_states_one_way_and_3_torques_back() {
        let wiring = connections(&[plant(), controller()]).unwrap();
        let forward: Vec<_> = wiring.iter().filter(|w| w.from == "plant").collect();
        let back: Vec<_> = wiring.iter().filter(|w| w.from == "controller").collect();
        assert_eq!(forward.len(), 20);
        assert_eq!(back.len(), 3);
        assert!(forward.iter().all(|w| w.to == "controller"));
        assert!(back.iter().all(|w| w.to == "plant"));
        let names: Vec<_> = back.iter().map(|w| w.name).collect();
        assert_eq!(names, ["tau0", "tau_m1", "tau_m2"]);
        // The 20 forward ones are exactly the plant's states: the continuous outputs the
        // controller declares as inputs (its inputs start with the 20 states).
        let states: Vec<_> = fmu_controller::variables::info().variables[..20]
            .iter()
            .map(|v| v.name)
            .collect();
        let fwd: Vec<_> = forward.iter().map(|w| w.name).collect();
        assert_eq!(fwd, states);
    }

    #[test]
    fn ssd_lists_the_connections_and_a_connector_at_each_end() {
        let xml = to_xml(&system_structure(&SYSTEM, &[plant(), controller()]).unwrap()).unwrap();
        let els = elements(&xml);
        assert_eq!(els[0].0, "ssd:SystemStructureDescription");
        assert_eq!(els[0].1["xmlns:ssd"], NS_SSD);
        assert_eq!(els[0].1["version"], "1.0");
        let mut connectors: BTreeMap<(String, String), (String, String)> = BTreeMap::new();
        let mut component = String::new();
        let mut units = BTreeSet::new();
        let mut connections = Vec::new();
        let mut current: Option<(String, String)> = None;
        for (name, a) in &els {
            match name.as_str() {
                "ssd:Component" => component = a["name"].clone(),
                "ssd:Connector" => {
                    current = Some((component.clone(), a["name"].clone()));
                    connectors.insert(current.clone().unwrap(), (a["kind"].clone(), String::new()));
                }
                "ssc:Real" => {
                    let key = current.take().expect("ssc:Real inside a connector");
                    connectors.get_mut(&key).unwrap().1 =
                        a.get("unit").cloned().unwrap_or_default();
                }
                "ssc:Unit" => {
                    units.insert(a["name"].clone());
                }
                "ssd:Connection" => connections.push(a.clone()),
                _ => {}
            }
        }
        assert_eq!(connections.len(), 23);
        assert_eq!(connectors.len(), 46, "one connector per connection end");
        for c in &connections {
            assert_eq!(c["startConnector"], c["endConnector"], "wired by name");
            let start = &connectors[&(c["startElement"].clone(), c["startConnector"].clone())];
            let end = &connectors[&(c["endElement"].clone(), c["endConnector"].clone())];
            assert_eq!((start.0.as_str(), end.0.as_str()), ("output", "input"));
            assert_eq!(start.1, end.1, "unit of {}", c["startConnector"]);
            assert!(units.contains(&start.1), "unit {} declared", start.1);
        }
        let sources: Vec<_> = els
            .iter()
            .filter(|(n, _)| n == "ssd:Component")
            .map(|(_, a)| (a["name"].as_str(), a["source"].as_str()))
            .collect();
        assert_eq!(
            sources,
            [
                ("plant", "resources/FlexibleSpaceRobot.fmu"),
                ("controller", "resources/IfsmController.fmu")
            ]
        );
        let bindings = els.iter().filter(|(n, _)| n == "ssd:ParameterBinding");
        assert!(
            bindings.clone().count() == 2
                && bindings
                    .into_iter()
                    .all(|(_, a)| a["source"] == "resources/paper.ssv")
        );
    }

    #[test]
    fn ssv_holds_every_parameter_at_its_start_value() {
        let xml = to_xml(&parameter_values(&SYSTEM, &[plant(), controller()]).unwrap()).unwrap();
        let els = elements(&xml);
        assert_eq!(els[0].0, "ssv:ParameterSet");
        assert_eq!(els[0].1["name"], "paper");
        let mut written: BTreeMap<String, (String, String)> = BTreeMap::new();
        let mut name = String::new();
        for (el, a) in &els {
            match el.as_str() {
                "ssv:Parameter" => name = a["name"].clone(),
                "ssv:Real" | "ssv:Integer" | "ssv:Boolean" => {
                    written.insert(name.clone(), (el.clone(), a["value"].clone()));
                }
                _ => {}
            }
        }
        let mut expected = 0;
        for c in [plant(), controller()] {
            for v in c
                .info
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Parameter)
            {
                expected += 1;
                let (el, text) = &written[v.name];
                match v.kind {
                    Kind::Real { start, .. } => {
                        assert_eq!(el, "ssv:Real");
                        assert_eq!(text.parse::<f64>().unwrap(), start.unwrap(), "{}", v.name);
                    }
                    Kind::Integer { start } | Kind::Enumeration { start, .. } => {
                        assert_eq!(el, "ssv:Integer");
                        assert_eq!(text.parse::<i32>().unwrap(), start.unwrap(), "{}", v.name);
                    }
                    Kind::Boolean { start } => {
                        assert_eq!(el, "ssv:Boolean");
                        assert_eq!(text.parse::<bool>().unwrap(), start.unwrap(), "{}", v.name);
                    }
                }
            }
        }
        assert_eq!(written.len(), expected);
        // The paper's scenario: controller mode IFSM (item value 1 of Mode).
        let modes = fmu_controller::variables::info().enumerations;
        let mode = modes.iter().find(|e| e.name == "Mode").unwrap();
        let ifsm = mode.items.iter().find(|m| m.0 == "IFSM").unwrap().1;
        assert_eq!(written["mode"], ("ssv:Integer".into(), ifsm.to_string()));
    }

    static A: [Variable; 2] = [
        Variable::real("x", 0, "x")
            .output(model_description::Initial::Exact)
            .with_unit("m")
            .with_start(0.0),
        Variable::real("k", 1, "k")
            .parameter()
            .with_unit("N/m")
            .with_start(1.0),
    ];
    static B_RAD: [Variable; 2] = [
        Variable::real("x", 0, "x")
            .input()
            .with_unit("rad")
            .with_start(0.0),
        Variable::real("k", 1, "k")
            .parameter()
            .with_unit("N/m")
            .with_start(1.0),
    ];

    fn info(variables: &'static [Variable]) -> ModelInfo {
        ModelInfo {
            model_name: "T",
            model_identifier: "T",
            description: "t",
            author: "t",
            version: "1",
            license: "MIT",
            model_exchange: false,
            n_states: 0,
            n_event_indicators: 0,
            variables,
            enumerations: &[],
            structure: ModelStructure::default(),
            default_experiment: Dex {
                start_time: 0.0,
                stop_time: 1.0,
                tolerance: 1e-6,
                step_size: 1e-3,
            },
        }
    }

    #[test]
    fn the_rule_rejects_unit_mismatch_double_feeds_and_shared_parameters() {
        let (a, b) = (info(&A), info(&B_RAD));
        let err = connections(&[
            Component {
                name: "a",
                info: &a,
            },
            Component {
                name: "b",
                info: &b,
            },
        ])
        .unwrap_err();
        assert!(err.contains("a.x") && err.contains("unit"), "{err}");
        // Two sources of x for one input.
        let c = Component {
            name: "c",
            info: &a,
        };
        let d = Component {
            name: "d",
            info: &a,
        };
        static SINK: [Variable; 1] = [Variable::real("x", 0, "x")
            .input()
            .with_unit("m")
            .with_start(0.0)];
        let sink = info(&SINK);
        let err = connections(&[
            c,
            d,
            Component {
                name: "s",
                info: &sink,
            },
        ])
        .unwrap_err();
        assert!(err.contains("s.x") && err.contains("both"), "{err}");
        // k is a parameter of both a and b.
        let err = parameter_values(
            &SYSTEM,
            &[
                c,
                Component {
                    name: "b",
                    info: &b,
                },
            ],
        )
        .unwrap_err();
        assert!(err.contains("parameter k"), "{err}");
        // The real FMUs share none.
        assert!(parameter_values(&SYSTEM, &[plant(), controller()]).is_ok());
    }
}
