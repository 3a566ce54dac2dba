//! `documentation/index.html` of an FMU, generated from its variable table.

use model_description::{Causality, Kind, ModelInfo};

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

/// The page's style sheet.
const STYLE: &str = "body{font-family:sans-serif;max-width:70em;margin:2em auto}\
    table{border-collapse:collapse}\
    td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}";

/// The names of the variables of causality `c`, as a comma-separated list of `<code>`.
fn names_of(info: &ModelInfo, c: Causality) -> (usize, String) {
    let names: Vec<String> = info
        .variables
        .iter()
        .filter(|v| v.causality == c)
        .map(|v| format!("<code>{}</code>", esc(v.name)))
        .collect();
    (names.len(), names.join(", "))
}

/// The interface in one paragraph, from the table: the inputs and outputs by name, the
/// number of parameters.
fn interface_html(info: &ModelInfo) -> String {
    let (n_in, inputs) = names_of(info, Causality::Input);
    let (n_out, outputs) = names_of(info, Causality::Output);
    let (n_par, _) = names_of(info, Causality::Parameter);
    let (n_calc, _) = names_of(info, Causality::CalculatedParameter);
    format!(
        "<p>Inputs ({n_in}): {inputs}.</p>\n<p>Outputs ({n_out}): {outputs}.</p>\n<p>{n_par} \
         parameters and {n_calc} calculated parameters: the table below.</p>"
    )
}

/// The page: `intro_html` (what the model is, the paper reference), the interface, then
/// every variable with causality, unit, start value and description (all from the table
/// but the intro).
pub fn index_html(info: &ModelInfo, fmi_version: &str, intro_html: &str) -> String {
    let mut rows = String::new();
    for v in info.variables {
        let (ty, unit, start) = match v.kind {
            Kind::Real { unit, start, .. } => {
                ("Real", unit.unwrap_or(""), start.map(|s| format!("{s}")))
            }
            Kind::Integer { start } => ("Integer", "", start.map(|s| s.to_string())),
            Kind::Boolean { start } => ("Boolean", "", start.map(|s| s.to_string())),
            Kind::Enumeration { type_name, start } => (type_name, "", start.map(|s| s.to_string())),
        };
        rows += &format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                <td>{}</td></tr>\n",
            esc(v.name),
            causality(v.causality),
            esc(ty),
            esc(unit),
            start.unwrap_or_default(),
            esc(&v.bounds.text()),
            esc(v.description)
        );
    }
    let mut enums = String::new();
    for e in info.enumerations {
        let items: Vec<String> = e
            .items
            .iter()
            .map(|(n, v, d)| format!("{v} = <code>{}</code> ({})", esc(n), esc(d)))
            .collect();
        enums += &format!(
            "<p>Enumeration <code>{}</code>: {}.</p>\n",
            esc(e.name),
            items.join("; ")
        );
    }
    let ex = info.default_experiment;
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{name}</title>
<style>{STYLE}</style>
</head><body>
<h1>{name} {version}</h1>
<p>{description}</p>
{intro_html}
{interface}
<p>FMI {fmi_version} Co-Simulation{me}{partials}. Default experiment: {t0} s to {t1} s, step {h} s, tolerance {tol}.
Licence: {license}.</p>
<h2>Variables</h2>
{enums}<table>
<tr><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>bounds</th><th>description</th></tr>
{rows}</table>
</body></html>
"#,
        name = esc(info.model_name),
        version = esc(info.version),
        description = esc(info.description),
        interface = interface_html(info),
        me = if info.model_exchange {
            " and Model Exchange"
        } else {
            ""
        },
        partials = match (info.directional_derivatives, fmi_version) {
            (false, _) => "",
            (true, "2.0") => ", with exact directional derivatives",
            (true, _) => ", with exact directional and adjoint derivatives",
        },
        t0 = ex.start_time,
        t1 = ex.stop_time,
        h = ex.step_size,
        tol = ex.tolerance,
        license = esc(info.license),
    )
}

/// One binary of an FMU, for [`platforms_html`].
pub struct Binary<'a> {
    /// Its folders under `binaries/`, comma-separated.
    pub folders: String,
    /// What it runs on.
    pub machine: &'a str,
    /// The oldest system it runs on.
    pub minimum_os: &'a str,
    /// How the project tests it.
    pub tested: &'a str,
}

/// The section listing the FMU's binaries and the systems they need.
pub fn platforms_html(binaries: &[Binary]) -> String {
    let rows: String = binaries
        .iter()
        .map(|b| {
            format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                esc(&b.folders),
                esc(b.machine),
                esc(b.minimum_os),
                esc(b.tested)
            )
        })
        .collect();
    format!(
        "<h2>Platforms</h2>\n<table>\n<tr><th>folder</th><th>for</th><th>minimum OS</th><th>tested</th></tr>\n{rows}</table>"
    )
}
