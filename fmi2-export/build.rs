//! Tells FMU crates (through `links = "fmi2_export"` metadata, as the environment variable
//! `DEP_FMI2_EXPORT_CDYLIB_LINK_ARG` of their build scripts) the linker argument that
//! makes their shared object export only the `fmi2*` functions; applies it to this
//! crate's own linked targets (the example FMU; for the test executables it changes
//! nothing, they export no symbols anyway). `rustc-link-arg-examples` would not do:
//! cargo applies it to executable examples only. For PE and Mach-O, see `link_arg`.

use std::env;
use std::path::Path;

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed=fmi2-exports.map");
    println!("cargo::rerun-if-env-changed=CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER");
    let script = Path::new(&env::var("CARGO_MANIFEST_DIR").unwrap()).join("fmi2-exports.map");
    let arg = link_arg(&script);
    if !arg.is_empty() {
        println!("cargo::rustc-link-arg={arg}");
    }
    println!("cargo::metadata=cdylib_link_arg={arg}");
}

/// The argument for the target's linker, or `""` where there is none (PE, Mach-O).
fn link_arg(script: &Path) -> String {
    let target = env::var("TARGET").unwrap_or_default();
    let elf = env::var("CARGO_CFG_TARGET_OBJECT_FORMAT").map_or_else(
        |_| !target.contains("apple") && !target.contains("windows"),
        |format| format == "elf",
    );
    if !elf {
        // PE and Mach-O have no such argument: `make dist` links them through packaging,
        // which filters rustc's own export list (packaging/src/linker.rs); a plain
        // `cargo build --target` of them also exports fmi-sys's `callback_log`.
        return String::new();
    }
    // LLVM's lld merges our version script with rustc's: rust-lld (rustc's default linker
    // on x86_64-unknown-linux-gnu) and zig's (cargo-zigbuild, `make dist`). GNU ld refuses
    // a second script ("anonymous version tag cannot be combined"). With another linker,
    // fall back to hiding the symbols of static libraries and rlibs, which works except
    // under LTO.
    let flags = env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    let other_linker = flags.split('\x1f').any(|f| {
        (f.contains("fuse-ld=") && !f.contains("fuse-ld=lld"))
            || f.contains("linker-features=-lld")
            || f.contains("link-self-contained=-linker")
    });
    // cargo-zigbuild names its zig wrapper as the target's linker (the aarch64-linux build).
    let linker_var = format!(
        "CARGO_TARGET_{}_LINKER",
        target.replace('-', "_").to_uppercase()
    );
    let zig = env::var(linker_var).is_ok_and(|l| l.contains("zig"));
    if (target == "x86_64-unknown-linux-gnu" || zig) && !other_linker {
        format!("-Wl,--version-script={}", script.display())
    } else {
        println!(
            "cargo::warning=fmi2-export: linker is not rust-lld; using -Wl,--exclude-libs=ALL \
                (callback_log of fmi-sys may still be exported under LTO)"
        );
        "-Wl,--exclude-libs=ALL".to_owned()
    }
}
