//! Random FMI 2.0 call sequences against IfsmController (CS). Its parameters take values
//! from a palette (`fmu_fuzz::Parameters::Palette`): the controller designs its LQR gains
//! once per parameter set and caches the design (4,096 of them in a fuzzing build), and
//! random parameter values would make almost every input a new pair of Riccati equations
//! under ASan.
#![no_main]
libfuzzer_sys::fuzz_target!(|ops: fmu_fuzz::Ops| fmu_fuzz::run_with::<
    fmu_controller::IfsmController,
>(ops, fmu_fuzz::Parameters::Palette));
