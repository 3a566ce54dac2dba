//! fmi3Get*/fmi3Set* of Float64, Int32, Int64 (Enumerations) and Boolean variables, and
//! of the types no variable has.

use super::*;
use crate::harness::start_of;
use model_description::Causality;

/// `nvr` and `nValues` of a call of `n` value references shaped `shape`.
fn counts(n: usize, shape: Shape) -> (usize, usize) {
    match shape {
        Shape::NValues(k) => (n, k as usize % MAX_LEN),
        _ => (n, n),
    }
}

impl<M: Model> Harness<M> {
    /// A Get of `vrs` shaped `shape` into `nValues` default values (so that ASan sees an
    /// FMU that writes more); the status and the values.
    fn get_values<T: Copy + Default>(
        &self,
        name: &str,
        vrs: &[u32],
        shape: Shape,
        f: impl FnOnce(*const u32, usize, *mut T, usize) -> fmi3Status,
    ) -> (fmi3Status, Vec<T>) {
        let (nvr, n_values) = counts(vrs.len(), shape);
        let mut vals = vec![T::default(); n_values];
        let pv = match shape {
            Shape::NullVrs => ptr::null(),
            _ => vrs.as_ptr(),
        };
        let pd = match shape {
            Shape::NullValues => ptr::null_mut(),
            _ => vals.as_mut_ptr(),
        };
        (self.check(name, f(pv, nvr, pd, n_values)), vals)
    }

    /// A Set of `vals` for `vrs` shaped `shape`: `nValues` values (the given ones, cut or
    /// padded with defaults, so that ASan sees an FMU that reads more).
    fn set_values<T: Copy + Default>(
        &self,
        name: &str,
        vrs: &[u32],
        mut vals: Vec<T>,
        shape: Shape,
        f: impl FnOnce(*const u32, usize, *const T, usize) -> fmi3Status,
    ) {
        let (nvr, n_values) = counts(vrs.len(), shape);
        vals.resize(n_values, T::default());
        let pv = match shape {
            Shape::NullVrs => ptr::null(),
            _ => vrs.as_ptr(),
        };
        let pd = match shape {
            Shape::NullValues => ptr::null(),
            _ => vals.as_ptr(),
        };
        self.check(name, f(pv, nvr, pd, n_values));
    }

    /// fmi3SetFloat64; parameters take values as `self.parameters` says.
    pub(super) unsafe fn set_float64(&mut self, i: u8, vars: &[(Vr, Real)], shape: Shape) {
        let (vrs, vals): (Vec<u32>, Vec<f64>) = vars
            .iter()
            .take(MAX_LEN)
            .map(|&(v, r)| {
                let (vr, var) = self.vr(v, is_float64);
                let start = var.map_or(1.0, |x| start_of(&x.kind));
                let parameter =
                    var.is_some_and(|x| is_float64(&x.kind) && x.causality == Causality::Parameter);
                match parameter {
                    true => (vr, self.parameters.value(r, start)),
                    false => (vr, r.value(start)),
                }
            })
            .unzip();
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        self.set_values("fmi3SetFloat64", &vrs, vals, shape, |v, n, p, nv| unsafe {
            abi::set_float64::<M>(c, v, n, p, nv)
        });
    }

    /// fmi3GetFloat64; a value it reports as OK must be finite.
    pub(super) unsafe fn get_float64(&mut self, i: u8, vrs: &[Vr], shape: Shape) {
        let vrs = self.vrs(vrs, is_float64);
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        let (s, vals) = self.get_values("fmi3GetFloat64", &vrs, shape, |v, n, p, nv| unsafe {
            abi::get_float64::<M>(c, v, n, p, nv)
        });
        if s == OK || s == WARNING {
            for (vr, x) in vrs.iter().zip(&vals) {
                assert!(
                    x.is_finite(),
                    "fmi3GetFloat64 returned status {s} and the non-finite value {x} for vr {vr}"
                );
            }
        }
    }

    pub(super) unsafe fn set_int32(&mut self, i: u8, vars: &[(Vr, Int)], shape: Shape) {
        let (vrs, vals): (Vec<u32>, Vec<i32>) = vars
            .iter()
            .take(MAX_LEN)
            .map(|&(v, x)| (self.vr(v, is_int32).0, x.value() as i32))
            .unzip();
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        self.set_values("fmi3SetInt32", &vrs, vals, shape, |v, n, p, nv| unsafe {
            abi::set_int32::<M>(c, v, n, p, nv)
        });
    }

    pub(super) unsafe fn get_int32(&mut self, i: u8, vrs: &[Vr], shape: Shape) {
        let vrs = self.vrs(vrs, is_int32);
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        self.get_values("fmi3GetInt32", &vrs, shape, |v, n, p, nv| unsafe {
            abi::get_int32::<M>(c, v, n, p, nv)
        });
    }

