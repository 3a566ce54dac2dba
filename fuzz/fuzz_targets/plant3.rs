//! Random FMI 3.0 call sequences against FlexibleSpaceRobot (CS + ME).
#![no_main]
libfuzzer_sys::fuzz_target!(
    |ops: fmu_fuzz::fmi3::Ops| fmu_fuzz::fmi3::run::<fmu_plant::Plant>(ops)
);
