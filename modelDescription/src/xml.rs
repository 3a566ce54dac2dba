//! The writer: [`ModelInfo`] → [`schema`](crate::schema) types → `modelDescription.xml`.

use std::collections::{BTreeSet, HashMap};

use serde::Serialize;

use crate::schema as s;
use crate::{DescriptionError, Kind, LOG_CATEGORIES, ModelInfo, Unknown, guid, units, validate};

/// `generationTool` of every description we write.
pub const GENERATION_TOOL: &str = concat!(
    "model-description ",
    env!("CARGO_PKG_VERSION"),
    " (Rust, quick-xml)"
);

/// The complete `modelDescription.xml` of `info` (UTF-8, with XML declaration), after
/// [`validate`] accepted it.
pub fn model_description_xml(info: &ModelInfo) -> Result<String, DescriptionError> {
    serialize(&model_description(info)?, info)
}

/// `md` as a `modelDescription.xml` document (either FMI version).
pub(crate) fn serialize(md: &impl Serialize, info: &ModelInfo) -> Result<String, DescriptionError> {
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut xml);
    ser.indent(' ', 2);
    md.serialize(ser).map_err(|e| DescriptionError {
        model: info.model_identifier.to_owned(),
        problems: vec![format!("XML serialisation failed: {e}")],
    })?;
    xml.push('\n');
    Ok(xml)
}

/// The serde tree of `info`'s description, after [`validate`] accepted it.
pub fn model_description(info: &ModelInfo) -> Result<s::FmiModelDescription, DescriptionError> {
    validate(info)?;
    let index = real_indices(info);
    Ok(s::FmiModelDescription {
        fmiVersion: "2.0".into(),
        modelName: info.model_name.into(),
        guid: guid(info),
        description: info.description.into(),
        author: info.author.into(),
        version: info.version.into(),
        license: info.license.into(),
        generationTool: GENERATION_TOOL.into(),
        variableNamingConvention: "structured".into(),
        numberOfEventIndicators: info.n_event_indicators,
        ModelExchange: info.model_exchange.then(|| interface(info, false)),
        CoSimulation: Some(interface(info, true)),
        UnitDefinitions: unit_definitions(info),
        TypeDefinitions: type_definitions(info),
        LogCategories: Some(log_categories()),
        DefaultExperiment: Some(default_experiment(info)),
        ModelVariables: s::ModelVariables {
            ScalarVariable: info
                .variables
                .iter()
                .map(|v| scalar_variable(v, &index))
                .collect(),
        },
        ModelStructure: model_structure(info, &index),
    })
}

/// 1-based `<ModelVariables>` index of each Real, by value reference.
fn real_indices(info: &ModelInfo) -> HashMap<u32, usize> {
    info.variables
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.kind, Kind::Real { .. }))
        .map(|(i, v)| (v.vr, i + 1))
        .collect()
}

/// The capability flags (the same for every FMU of this workspace but
/// `providesDirectionalDerivative`, [`ModelInfo::directional_derivatives`]; FMI 2.0
/// section 2.1.9): `co_simulation` selects the `<CoSimulation>` attributes, else
/// `<ModelExchange>`.
fn interface(info: &ModelInfo, co_simulation: bool) -> s::FmuInterface {
    let cs = |v| co_simulation.then_some(v);
    s::FmuInterface {
        modelIdentifier: info.model_identifier.into(),
        needsExecutionTool: false,
        completedIntegratorStepNotNeeded: (!co_simulation).then_some(true),
        canHandleVariableCommunicationStepSize: cs(true),
        canInterpolateInputs: cs(false),
        maxOutputDerivativeOrder: co_simulation.then_some(0),
        canRunAsynchronuously: cs(false),
        canBeInstantiatedOnlyOncePerProcess: false,
        canNotUseMemoryManagementFunctions: true,
        canGetAndSetFMUstate: true,
        canSerializeFMUstate: true,
        providesDirectionalDerivative: info.directional_derivatives,
    }
}

/// `<DefaultExperiment>` (the same element in both versions).
pub(crate) fn default_experiment(info: &ModelInfo) -> s::DefaultExperiment {
    let e = info.default_experiment;
    s::DefaultExperiment {
        startTime: e.start_time,
        stopTime: e.stop_time,
        tolerance: e.tolerance,
        stepSize: e.step_size,
    }
}

/// `<LogCategories>`: [`LOG_CATEGORIES`].
pub(crate) fn log_categories() -> s::LogCategories {
    s::LogCategories {
        Category: LOG_CATEGORIES
            .iter()
            .map(|c| s::Category {
                name: c.name.into(),
                description: c.description.into(),
            })
            .collect(),
    }
}

