//! Code written by the generators in `tools/codegen/` (see its README); each file names the
//! command that wrote it, and `tests/test_codegen.py` checks that it is up to date.

#[rustfmt::skip]
#[expect(clippy::too_many_lines, reason = "generated straight-line code: D and h term by term")]
pub mod lagrangian;
#[rustfmt::skip]
#[expect(clippy::too_many_lines, reason = "generated straight-line code: dD and dh term by term")]
pub mod lagrangian_tangent;
#[rustfmt::skip]
pub mod mass_solve;
