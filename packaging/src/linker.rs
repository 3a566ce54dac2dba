//! `packaging` as the linker of the win64 and darwin64 builds: it keeps the export list
//! that rustc writes for a cdylib to the `fmi2*` and `fmi3*` functions, then runs the real
//! linker.
//!
//! rustc lists every `#[no_mangle]` function of the crate graph in that list, including
//! `callback_log` of fmi-sys (which its C logger calls back). On ELF, fmi2-export's
//! version script hides it (fmi2-export/build.rs); GNU ld for PE takes rustc's `.def`
//! file as it is and ld64 refuses `-unexported_symbol` next to an
//! `-exported_symbols_list`, so for those the list itself is filtered.
//!
//! [`crate::compile`] sets the target's linker to this executable and names the real
//! one in [`REAL_LINKER`]; with that variable set, `main` calls [`run`] and nothing else.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The environment variable naming the linker that `packaging` runs after filtering.
pub const REAL_LINKER: &str = "FMI2_PACKAGING_REAL_LINKER";

/// Filter the export list among `args`, then run the real linker with `args` (and, for
/// a Mach-O dylib, an install name of its own file name instead of its build path).
pub fn run(real: OsString, mut args: Vec<OsString>) -> ExitCode {
    let lists = export_lists(&args);
    if let Err(e) = lists.iter().try_for_each(restrict) {
        eprintln!("packaging (as linker): {e}");
        return ExitCode::FAILURE;
    }
    if lists.iter().any(|l| matches!(l, List::Ld64(_))) {
        args.extend(install_name(&args));
    }
    match Command::new(&real).args(&args).status() {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => {
            eprintln!("packaging (as linker): {} {s}", real.to_string_lossy());
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!(
                "packaging (as linker): running {}: {e}",
                real.to_string_lossy()
            );
            ExitCode::FAILURE
        }
    }
}

/// An export list rustc passed: the `.def` file given to GNU ld through gcc (`-Wl,<path>`)
/// or ld64's `-exported_symbols_list <path>`.
#[derive(Debug, PartialEq, Eq)]
enum List {
    Def(PathBuf),
    Ld64(PathBuf),
}

fn export_lists(args: &[OsString]) -> Vec<List> {
    let mut lists = Vec::new();
    for (i, arg) in args.iter().enumerate() {
        let arg = arg.to_string_lossy();
        if let Some(path) = arg.strip_prefix("-Wl,").filter(|p| p.ends_with(".def")) {
            lists.push(List::Def(path.into()));
        } else if let Some(path) = args.get(i + 1).filter(|_| arg == "-exported_symbols_list") {
            lists.push(List::Ld64(path.into()));
        }
    }
    lists
}

/// `-install_name @rpath/<file name of -o>`: ld64 records the output path otherwise.
fn install_name(args: &[OsString]) -> Vec<OsString> {
    let output = args
        .iter()
        .position(|a| a == "-o")
        .and_then(|i| args.get(i + 1))
        .and_then(|o| Path::new(o).file_name());
    match output {
        Some(name) => {
            let mut rpath = OsString::from("@rpath/");
            rpath.push(name);
            vec!["-install_name".into(), rpath]
        }
        None => Vec::new(),
    }
}

/// Keeps the lines of `text` that a list of this kind needs to export the `fmi2*` and
/// `fmi3*` functions: `EXPORTS` and the `fmi2*`/`fmi3*` names of a `.def` file; the
/// `_fmi2*`/`_fmi3*` names of an ld64 list (Mach-O prefixes C names with `_`).
/// rustc quotes the names of a `.def` file.
fn fmi_only(list: &List, text: &str) -> String {
    let fmi = |name: &str| name.starts_with("fmi2") || name.starts_with("fmi3");
    let function = |line: &str| match list {
        List::Def(_) => fmi(line.trim().trim_matches('"')),
        List::Ld64(_) => line.trim().strip_prefix('_').is_some_and(fmi),
    };
    let keep =
        |line: &str| function(line) || matches!(list, List::Def(_)) && line.trim() == "EXPORTS";
    text.lines()
        .filter(|l| keep(l))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn restrict(list: &List) -> Result<(), String> {
    let path: &Path = match list {
        List::Def(p) | List::Ld64(p) => p,
    };
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    let kept = fmi_only(list, &text);
    // An empty list would not export nothing: GNU ld then exports every symbol.
    if !kept.contains("fmi2") {
        return Err(format!(
            "{} names no fmi2* function:\n{text}",
            path.display()
        ));
    }
    std::fs::write(path, kept).map_err(|e| format!("writing {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_both_kinds_of_list() {
        let args: Vec<OsString> = [
            "-Wl,/t/rustcX/list.def",
            "-Wl,--gc-sections",
            "-exported_symbols_list",
            "/t/rustcY/list",
            "-o",
            "out.dylib",
        ]
        .map(OsString::from)
        .into();
        assert_eq!(
            export_lists(&args),
            [
                List::Def("/t/rustcX/list.def".into()),
                List::Ld64("/t/rustcY/list".into())
            ]
        );
    }

    #[test]
    fn keeps_the_fmi_functions_only() {
        let def = List::Def(PathBuf::new());
        assert_eq!(
            fmi_only(
                &def,
                "EXPORTS\n  \"callback_log\"\n  \"fmi2DoStep\"\n  \"fmi2Reset\"\n  \"fmi3DoStep\"\n"
            ),
            "EXPORTS\n  \"fmi2DoStep\"\n  \"fmi2Reset\"\n  \"fmi3DoStep\"\n"
        );
        let ld64 = List::Ld64(PathBuf::new());
        assert_eq!(
            fmi_only(
                &ld64,
                "_callback_log\n_fmi2DoStep\n_fmi3DoStep\n_rust_eh_personality\n"
            ),
            "_fmi2DoStep\n_fmi3DoStep\n"
        );
    }
}
