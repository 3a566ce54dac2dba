//! The platforms the FMUs ship binaries for: the one table that `packaging --dist`
//! builds from, `documentation/index.html` lists and the README's platform table is
//! checked against (the test below).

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

/// One platform of the release.
#[derive(Debug)]
pub struct Platform {
    /// The folder under `binaries/` (FMI 2.0.4, section 2.1).
    pub folder: &'static str,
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
pub const PLATFORMS: [Platform; 3] = [
    Platform {
        folder: "linux64",
        target: "x86_64-unknown-linux-gnu.2.17",
        linker: Linker::Zig,
        prefix: "lib",
        extension: "so",
        machine: "Linux x86_64",
        minimum_os: "glibc 2.17 (manylinux2014: RHEL/CentOS 7, Ubuntu 14.04, Debian 8 and later)",
        tested: "make test-dist: a 10 s closed loop under Debian 11's own loader (glibc 2.31, where the host build does not load); FMPy results bit-identical to the host build; newest symbol version checked",
    },
    Platform {
        folder: "win64",
        target: "x86_64-pc-windows-gnu",
        linker: Linker::MinGw,
        prefix: "",
        extension: "dll",
        machine: "Windows x86_64",
        minimum_os: "Windows 10 / Server 2016 (Rust's standard library imports ProcessPrng)",
        tested: "make test-dist: the conformance tests and a 10 s closed loop under wine (Windows builds of the tests and of tools/closed-loop); imports checked",
    },
    Platform {
        folder: "darwin64",
        target: "universal2-apple-darwin",
        linker: Linker::ZigUniversal,
        prefix: "lib",
        extension: "dylib",
        machine: "macOS, universal (x86_64 + arm64)",
        minimum_os: "macOS 10.12 (x86_64), macOS 11.0 (arm64)",
        tested: "make test-dist: built and checked here, not run (no macOS here): both architectures, exports, imports, minimum OS",
    },
];

/// The platform folder of the machine this runs on (for `make fmus`, the host-only
/// build), if the FMI standard names one for it.
pub fn host_folder() -> Option<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some("linux64"),
        ("windows", "x86_64") => Some("win64"),
        ("macos", _) => Some("darwin64"),
        ("linux", "aarch64") => Some("aarch64-linux"),
        _ => None,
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
            let row = format!(
                "| {} | `binaries/{}` | {} | {} |",
                p.machine, p.folder, p.minimum_os, p.tested
            );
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
                "x86_64-pc-windows-gnu",
                "universal2-apple-darwin"
            ]
        );
    }
}
