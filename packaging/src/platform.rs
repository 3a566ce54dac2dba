//! The platforms the FMUs ship binaries for: the one table that `packaging --dist`
//! builds from, `documentation/index.html` lists and the README's platform table is
//! checked against (the test below). A platform's library serves both FMI versions (it
//! exports the `fmi2*` and the `fmi3*` functions); it goes into the FMI 2.0 FMUs under the
//! platform's FMI 2.0 folder, if FMI 2.0 names one, and into the FMI 3.0 FMUs under its
//! platform tuples.

/// How a platform's library is linked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linker {
    /// cargo-zigbuild: zig links against the glibc version named in the target.
    Zig,
    /// The target's default linker (`x86_64-w64-mingw32-gcc`) behind [`crate::linker`],
    /// which keeps rustc's export list to the `fmi2*` functions.
    MinGw,
    /// cargo-zigbuild builds both architectures (zig compiles the C parts and supplies
    /// macOS's libSystem stubs, so no SDK is needed) and joins them into one fat
    /// Mach-O; LLVM's ld64.lld (rustc's `rust-lld`) links each architecture, behind
    /// [`crate::linker`]: zig's own Mach-O linker ignores `-exported_symbols_list`.
    ZigUniversal,
}

/// One FMI 3.0 platform tuple of a platform and the cargo target its library is built
/// for (the universal macOS build has one per architecture).
#[derive(Debug)]
pub struct Tuple {
    /// The folder under `binaries/` (FMI 3.0.2, section 2.5.1.1), e.g. `aarch64-linux`.
    pub tuple: &'static str,
    /// The directory of the cargo target under the target dir, e.g. `x86_64-apple-darwin`.
    pub target_dir: &'static str,
}

/// One platform of the release.
#[derive(Debug)]
pub struct Platform {
    /// The folder under `binaries/` of the FMI 2.0 FMUs (FMI 2.0.4, section 2.1); `None`
    /// where FMI 2.0 names none (64-bit ARM Linux: FMPy, for one, looks in `linux64` on
    /// every 64-bit Linux).
    pub folder: Option<&'static str>,
    /// Its folders in the FMI 3.0 FMUs.
    pub tuples: &'static [Tuple],
    /// The cargo target (cargo-zigbuild's spelling where zig builds it).
    pub target: &'static str,
    /// How it is linked.
    pub linker: Linker,
    /// `lib` or nothing: cargo names a library `<prefix><crate>.<extension>`.
    pub prefix: &'static str,
    /// `so`, `dll` or `dylib`.
    pub extension: &'static str,
    /// What the binary is, for the documentation.
    pub machine: &'static str,
    /// The oldest system it runs on.
    pub minimum_os: &'static str,
    /// How the project tests it.
    pub tested: &'static str,
}

impl Platform {
    /// The directory cargo writes this platform's release build to, under the target dir.
    pub fn target_dir(&self) -> &'static str {
        // cargo-zigbuild's glibc suffix is not part of cargo's directory name.
        self.target
            .split_once(".2.")
            .map_or(self.target, |(t, _)| t)
    }
}

