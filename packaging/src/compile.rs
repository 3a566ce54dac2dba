//! Building the FMU crates' libraries: for this machine (`make fmus`: `cargo build
//! --release`) or for a platform of the release (`make dist`, [`crate::platform`]).
//!
//! The cross builds need what the README lists as the prerequisites of `make dist`
//! (`make dist-tools` installs the project-local ones) and the environment the Makefile's
//! `CROSS_ENV` sets: cargo-zigbuild on `PATH`, zig in `CARGO_ZIGBUILD_ZIG_PATH` (or on
//! `PATH`), and bindgen's `-I` of libclang's own headers for Windows.

use crate::linker::REAL_LINKER;
use crate::platform::{Linker, Platform};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Where a build is run from and writes to.
pub struct Workspace {
    /// The workspace root.
    pub root: PathBuf,
    /// cargo's target directory.
    pub target: PathBuf,
}

impl Workspace {
    fn cargo(&self) -> Command {
        let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
        cmd.current_dir(&self.root);
        cmd
    }

    /// `cargo build --release --lib -p <packages>` for this machine; returns the directory
    /// holding the libraries (named as `std::env::consts` says).
    pub fn build_host(&self, packages: &[&str]) -> Result<PathBuf, String> {
        let mut cmd = self.cargo();
        cmd.args(["build", "--release", "--quiet", "--lib"]);
        run(
            cmd.args(packages.iter().flat_map(|p| ["-p", p])),
            "cargo build",
        )?;
        Ok(self.target.join("release"))
    }

    /// The release build of `packages` for `platform`; returns the directory holding
    /// the libraries (`Platform::prefix` + package + `Platform::extension`).
    pub fn build_for(&self, platform: &Platform, packages: &[&str]) -> Result<PathBuf, String> {
        let mut cmd = self.cargo();
        match platform.linker {
            Linker::Zig | Linker::ZigUniversal => {
                // zig prints its include directories relative to the working directory
                // when they lie below it (.tools/ziglang is below the root); cargo-zigbuild
                // hands them to bindgen, which runs in fmi-sys's directory and then finds
                // no `stddef.h`. From the target directory they stay absolute.
                std::fs::create_dir_all(&self.target)
                    .map_err(|e| format!("creating {}: {e}", self.target.display()))?;
                cmd.current_dir(&self.target)
                    .arg("zigbuild")
                    .arg("--manifest-path")
                    .arg(self.root.join("Cargo.toml"));
            }
            Linker::MinGw => {
                cmd.arg("build");
            }
        }
        cmd.args(["--release", "--quiet", "--lib", "--target", platform.target]);
        cmd.args(packages.iter().flat_map(|p| ["-p", p]));
        let exe = std::env::current_exe().map_err(|e| format!("own path: {e}"))?;
        match platform.linker {
            Linker::Zig => {}
            Linker::MinGw => {
                let bindgen = format!(
                    "BINDGEN_EXTRA_CLANG_ARGS_{}",
                    platform.target.replace('-', "_")
                );
                if std::env::var_os(&bindgen).is_none() {
                    return Err(format!(
                        "{bindgen} is not set: bindgen needs -I<libclang's include directory> \
                         for this target (make dist sets it)"
                    ));
                }
                cmd.env(linker_variable(platform.target), &exe)
                    .env(REAL_LINKER, "x86_64-w64-mingw32-gcc");
            }
            Linker::ZigUniversal => {
                let stubs = self.libsystem_stubs()?;
                for arch in ["aarch64-apple-darwin", "x86_64-apple-darwin"] {
                    let rustflags = format!(
                        "-C linker-flavor=ld64.lld -C link-arg=-L{}",
                        stubs.display()
                    );
                    let upper = arch.replace('-', "_").to_uppercase();
                    cmd.env(linker_variable(arch), &exe)
                        .env(format!("CARGO_TARGET_{upper}_RUSTFLAGS"), rustflags);
                }
                cmd.env(REAL_LINKER, rust_lld()?);
            }
        }
        run(&mut cmd, &format!("the {} build", platform.target))?;
        Ok(self.target.join(platform.target_dir()).join("release"))
    }

    /// A directory with zig's `libSystem.tbd` also as `libc.tbd` and `libm.tbd` (in the
    /// SDK they are links to it), for ld64.lld's `-lSystem -lc -lm`.
    fn libsystem_stubs(&self) -> Result<PathBuf, String> {
        let zig = zig()?;
        let tbd = zig
            .parent()
            .map(|d| d.join("lib/libc/darwin/libSystem.tbd"))
            .filter(|p| p.exists())
            .ok_or_else(|| format!("no lib/libc/darwin/libSystem.tbd next to {}", zig.display()))?;
        let dir = self.target.join("libsystem-stubs");
        std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
        for name in ["libSystem.tbd", "libc.tbd", "libm.tbd"] {
            std::fs::copy(&tbd, dir.join(name)).map_err(|e| format!("copying {name}: {e}"))?;
        }
        Ok(dir)
    }
}

/// `CARGO_TARGET_<TRIPLE>_LINKER`.
fn linker_variable(triple: &str) -> String {
    format!(
        "CARGO_TARGET_{}_LINKER",
        triple.replace('-', "_").to_uppercase()
    )
}

fn run(cmd: &mut Command, what: &str) -> Result<(), String> {
    let status = cmd
        .status()
        .map_err(|e| format!("{what}: running {:?}: {e}", cmd.get_program()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// The output of `rustc <args>`.
fn rustc(args: &[&str]) -> Result<String, String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(&rustc)
        .args(args)
        .output()
        .map_err(|e| format!("running {rustc}: {e}"))?;
    String::from_utf8(out.stdout).map_err(|e| format!("{rustc}: {e}"))
}

/// rustc's own lld (with linker flavor `ld64.lld`, rustc passes it `-flavor darwin`).
fn rust_lld() -> Result<PathBuf, String> {
    let sysroot = rustc(&["--print", "sysroot"])?;
    let version = rustc(&["-vV"])?;
    let host = version
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .ok_or("rustc -vV names no host")?;
    let path = Path::new(sysroot.trim())
        .join("lib/rustlib")
        .join(host)
        .join("bin/rust-lld");
    if path.exists() {
        Ok(path)
    } else {
        Err(format!("{} is missing", path.display()))
    }
}

/// The zig executable cargo-zigbuild uses: `CARGO_ZIGBUILD_ZIG_PATH` or `zig` on `PATH`.
fn zig() -> Result<PathBuf, String> {
    let on_path = || {
        std::env::var_os("PATH").and_then(|paths| {
            std::env::split_paths(&paths)
                .map(|d| d.join("zig"))
                .find(|p| p.exists())
        })
    };
    std::env::var_os("CARGO_ZIGBUILD_ZIG_PATH")
        .map(PathBuf::from)
        .or_else(on_path)
        .and_then(|p| p.canonicalize().ok())
        .ok_or_else(|| "zig not found: `make dist-tools` installs it into .tools/".into())
}
