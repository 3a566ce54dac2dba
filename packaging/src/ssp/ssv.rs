//! The serde tree of a `.ssv` parameter set (SSP 1.0 System Structure Parameter Values).

#![allow(non_snake_case)]

use serde::Serialize;

use super::ssd::Units;

/// `<ssv:ParameterSet>`, the root of a `.ssv` file.
#[derive(Clone, Debug, Serialize)]
#[serde(rename = "ssv:ParameterSet")]
pub struct ParameterSet {
    #[serde(rename = "@xmlns:ssv")]
    pub(super) xmlns_ssv: &'static str,
    #[serde(rename = "@xmlns:ssc")]
    pub(super) xmlns_ssc: &'static str,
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