/// The release's platforms (`make dist`).
pub const PLATFORMS: [Platform; 4] = [
    Platform {
        folder: Some("linux64"),
        tuples: &[Tuple {
            tuple: "x86_64-linux",
            target_dir: "x86_64-unknown-linux-gnu",
        }],
        target: "x86_64-unknown-linux-gnu.2.17",
        linker: Linker::Zig,
        prefix: "lib",
        extension: "so",
        machine: "Linux x86_64",
        minimum_os: "glibc 2.17 (manylinux2014: RHEL/CentOS 7, Ubuntu 14.04, Debian 8 and later)",
        tested: "make test-dist: a 10 s closed loop under Debian 11's own loader (glibc 2.31, where the host build does not load); FMPy results bit-identical to the host build; newest symbol version checked",
    },
    Platform {
        folder: None,
        tuples: &[Tuple {
            tuple: "aarch64-linux",
            target_dir: "aarch64-unknown-linux-gnu",
        }],
        target: "aarch64-unknown-linux-gnu.2.17",
        linker: Linker::Zig,
        prefix: "lib",
        extension: "so",
        machine: "Linux aarch64 (64-bit ARM)",
        minimum_os: "glibc 2.17",
        tested: "make test-dist: a 10 s closed loop of tools/closed-loop built for aarch64, under qemu-aarch64 with Debian's arm64 glibc, compared with x86_64; newest symbol version checked",
    },
    Platform {
        folder: Some("win64"),
        tuples: &[Tuple {
            tuple: "x86_64-windows",
            target_dir: "x86_64-pc-windows-gnu",
        }],
        target: "x86_64-pc-windows-gnu",
        linker: Linker::MinGw,
        prefix: "",
        extension: "dll",
        machine: "Windows x86_64",
        minimum_os: "Windows 10 / Server 2016 (Rust's standard library imports ProcessPrng)",
        tested: "make test-dist: the conformance tests and a 10 s closed loop under wine (Windows builds of the tests and of tools/closed-loop); imports checked",
    },
    Platform {
        folder: Some("darwin64"),
        tuples: &[
            Tuple {
                tuple: "x86_64-darwin",
                target_dir: "x86_64-apple-darwin",
            },
            Tuple {
                tuple: "aarch64-darwin",
                target_dir: "aarch64-apple-darwin",
            },
        ],
        target: "universal2-apple-darwin",
        linker: Linker::ZigUniversal,
        prefix: "lib",
        extension: "dylib",
        machine: "macOS, universal (x86_64 + arm64)",
        minimum_os: "macOS 10.12 (x86_64), macOS 11.0 (arm64)",
        tested: "make test-dist: built and checked here, not run (no macOS here): both architectures, exports, imports, minimum OS",
    },
];

/// The FMI 2.0 platform folder of the machine this runs on (for `make fmus`, the
/// host-only build), if FMI 2.0 names one for it.
pub fn host_folder() -> Option<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some("linux64"),
        ("windows", "x86_64") => Some("win64"),
        ("macos", _) => Some("darwin64"),
        _ => None,
    }
}

/// The FMI 3.0 platform tuple of the machine this runs on, if it is one of the release's.
pub fn host_tuple() -> Option<&'static str> {
    let arch = std::env::consts::ARCH;
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        os => os,
    };
    PLATFORMS
        .iter()
        .flat_map(|p| p.tuples)
        .map(|t| t.tuple)
        .find(|&t| t == format!("{arch}-{os}"))
}

#[cfg(test)]
impl Platform {
    /// The README's row for the platform: what it is, its FMI 2.0 folder and FMI 3.0
    /// tuples, its minimum OS and how it is tested.
    pub fn readme_row(&self) -> String {
        let fmi2 = self
            .folder
            .map_or("—".to_owned(), |f| format!("`binaries/{f}`"));
        let fmi3: Vec<String> = self
            .tuples
            .iter()
            .map(|t| format!("`binaries/{}`", t.tuple))
            .collect();
        format!(
            "| {} | {fmi2} | {} | {} | {} |",
            self.machine,
            fmi3.join(", "),
            self.minimum_os,
            self.tested
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The README's platform table has one row per platform, with the folder, the
    /// minimum OS and how it is tested exactly as here.
    #[test]
    fn readme_table_matches() {
        let readme = include_str!("../../README.md");
        for p in &PLATFORMS {
            let row = p.readme_row();
            assert!(readme.contains(&row), "README.md lacks the row\n{row}");
        }
    }

    #[test]
    fn target_directories() {
        let dirs = PLATFORMS.map(|p| p.target_dir());
        assert_eq!(
            dirs,
            [
                "x86_64-unknown-linux-gnu",
                "aarch64-unknown-linux-gnu",
                "x86_64-pc-windows-gnu",
                "universal2-apple-darwin"
            ]
        );
    }

    /// The five FMI 3.0 tuples, and a host tuple on the build machine.
    #[test]
    fn fmi3_tuples() {
        let tuples: Vec<&str> = PLATFORMS
            .iter()
            .flat_map(|p| p.tuples)
            .map(|t| t.tuple)
            .collect();
        assert_eq!(
            tuples,
            [
                "x86_64-linux",
                "aarch64-linux",
                "x86_64-windows",
                "x86_64-darwin",
                "aarch64-darwin"
            ]
        );
        if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            assert_eq!(host_tuple(), Some("x86_64-linux"));
        }
    }
}
