//! `cargo run --release -p packaging [-- --dist]`: builds each FMU crate's library and
//! writes `dist/<modelIdentifier>.fmu` (FMI 2.0) and `dist/fmi3/<modelIdentifier>.fmu`
//! (FMI 3.0) = `modelDescription.xml` (generated from the crate's variable table, in that
//! version) + `binaries/<platform>/<modelIdentifier>.<so|dll|dylib>` (the same libraries,
//! under each version's platform names) + `documentation/index.html`, then the closed
//! loop of the FMI 2.0 pair as an SSP 1.0 archive, `dist/FlexibleSpaceRobot_IFSM.ssp`
//! (see [`ssp`]).
//!
//! Without `--dist` (`make fmus`) it builds for this machine only; with it (`make dist`,
//! the release) for every platform of [`platform::PLATFORMS`] (see [`compile`]).
#![forbid(unsafe_code)]

mod compile;
mod documentation;
mod linker;
mod platform;
mod ssp;

use documentation::Binary;
use model_description::ModelInfo;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// One FMU to package.
struct Fmu {
    /// The Cargo package that builds the cdylib.
    package: &'static str,
    info: &'static ModelInfo,
    /// The opening of documentation/index.html.
    intro_html: &'static str,
}

const PAPER: &str = "<p>Reference: X. Fu, H. Ai, L. Chen, <em>Integrated Fixed Time Sliding Mode \
    Control for Motion and Vibration of Space Robot with Fully Flexible Base–Link–Joint</em>, \
    Applied Sciences 11 (2021) 11685, <a \
    href=\"https://doi.org/10.3390/app112411685\">doi:10.3390/app112411685</a>.</p>";

fn fmus() -> Vec<Fmu> {
    vec![
        Fmu {
            package: "fmu-plant",
            info: fmu_plant::variables::info(),
            intro_html: "<p>The plant of the paper's Sec. 2: a planar floating base whose system \
                centre of mass stays fixed, an elastic base spring, two Euler–Bernoulli links with \
                two assumed sine modes each, and two flexible (Spong) joints with motor rotors. \
                Its outputs are its states and derived quantities, its inputs the torques and \
                disturbances (held over each communication step). fmi2DoStep integrates with an \
                error-controlled Dormand–Prince 5(4) method (fmi2SetupExperiment's tolerance \
                overrides the relative one) or the paper's fixed-step RK4 (parameter \
                <code>integrator</code>). Derivation and checks: docs/MODEL.md of the \
                project.</p>",
        },
        Fmu {
            package: "fmu-controller",
            info: fmu_controller::variables::info(),
            intro_html: "<p>The controller of the paper's Sec. 3–4 and the comparison laws of Sec. \
                5, selected by <code>mode</code>: IFSM (fixed-time sliding mode on a hybrid \
                trajectory shaped by a virtual-force LQR, a fast-subsystem LQR on the base and \
                joint deflections, flexible-joint compensation), IFSM_NV (without the vibration \
                suppressors), ISM and ISM_NV (a conventional sliding mode s = de/dt + lambda e \
                instead). Its inputs are the plant's states under the plant's output names, its \
                outputs the plant's torque inputs (direct feedthrough) and diagnostics. The \
                controller's model is its own (the nominal_* parameters), so model uncertainty \
                is a parameter change. The LQR gains are designed at fmi2ExitInitializationMode \
                from the nominal model at the design configuration (parameters \
                <code>design_q0</code> … <code>design_q2</code>), not at the measured state. \
                Choices the paper leaves open: docs/CONTROLLER.md of the project.</p>",
        },
    ]
}

fn main() -> ExitCode {
    if let Some(real) = std::env::var_os(linker::REAL_LINKER) {
        return linker::run(real, std::env::args_os().skip(1).collect());
    }
    let dist = match std::env::args().nth(1).as_deref() {
        None => false,
        Some("--dist") => true,
        Some(other) => {
            eprintln!("packaging: unknown argument {other}; usage: packaging [--dist]");
            return ExitCode::from(2);
        }
    };
    match run(dist) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("packaging: {e}");
            ExitCode::FAILURE
        }
    }
}

/// An FMI version the FMUs are written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Version {
    /// `dist/<id>.fmu`.
    Fmi2,
    /// `dist/fmi3/<id>.fmu`.
    Fmi3,
}