    /// fmi3SetInt64: the Enumerations.
    pub(super) unsafe fn set_int64(&mut self, i: u8, vars: &[(Vr, Int)], shape: Shape) {
        let (vrs, vals): (Vec<u32>, Vec<i64>) = vars
            .iter()
            .take(MAX_LEN)
            .map(|&(v, x)| (self.vr(v, is_int64).0, x.value()))
            .unzip();
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        self.set_values("fmi3SetInt64", &vrs, vals, shape, |v, n, p, nv| unsafe {
            abi::set_int64::<M>(c, v, n, p, nv)
        });
    }

    pub(super) unsafe fn get_int64(&mut self, i: u8, vrs: &[Vr], shape: Shape) {
        let vrs = self.vrs(vrs, is_int64);
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        self.get_values("fmi3GetInt64", &vrs, shape, |v, n, p, nv| unsafe {
            abi::get_int64::<M>(c, v, n, p, nv)
        });
    }

    /// fmi3SetBoolean of `bool`s (only 0 and 1 bytes: anything else would be UB here).
    pub(super) unsafe fn set_boolean(&mut self, i: u8, vars: &[(Vr, bool)], shape: Shape) {
        let (vrs, vals): (Vec<u32>, Vec<bool>) = vars
            .iter()
            .take(MAX_LEN)
            .map(|&(v, x)| (self.vr(v, is_boolean).0, x))
            .unzip();
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        self.set_values("fmi3SetBoolean", &vrs, vals, shape, |v, n, p, nv| unsafe {
            abi::set_boolean::<M>(c, v, n, p, nv)
        });
    }

    /// fmi3GetBoolean into bytes (read as bytes, never as `bool`): each must be 0 or 1.
    pub(super) unsafe fn get_boolean(&mut self, i: u8, vrs: &[Vr], shape: Shape) {
        let vrs = self.vrs(vrs, is_boolean);
        let c = self.c(i);
        // SAFETY: a live instance or NULL, arrays of the lengths passed (or NULL).
        let (_, vals) = self.get_values(
            "fmi3GetBoolean",
            &vrs,
            shape,
            |v, n, p: *mut u8, nv| unsafe { abi::get_boolean::<M>(c, v, n, p.cast(), nv) },
        );
        assert_bools("fmi3GetBoolean", "values", &vals);
    }

    /// Get/Set function `which` of a type no variable has: Float32, the 8 to 64-bit
    /// integers but Int32 and Int64, String, Binary (n-valued, `which % 28 < 18`), Clock
    /// and its intervals and shifts.
    pub(super) unsafe fn absent(&mut self, i: u8, which: u8, vrs: &[Vr], shape: Shape) {
        let vrs = self.vrs(vrs, any);
        let (nvr, n_values) = counts(vrs.len(), shape);
        // Room for every call's arrays (elements of at most 8 bytes), zeros: NULL strings
        // and binaries of size 0 for the Set functions.
        let n = nvr.max(n_values).max(1);
        let (mut buf, mut buf2) = (vec![0u64; n], vec![0u64; n]);
        let (mut sizes, mut qualifiers) = (vec![0usize; n], vec![0u32; n]);
        let args = AbsentCall {
            c: self.c(i),
            vr: match shape {
                Shape::NullVrs => ptr::null(),
                _ => vrs.as_ptr(),
            },
            nvr,
            nv: n_values,
            buf: match shape {
                Shape::NullValues => ptr::null_mut(),
                _ => buf.as_mut_ptr(),
            },
            buf2: buf2.as_mut_ptr(),
            sizes: sizes.as_mut_ptr(),
            qualifiers: qualifiers.as_mut_ptr(),
        };
        let which = which % 28;
        // SAFETY: arrays of at least the lengths passed (or NULL).
        let (name, s) = unsafe {
            match which < 18 {
                true => args.valued::<M>(which),
                false => args.clock::<M>(which - 18),
            }
        };
        let s = self.check(name, s);
        if nvr > 0 && !matches!(shape, Shape::NullVrs) {
            assert!(
                s != OK && s != WARNING,
                "{name} of {nvr} variables returned {s}"
            );
        }
    }
}

/// The arguments of a call of [`Harness::absent`]: one buffer for the values, cast to
/// each function's type.
#[derive(Clone, Copy)]
struct AbsentCall {
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    nv: usize,
    buf: *mut u64,
    /// A second buffer, for the functions with two arrays.
    buf2: *mut u64,
    sizes: *mut usize,
    qualifiers: *mut u32,
}

