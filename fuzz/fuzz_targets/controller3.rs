//! Random FMI 3.0 call sequences against IfsmController (CS), its parameters from the
//! palette (`fmu_fuzz::Parameters::Palette`; see the target `controller`).
#![no_main]
libfuzzer_sys::fuzz_target!(|ops: fmu_fuzz::fmi3::Ops| fmu_fuzz::fmi3::run_with::<
    fmu_controller::IfsmController,
>(ops, fmu_fuzz::Parameters::Palette));