/// The `<Item>`s of an enumeration type.
pub(crate) fn type_items(e: &crate::EnumerationType) -> Vec<s::Item> {
    e.items
        .iter()
        .map(|&(name, value, description)| s::Item {
            name: name.into(),
            value,
            description: description.into(),
        })
        .collect()
}

pub(crate) fn unit_definitions(info: &ModelInfo) -> Option<s::UnitDefinitions> {
    let used: BTreeSet<&str> = info.variables.iter().filter_map(|v| v.unit()).collect();
    let nonzero = |e: i32| (e != 0).then_some(e);
    let unit = |name: &str| {
        let b = units::base_units(name).unwrap_or_default(); // validate() checked it exists
        let base = s::BaseUnit {
            kg: nonzero(b.kg),
            m: nonzero(b.m),
            s: nonzero(b.s),
            rad: nonzero(b.rad),
        };
        s::Unit {
            name: name.into(),
            BaseUnit: (base != s::BaseUnit::default()).then_some(base),
        }
    };
    (!used.is_empty()).then(|| s::UnitDefinitions {
        Unit: used.into_iter().map(unit).collect(),
    })
}

fn type_definitions(info: &ModelInfo) -> Option<s::TypeDefinitions> {
    let simple_type = |e: &crate::EnumerationType| s::SimpleType {
        name: e.name.into(),
        Enumeration: s::Enumeration {
            Item: type_items(e),
        },
    };
    (!info.enumerations.is_empty()).then(|| s::TypeDefinitions {
        SimpleType: info.enumerations.iter().map(simple_type).collect(),
    })
}

fn scalar_variable(v: &crate::Variable, index: &HashMap<u32, usize>) -> s::ScalarVariable {
    let kind = match v.kind {
        Kind::Real {
            unit,
            start,
            derivative_of,
        } => s::TypeElement::Real(s::RealType {
            unit: unit.map(Into::into),
            min: v.bounds.min.map(real_bound),
            max: v.bounds.max.map(real_bound),
            start,
            derivative: derivative_of.map(|vr| index[&vr]),
        }),
        Kind::Integer { start } => s::TypeElement::Integer(s::IntegerType {
            min: v.bounds.min.map(integer_bound),
            max: v.bounds.max.map(integer_bound),
            start,
        }),
        Kind::Boolean { start } => s::TypeElement::Boolean(s::BooleanType { start }),
        Kind::Enumeration { type_name, start } => {
            s::TypeElement::Enumeration(s::EnumerationVariable {
                declaredType: type_name.into(),
                start,
            })
        }
    };
    s::ScalarVariable {
        name: v.name.into(),
        valueReference: v.vr,
        description: v.description.into(),
        causality: v.causality.as_str().into(),
        variability: v.variability.as_str().into(),
        initial: v.initial.map(|i| i.as_str().into()),
        kind,
    }
}

/// A Real's bound as written: the shortest text that reads back as the same number,
/// with an exponent where the plain decimal would be long ([`crate::Bounds::POSITIVE`]
/// takes about 20 characters so, not 300 digits).
pub(crate) fn real_bound(b: f64) -> String {
    let plain = b.to_string();
    if plain.len() <= 20 {
        plain
    } else {
        format!("{b:e}")
    }
}

/// An Integer's bound as written: the least integer within it (validate() made sure a
/// bound of an Integer is within `i32`).
pub(crate) fn integer_bound(b: f64) -> i32 {
    b.ceil() as i32
}

fn model_structure(info: &ModelInfo, index: &HashMap<u32, usize>) -> s::ModelStructure {
    let unknowns = |list: &[Unknown], sort: bool| {
        let mut u: Vec<s::Unknown> = list
            .iter()
            .map(|u| s::Unknown {
                index: index[&u.vr],
                dependencies: match &u.dependencies {
                    crate::Dependencies::All => None,
                    crate::Dependencies::On(deps) => {
                        let mut d: Vec<usize> = deps.iter().map(|vr| index[vr]).collect();
                        d.sort_unstable();
                        Some(d.iter().map(usize::to_string).collect::<Vec<_>>().join(" "))
                    }
                },
            })
            .collect();
        if sort {
            u.sort_by_key(|u| u.index);
        }
        (!u.is_empty()).then_some(s::Unknowns { Unknown: u })
    };
    let st = &info.structure;
    s::ModelStructure {
        Outputs: unknowns(&st.outputs, false),
        // The order of <Derivatives> is the order of the state vector: keep it.
        Derivatives: unknowns(&st.derivatives, false),
        // FMI 2.0 requires InitialUnknowns in ModelVariables order.
        InitialUnknowns: unknowns(&st.initial_unknowns, true),
    }
}