impl AbsentCall {
    /// The n-valued functions, `which` < 18.
    unsafe fn valued<M: Model>(&self, which: u8) -> (&'static str, fmi3Status) {
        let AbsentCall { c, vr, nvr, nv, .. } = *self;
        let (m, k) = (self.buf, self.buf.cast_const());
        // SAFETY: the caller's.
        unsafe {
            match which {
                0 => (
                    "fmi3GetFloat32",
                    abi::get_float32::<M>(c, vr, nvr, m.cast(), nv),
                ),
                1 => (
                    "fmi3SetFloat32",
                    abi::set_float32::<M>(c, vr, nvr, k.cast(), nv),
                ),
                2 => ("fmi3GetInt8", abi::get_int8::<M>(c, vr, nvr, m.cast(), nv)),
                3 => ("fmi3SetInt8", abi::set_int8::<M>(c, vr, nvr, k.cast(), nv)),
                4 => (
                    "fmi3GetUInt8",
                    abi::get_uint8::<M>(c, vr, nvr, m.cast(), nv),
                ),
                5 => (
                    "fmi3SetUInt8",
                    abi::set_uint8::<M>(c, vr, nvr, k.cast(), nv),
                ),
                6 => (
                    "fmi3GetInt16",
                    abi::get_int16::<M>(c, vr, nvr, m.cast(), nv),
                ),
                7 => (
                    "fmi3SetInt16",
                    abi::set_int16::<M>(c, vr, nvr, k.cast(), nv),
                ),
                8 => (
                    "fmi3GetUInt16",
                    abi::get_uint16::<M>(c, vr, nvr, m.cast(), nv),
                ),
                9 => (
                    "fmi3SetUInt16",
                    abi::set_uint16::<M>(c, vr, nvr, k.cast(), nv),
                ),
                10 => (
                    "fmi3GetUInt32",
                    abi::get_uint32::<M>(c, vr, nvr, m.cast(), nv),
                ),
                11 => (
                    "fmi3SetUInt32",
                    abi::set_uint32::<M>(c, vr, nvr, k.cast(), nv),
                ),
                12 => (
                    "fmi3GetUInt64",
                    abi::get_uint64::<M>(c, vr, nvr, m.cast(), nv),
                ),
                13 => (
                    "fmi3SetUInt64",
                    abi::set_uint64::<M>(c, vr, nvr, k.cast(), nv),
                ),
                14 => (
                    "fmi3GetString",
                    abi::get_string::<M>(c, vr, nvr, m.cast(), nv),
                ),
                15 => (
                    "fmi3SetString",
                    abi::set_string::<M>(c, vr, nvr, k.cast(), nv),
                ),
                16 => {
                    let s = abi::get_binary::<M>(c, vr, nvr, self.sizes, m.cast(), nv);
                    ("fmi3GetBinary", s)
                }
                _ => {
                    let s = abi::set_binary::<M>(c, vr, nvr, self.sizes, k.cast(), nv);
                    ("fmi3SetBinary", s)
                }
            }
        }
    }

    /// The Clock functions, `which` < 10.
    unsafe fn clock<M: Model>(&self, which: u8) -> (&'static str, fmi3Status) {
        let AbsentCall { c, vr, nvr, .. } = *self;
        let (m, k, m2, q) = (self.buf, self.buf.cast_const(), self.buf2, self.qualifiers);
        // SAFETY: the caller's.
        unsafe {
            match which {
                0 => ("fmi3GetClock", abi::get_clock::<M>(c, vr, nvr, m.cast())),
                1 => ("fmi3SetClock", abi::set_clock::<M>(c, vr, nvr, k.cast())),
                2 => {
                    let s = abi::get_interval_decimal::<M>(c, vr, nvr, m.cast(), q);
                    ("fmi3GetIntervalDecimal", s)
                }
                3 => {
                    let s = abi::get_interval_fraction::<M>(c, vr, nvr, m, m2, q);
                    ("fmi3GetIntervalFraction", s)
                }
                4 => (
                    "fmi3GetShiftDecimal",
                    abi::get_shift_decimal::<M>(c, vr, nvr, m.cast()),
                ),
                5 => {
                    let s = abi::get_shift_fraction::<M>(c, vr, nvr, m, m2);
                    ("fmi3GetShiftFraction", s)
                }
                6 => {
                    let s = abi::set_interval_decimal::<M>(c, vr, nvr, k.cast());
                    ("fmi3SetIntervalDecimal", s)
                }
                7 => {
                    let s = abi::set_interval_fraction::<M>(c, vr, nvr, k, m2.cast_const());
                    ("fmi3SetIntervalFraction", s)
                }
                8 => (
                    "fmi3SetShiftDecimal",
                    abi::set_shift_decimal::<M>(c, vr, nvr, k.cast()),
                ),
                _ => {
                    let s = abi::set_shift_fraction::<M>(c, vr, nvr, k, m2.cast_const());
                    ("fmi3SetShiftFraction", s)
                }
            }
        }
    }
}