/// The libraries of one platform, where each FMI version puts them, and how the
/// documentation describes them.
struct Binaries {
    machine: &'static str,
    minimum_os: &'static str,
    tested: &'static str,
    /// The FMI 2.0 folder, and the directory cargo wrote its libraries to.
    fmi2: Option<(&'static str, PathBuf)>,
    /// The FMI 3.0 tuples, and the directory of each one's libraries.
    fmi3: Vec<(&'static str, PathBuf)>,
    /// `lib` or nothing, as cargo names the target's libraries.
    prefix: &'static str,
    /// `so`, `dll` or `dylib`.
    extension: &'static str,
}

impl Binaries {
    fn release(p: &'static platform::Platform, target: &Path, dir: PathBuf) -> Self {
        Self {
            machine: p.machine,
            minimum_os: p.minimum_os,
            tested: p.tested,
            fmi2: p.folder.map(|f| (f, dir)),
            fmi3: (p.tuples.iter())
                .map(|t| (t.tuple, target.join(t.target_dir).join("release")))
                .collect(),
            prefix: p.prefix,
            extension: p.extension,
        }
    }

    fn host(dir: PathBuf) -> Result<Self, String> {
        let (folder, tuple) = match (platform::host_folder(), platform::host_tuple()) {
            (None, None) => {
                return Err(format!(
                    "the FMI standard names no platform folder for {} {}",
                    std::env::consts::OS,
                    std::env::consts::ARCH
                ));
            }
            found => found,
        };
        Ok(Self {
            machine: "the build machine (host build, make fmus)",
            minimum_os: "the build machine's system (make dist builds the portable release)",
            tested: "make test",
            fmi2: folder.map(|f| (f, dir.clone())),
            fmi3: tuple.map(|t| (t, dir)).into_iter().collect(),
            prefix: std::env::consts::DLL_PREFIX,
            extension: std::env::consts::DLL_EXTENSION,
        })
    }

    /// The folders of `version` and the directory of each one's libraries.
    fn folders(&self, version: Version) -> Vec<(&'static str, &Path)> {
        match version {
            Version::Fmi2 => (self.fmi2.iter()).map(|(f, d)| (*f, d.as_path())).collect(),
            Version::Fmi3 => (self.fmi3.iter()).map(|(f, d)| (*f, d.as_path())).collect(),
        }
    }

    /// The library of cargo package `package` (`fmu-plant` → `libfmu_plant.so`) in `dir`.
    fn library(&self, dir: &Path, package: &str) -> PathBuf {
        dir.join(format!(
            "{}{}.{}",
            self.prefix,
            package.replace('-', "_"),
            self.extension
        ))
    }
}

fn run(dist: bool) -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("no workspace root")?
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let ws = compile::Workspace {
        root: root.clone(),
        target,
    };
    let dist_dir = root.join("dist");
    std::fs::create_dir_all(&dist_dir)
        .map_err(|e| format!("creating {}: {e}", dist_dir.display()))?;
    let fmus = fmus();
    let packages: Vec<&str> = fmus.iter().map(|f| f.package).collect();
    let builds = if dist {
        platform::PLATFORMS
            .iter()
            .map(|p| Ok((p, ws.build_for(p, &packages)?)))
            .collect::<Result<Vec<_>, String>>()?
            .into_iter()
            .map(|(p, dir)| Binaries::release(p, &ws.target, dir))
            .collect()
    } else {
        vec![Binaries::host(ws.build_host(&packages)?)?]
    };
    let fmi3_dir = dist_dir.join("fmi3");
    std::fs::create_dir_all(&fmi3_dir)
        .map_err(|e| format!("creating {}: {e}", fmi3_dir.display()))?;
    for fmu in &fmus {
        for (version, dir) in [(Version::Fmi2, &dist_dir), (Version::Fmi3, &fmi3_dir)] {
            let path = dir.join(format!("{}.fmu", fmu.info.model_identifier));
            write_fmu(fmu, &builds, version, &path)?;
            println!("wrote {}", path.display());
        }
    }
    write_system(&dist_dir)?;
    Ok(())
}

/// The system of the paper's Sec. 5 (plant + IFSM controller, wired by name, every
/// parameter at its default).
const SYSTEM: ssp::SystemInfo<'static> = ssp::SystemInfo {
    name: "FlexibleSpaceRobot_IFSM",
    description: "The fully flexible space robot (FlexibleSpaceRobot.fmu) in closed loop with the \
        IFSM controller (IfsmController.fmu), every output wired to the input of the same name; \
        parameter set paper = the scenario of Fu, Ai & Chen (Appl. Sci. 2021, 11, 11685, Sec. 5): \
        0-10 s, communication step 1 ms, controller mode IFSM",
    parameter_set: "paper",
    parameter_source: "resources/paper.ssv",
    license: "MIT OR Apache-2.0",
};

