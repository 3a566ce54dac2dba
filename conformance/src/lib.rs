//! The conformance test kit of the FMUs built with `fmi2-export`, for their crates'
//! tests (and the exporter's own): [`fmi2`] drives a built shared object through its
//! `fmi2*` functions, [`fmi3`] through its `fmi3*` functions. Each transcribes the
//! standard's table of allowed calls independently of the exporter's, so a mistake in
//! one is found by the other.
//!
//! An FMU crate's `fmu-plant/tests/conformance.rs` declares what the checks need to know about it
//! (a [`fmi2::Spec`]) and invokes [`conformance_tests!`] (FMI 2.0) and
//! [`conformance3_tests!`] (FMI 3.0).

#![allow(missing_docs, clippy::missing_safety_doc)] // a test kit: the items are its checks

pub mod fmi2;
pub mod fmi3;
