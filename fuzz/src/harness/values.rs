//! fmi2Set*/fmi2Get* of Real, Integer, Boolean and String variables.

use super::*;

impl<M: Model> Harness<M> {
    /// Value references of the base type `want` (mostly), at most `MAX_LEN`.
    pub(super) fn vrs(&self, vrs: &[Vr], want: fn(&Kind) -> bool) -> Vec<u32> {
        vrs.iter()
            .take(MAX_LEN)
            .map(|&v| self.vr(v, want).0)
            .collect()
    }

    pub(super) unsafe fn set_real(&mut self, i: u8, vars: &[(Vr, Real)]) {
        let (vrs, vals): (Vec<u32>, Vec<f64>) =
            vars.iter()
                .take(MAX_LEN)
                .map(|&(v, r)| {
                    let (vr, start) = self.vr(v, is_real);
                    let parameter = self.info.variables.iter().any(|x| {
                        x.vr == vr && is_real(&x.kind) && x.causality == Causality::Parameter
                    });
                    let value = if parameter {
                        self.parameters.value(r, start)
                    } else {
                        r.value(start)
                    };
                    (vr, value)
                })
                .unzip();
        // SAFETY: arrays of `vrs.len()` elements.
        let s = unsafe { abi::set_real::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_ptr()) };
        self.check("fmi2SetReal", s);
    }

    /// fmi2GetReal; a value it reports as OK must be finite.
    pub(super) unsafe fn get_real(&mut self, i: u8, vrs: &[Vr], null_values: bool) {
        let vrs = self.vrs(vrs, is_real);
        let mut vals = vec![0.0f64; vrs.len()];
        let p = if null_values {
            ptr::null_mut()
        } else {
            vals.as_mut_ptr()
        };
        // SAFETY: arrays of `vrs.len()` elements (or a NULL output array).
        let s = unsafe { abi::get_real::<M>(self.c(i), vrs.as_ptr(), vrs.len(), p) };
        let s = self.check("fmi2GetReal", s);
        if s == OK || s == WARNING {
            for (vr, v) in vrs.iter().zip(&vals) {
                assert!(
                    v.is_finite(),
                    "fmi2GetReal returned status {s} and the non-finite value {v} for vr {vr}"
                );
            }
        }
    }

    pub(super) unsafe fn set_integer(&mut self, i: u8, vars: &[(Vr, i32)]) {
        let (vrs, vals): (Vec<u32>, Vec<i32>) = vars
            .iter()
            .take(MAX_LEN)
            .map(|&(v, x)| (self.vr(v, is_integer).0, x % 8))
            .unzip();
        // SAFETY: arrays of `vrs.len()` elements.
        let s = unsafe { abi::set_integer::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_ptr()) };
        self.check("fmi2SetInteger", s);
    }

    pub(super) unsafe fn get_integer(&mut self, i: u8, vrs: &[Vr]) {
        let vrs = self.vrs(vrs, is_integer);
        let mut vals = vec![0i32; vrs.len()];
        // SAFETY: arrays of `vrs.len()` elements.
        let s =
            unsafe { abi::get_integer::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_mut_ptr()) };
        self.check("fmi2GetInteger", s);
    }

    pub(super) unsafe fn set_boolean(&mut self, i: u8, vars: &[(Vr, i32)]) {
        let (vrs, vals): (Vec<u32>, Vec<i32>) = vars
            .iter()
            .take(MAX_LEN)
            .map(|&(v, x)| (self.vr(v, is_boolean).0, x))
            .unzip();
        // SAFETY: arrays of `vrs.len()` elements.
        let s = unsafe { abi::set_boolean::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_ptr()) };
        self.check("fmi2SetBoolean", s);
    }

    pub(super) unsafe fn get_boolean(&mut self, i: u8, vrs: &[Vr]) {
        let vrs = self.vrs(vrs, is_boolean);
        let mut vals = vec![0i32; vrs.len()];
        // SAFETY: arrays of `vrs.len()` elements.
        let s =
            unsafe { abi::get_boolean::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_mut_ptr()) };
        self.check("fmi2GetBoolean", s);
    }

    pub(super) unsafe fn set_string(&mut self, i: u8, vars: &[(Vr, Str)]) {
        let vars = &vars[..vars.len().min(MAX_LEN)];
        let vrs: Vec<u32> = vars.iter().map(|(v, _)| self.vr(*v, is_string).0).collect();
        let owned: Vec<Option<CString>> = vars.iter().map(|(_, s)| s.make("text")).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(ptr_of).collect();
        // SAFETY: arrays of `vrs.len()` elements, strings NUL-terminated or NULL.
        let s = unsafe { abi::set_string::<M>(self.c(i), vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check("fmi2SetString", s);
    }

    /// fmi2GetString; every string it reports as OK must be readable.
    pub(super) unsafe fn get_string(&mut self, i: u8, vrs: &[Vr]) {
        let vrs = self.vrs(vrs, is_string);
        let mut vals = vec![ptr::null::<c_char>(); vrs.len()];
        // SAFETY: arrays of `vrs.len()` elements.
        let s =
            unsafe { abi::get_string::<M>(self.c(i), vrs.as_ptr(), vrs.len(), vals.as_mut_ptr()) };
        let s = self.check("fmi2GetString", s);
        if s == OK || s == WARNING {
            for &p in &vals {
                assert!(!p.is_null(), "fmi2GetString returned OK and a NULL string");
                // SAFETY: the FMU returned a NUL-terminated string (the invariant checked).
                std::hint::black_box(unsafe { CStr::from_ptr(p) }.to_bytes().len());
            }
        }
    }
}
