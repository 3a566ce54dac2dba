//! Co-Simulation: doStep and the get*Status family (cancelStep is `Harness::simple`).

use super::*;

impl<M: Model> Harness<M> {
    /// 1 to 4 steps of `h` in a row, at the instance's time or at `t`.
    pub(super) unsafe fn do_step(&mut self, a: StepArgs) {
        let c = self.c(a.i);
        for _ in 0..=(a.steps % 4) {
            let now = self.insts.time(a.i);
            let t = if a.at_current { now } else { a.t.value(now) };
            let h = a.h.value();
            // SAFETY: a live instance or NULL.
            let s = self.check("fmi2DoStep", unsafe { abi::do_step::<M>(c, t, h, 1) });
            if s != OK && s != WARNING {
                break;
            }
            self.set_time_of(a.i, t + h);
        }
    }

    /// One of fmi2Get{,Real,Integer,Boolean,String}Status (`which`), of status kind
    /// `kind` (0..5, one beyond the last), into a variable or NULL.
    pub(super) unsafe fn status(&mut self, i: u8, which: u8, kind: u32, null: bool) {
        let c = self.c(i);
        let kind = kind % 6;
        // SAFETY (all calls): a live instance or NULL, a valid output pointer or NULL.
        match which % 5 {
            0 => {
                let mut v = 0;
                let p = if null { ptr::null_mut() } else { &mut v };
                let s = unsafe { abi::get_status::<M>(c, kind, p) };
                self.check("fmi2GetStatus", s);
            }
            1 => {
                let mut v = 0.0;
                let p = if null { ptr::null_mut() } else { &mut v };
                let s = unsafe { abi::get_real_status::<M>(c, kind, p) };
                let s = self.check("fmi2GetRealStatus", s);
                if (s == OK || s == WARNING) && !null {
                    assert!(v.is_finite(), "fmi2GetRealStatus returned {v}");
                    self.set_time_of(i, v);
                }
            }
            2 => {
                let mut v = 0;
                let p = if null { ptr::null_mut() } else { &mut v };
                let s = unsafe { abi::get_integer_status::<M>(c, kind, p) };
                self.check("fmi2GetIntegerStatus", s);
            }
            3 => {
                let mut v = 0;
                let p = if null { ptr::null_mut() } else { &mut v };
                let s = unsafe { abi::get_boolean_status::<M>(c, kind, p) };
                self.check("fmi2GetBooleanStatus", s);
            }
            _ => {
                let mut v: fmi2String = ptr::null();
                let p = if null { ptr::null_mut() } else { &mut v };
                let s = unsafe { abi::get_string_status::<M>(c, kind, p) };
                let s = self.check("fmi2GetStringStatus", s);
                if (s == OK || s == WARNING) && !v.is_null() {
                    // SAFETY: the FMU returned a NUL-terminated string.
                    std::hint::black_box(unsafe { CStr::from_ptr(v) }.to_bytes().len());
                }
            }
        }
    }
}
