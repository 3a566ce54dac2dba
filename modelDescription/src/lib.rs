//! FMI 2.0 `modelDescription.xml` for the FMUs of this workspace: the variable table a
//! model declares once ([`ModelInfo`]), the rules of the standard it must satisfy
//! ([`validate`]), and the XML writer ([`model_description_xml`], serde + quick-xml).
//!
//! The same table drives the value-reference dispatch of `fmi2-export` and the XML, and
//! both derive the GUID with [`guid`], so the binary and its description cannot disagree:
//! an FMU whose XML was written from a different table refuses to instantiate.
//!
//! ```
//! use model_description::*;
//!
//! static VARIABLES: &[Variable] = &[Variable {
//!     bounds: Bounds::NONE,
//!     name: "k",
//!     vr: 0,
//!     causality: Causality::Parameter,
//!     variability: Variability::Fixed,
//!     initial: None,
//!     description: "spring stiffness",
//!     kind: Kind::Real { unit: Some("N/m"), start: Some(4.0), derivative_of: None },
//! }];
//! let info = ModelInfo {
//!     model_name: "Spring",
//!     model_identifier: "Spring",
//!     description: "a spring",
//!     author: "me",
//!     version: "1.0",
//!     license: "MIT",
//!     model_exchange: false,
//!     directional_derivatives: false,
//!     n_states: 0,
//!     n_event_indicators: 0,
//!     variables: VARIABLES,
//!     enumerations: &[],
//!     structure: ModelStructure::default(),
//!     default_experiment: DefaultExperiment {
//!         start_time: 0.0, stop_time: 1.0, tolerance: 1e-6, step_size: 1e-3,
//!     },
//! };
//! let xml = model_description_xml(&info).unwrap();
//! assert!(xml.contains(&format!("guid=\"{}\"", guid(&info))));
//! assert!(xml.contains("<Unit name=\"N/m\">"));
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod hash;
pub mod rules;
pub mod schema;
pub mod schema3;
pub mod table;
pub mod units;
mod validate;
mod xml;
mod xml3;

pub use rules::BaseType;
pub use table::*;
pub use validate::{DescriptionError, is_structured_name, validate};
pub use xml::{GENERATION_TOOL, model_description, model_description_xml};
pub use xml3::{model_description3, model_description3_xml};

/// A log category the FMUs declare in `<LogCategories>` and accept in
/// `fmi2SetDebugLogging`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogCategory {
    /// The name passed to the logger and to `fmi2SetDebugLogging`.
    pub name: &'static str,
    /// What is logged under it.
    pub description: &'static str,
}

/// The log categories, in the order of `fmi2_export::logging::Category` (the one list
/// both the XML and the binary use).
pub const LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory {
        name: "logEvents",
        description: "Calls that change the instance's state (instantiate, initialise, reset, \
            terminate, ...); only when enabled by fmi2SetDebugLogging",
    },
    LogCategory {
        name: "logStatusWarning",
        description: "Calls that returned fmi2Warning; always logged",
    },
    LogCategory {
        name: "logStatusDiscard",
        description: "Calls that returned fmi2Discard; always logged",
    },
    LogCategory {
        name: "logStatusError",
        description: "Calls that returned fmi2Error (invalid arguments, illegal call sequence, \
            model errors); always logged",
    },
    LogCategory {
        name: "logStatusFatal",
        description: "Calls that returned fmi2Fatal (an internal failure); always logged",
    },
    LogCategory {
        name: "logAll",
        description: "All of the above",
    },
];

/// Version of the GUID derivation; bump it to invalidate every GUID.
const GUID_SCHEME: u64 = 3;

/// The FMU's GUID, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: a 128-bit FNV-1a hash of
/// everything in `info` (identity, every variable's attributes and start value,
/// enumerations, model structure, default experiment) and of the log categories. Any
/// change of the interface changes it; the same table always gives the same GUID.
pub fn guid(info: &ModelInfo) -> String {
    let mut h = hash::Fnv1a128::default();
    h.feed(GUID_SCHEME);
    for s in [
        info.model_name,
        info.model_identifier,
        info.description,
        info.author,
        info.version,
        info.license,
    ] {
        h.feed(s);
    }
    h.feed(info.model_exchange)
        .feed(info.directional_derivatives)
        .feed(info.n_states)
        .feed(info.n_event_indicators);
    for v in info.variables {
        h.feed(v.name)
            .feed(v.vr)
            .feed(v.causality.as_str())
            .feed(v.variability.as_str())
            .feed(v.description);
        h.opt(v.initial.map(Initial::as_str));
        h.opt(v.bounds.min).opt(v.bounds.max).feed(v.bounds.odd);
        match v.kind {
            Kind::Real {
                unit,
                start,
                derivative_of,
            } => h.feed("Real").opt(unit).opt(start).opt(derivative_of),
            Kind::Integer { start } => h.feed("Integer").opt(start),
            Kind::Boolean { start } => h.feed("Boolean").opt(start),
            Kind::Enumeration { type_name, start } => {
                h.feed("Enumeration").feed(type_name).opt(start)
            }
        };
    }
    for e in info.enumerations {
        h.feed(e.name).feed(e.items.len());
        for &(name, value, description) in e.items {
            h.feed(name).feed(value).feed(description);
        }
    }
    let st = &info.structure;
    for list in [&st.outputs, &st.derivatives, &st.initial_unknowns] {
        h.feed(list.len());
        for u in list {
            h.feed(u.vr);
            match &u.dependencies {
                Dependencies::All => h.feed(u64::MAX),
                Dependencies::On(d) => d.iter().fold(h.feed(d.len()), |h, &vr| h.feed(vr)),
            };
        }
    }
    let e = info.default_experiment;
    h.feed(e.start_time)
        .feed(e.stop_time)
        .feed(e.tolerance)
        .feed(e.step_size);
    for c in LOG_CATEGORIES {
        h.feed(c.name);
    }
    let x = h.finish();
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        x >> 96,
        (x >> 80) & 0xffff,
        (x >> 64) & 0xffff,
        (x >> 48) & 0xffff,
        x & 0xffff_ffff_ffff
    )
}

#[cfg(test)]
mod tests;