/// `dist/FlexibleSpaceRobot_IFSM.ssp` from the FMUs just written to `dist/`.
fn write_system(dist: &Path) -> Result<(), String> {
    let components = [
        ssp::Component {
            name: "plant",
            info: fmu_plant::variables::info(),
        },
        ssp::Component {
            name: "controller",
            info: fmu_controller::variables::info(),
        },
    ];
    let fmus = components
        .iter()
        .map(|c| {
            let path = dist.join(format!("{}.fmu", c.info.model_identifier));
            std::fs::read(&path).map_err(|e| format!("reading {}: {e}", path.display()))
        })
        .collect::<Result<Vec<_>, String>>()?;
    let path = dist.join(format!("{}.ssp", SYSTEM.name));
    ssp::write_ssp(&path, &SYSTEM, &components, &fmus)?;
    println!("wrote {}", path.display());
    Ok(())
}

fn write_fmu(fmu: &Fmu, builds: &[Binaries], version: Version, path: &Path) -> Result<(), String> {
    let id = fmu.info.model_identifier;
    let (xml, fmi) = match version {
        Version::Fmi2 => (model_description::model_description_xml(fmu.info), "2.0"),
        Version::Fmi3 => (model_description::model_description3_xml(fmu.info), "3.0"),
    };
    let xml = xml.map_err(|e| e.to_string())?;
    let binaries: Vec<Binary> = builds
        .iter()
        .filter_map(|b| {
            let folders: Vec<String> = (b.folders(version).iter())
                .map(|(f, _)| format!("binaries/{f}"))
                .collect();
            (!folders.is_empty()).then(|| Binary {
                folders: folders.join(", "),
                machine: b.machine,
                minimum_os: b.minimum_os,
                tested: b.tested,
            })
        })
        .collect();
    let intro = format!(
        "{}\n{PAPER}\n{}",
        fmu.intro_html,
        documentation::platforms_html(&binaries)
    );
    let html = documentation::index_html(fmu.info, fmi, &intro);
    let mut entries = vec![("modelDescription.xml".to_string(), xml.into_bytes())];
    for b in builds {
        for (folder, dir) in b.folders(version) {
            let lib = b.library(dir, fmu.package);
            let data =
                std::fs::read(&lib).map_err(|e| format!("reading {}: {e}", lib.display()))?;
            entries.push((format!("binaries/{folder}/{id}.{}", b.extension), data));
        }
    }
    entries.push(("documentation/index.html".to_string(), html.into_bytes()));
    let file =
        std::fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        zip.write_all(&data)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-written intros name variables only as `<code>` and only ones the table has;
    /// the interface itself is generated (`documentation::index_html`).
    #[test]
    fn the_intros_name_only_variables_of_the_table() {
        for fmu in fmus() {
            let mut rest = fmu.intro_html;
            while let Some(i) = rest.find("<code>") {
                let (name, after) = rest[i + 6..].split_once("</code>").unwrap();
                assert!(
                    fmu.info.variables.iter().any(|v| v.name == name),
                    "{}: the intro names `{name}`, which is not a variable",
                    fmu.package
                );
                rest = after;
            }
            let html = documentation::index_html(fmu.info, "2.0", fmu.intro_html);
            assert!(html.contains("<p>Inputs ("), "{}", fmu.package);
            assert_eq!(
                html.contains("with exact directional derivatives"),
                fmu.info.directional_derivatives,
                "{}: the capability is stated as the table declares it",
                fmu.package
            );
            assert!(
                !html.contains("nominal model at the measured state"),
                "{}",
                fmu.package
            );
        }
    }
}
