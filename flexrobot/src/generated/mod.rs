//! Code written by the generators in `tools/codegen/` (see its README); each file names the
//! command that wrote it, and `tests/test_codegen.py` checks that it is up to date.

#[rustfmt::skip]
pub mod lagrangian;
#[rustfmt::skip]
pub mod mass_solve;
