//! Compiles the importer's C logger: FMI 2.0's logger callback is variadic, which Rust
//! cannot define; the C function formats the message and hands it to Rust.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed=src/logger.c");
    cc::Build::new()
        .file("src/logger.c")
        .compile("fmi_import_logger");
}
