//! Random FMI 2.0 call sequences against IfsmController (CS).
#![no_main]
libfuzzer_sys::fuzz_target!(
    |ops: fmu_fuzz::Ops| fmu_fuzz::run::<fmu_controller::IfsmController>(ops)
);
