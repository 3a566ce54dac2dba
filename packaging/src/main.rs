//! `cargo run --release -p packaging`: builds each FMU crate's shared object and writes
//! `dist/<modelIdentifier>.fmu` = `modelDescription.xml` (generated from the crate's
//! variable table) + `binaries/linux64/<modelIdentifier>.so` + `documentation/index.html`,
//! then the closed loop of the two as an SSP 1.0 archive, `dist/FlexibleSpaceRobot_IFSM.ssp`
//! (see [`ssp`]).

mod documentation;
mod ssp;

use model_description::ModelInfo;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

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
                centre of mass stays fixed, an elastic base spring (q_b), two Euler–Bernoulli \
                links with two assumed sine modes each (delta11 … delta22), and two flexible \
                (Spong) joints with motor rotors (qm1, qm2). Outputs are all 20 states, the joint \
                deflections and the total mechanical energy; inputs are the base torque tau0, the \
                motor torques tau_m1, tau_m2 and the disturbance torques d0, d1, d2 (held over \
                each communication step). fmi2DoStep integrates with an error-controlled \
                Dormand–Prince 5(4) method (rtol, atol; fmi2SetupExperiment's tolerance overrides \
                rtol) or the paper's fixed-step RK4 (integrator = RK4, rk4_step). Derivation and \
                checks: docs/MODEL.md of the project.</p>",
        },
        Fmu {
            package: "fmu-controller",
            info: fmu_controller::variables::info(),
            intro_html: "<p>The controller of the paper's Sec. 3–4 and the comparison laws of Sec. \
                5, selected by <code>mode</code>: IFSM (fixed-time sliding mode on a hybrid \
                trajectory shaped by a virtual-force LQR, a fast-subsystem LQR on the base and \
                joint deflections, flexible-joint compensation), IFSM_NV (without the vibration \
                suppressors), ISM and ISM_NV (a conventional sliding mode s = de/dt + lambda e \
                instead). Inputs are the plant's 20 states under the plant's output names; \
                outputs are the plant's inputs tau0, tau_m1, tau_m2 (direct feedthrough) and \
                diagnostics. The controller's model is its own (nominal_* parameters), so model \
                uncertainty is a parameter change. The LQR gains are designed at \
                fmi2ExitInitializationMode from the nominal model at the measured state. Choices \
                the paper leaves open: docs/CONTROLLER.md of the project.</p>",
        },
    ]
}

fn main() {
    if let Err(e) = run() {
        eprintln!("packaging: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("no workspace root")?
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let dist = root.join("dist");
    std::fs::create_dir_all(&dist).map_err(|e| format!("creating {}: {e}", dist.display()))?;
    for fmu in fmus() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .args(["build", "--release", "--quiet", "--lib", "-p", fmu.package])
            .current_dir(&root)
            .status()
            .map_err(|e| format!("running cargo: {e}"))?;
        if !status.success() {
            return Err(format!("cargo build -p {} failed", fmu.package));
        }
        let so = target
            .join("release")
            .join(format!("lib{}.so", fmu.package.replace('-', "_")));
        let path = dist.join(format!("{}.fmu", fmu.info.model_identifier));
        write_fmu(&fmu, &so, &path)?;
        println!("wrote {}", path.display());
    }
    write_system(&dist)?;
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

fn write_fmu(fmu: &Fmu, so: &Path, path: &Path) -> Result<(), String> {
    let xml = model_description::model_description_xml(fmu.info).map_err(|e| e.to_string())?;
    let binary = std::fs::read(so).map_err(|e| format!("reading {}: {e}", so.display()))?;
    let html = documentation::index_html(fmu.info, &format!("{}\n{PAPER}", fmu.intro_html));
    let file =
        std::fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let entries = [
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        (
            format!("binaries/linux64/{}.so", fmu.info.model_identifier),
            binary,
        ),
        ("documentation/index.html".to_string(), html.into_bytes()),
    ];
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
