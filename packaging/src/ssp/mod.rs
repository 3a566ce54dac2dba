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

mod ssd;
mod ssv;
#[cfg(test)]
mod tests;
mod wiring;

pub use ssd::*;
pub use ssv::*;
pub use wiring::*;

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
