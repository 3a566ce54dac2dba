//! FMU state: get, set, free, serialised size, serialise, deserialise (the bookkeeping
//! is the shared [`Slots`]).

use super::*;

impl<M: Model> Harness<M> {
    /// `check` of a status if there is one.
    fn checked(&self, name: &str, s: Option<fmi3Status>) {
        if let Some(s) = s {
            self.check(name, s);
        }
    }

    /// fmi3GetFMUState into a new slot, into slot `reuse` (the FMU updates it), or with a
    /// NULL `FMUState` pointer.
    pub(super) unsafe fn get_state(&mut self, i: u8, reuse: Option<u8>, null_ptr: bool) {
        let c = self.c(i);
        if null_ptr {
            // SAFETY: a live instance or NULL; the NULL pointer is the FMU's to reject.
            let s = unsafe { abi::get_fmu_state::<M>(c, ptr::null_mut()) };
            self.check("fmi3GetFMUState", s);
            return;
        }
        // SAFETY: a live instance or NULL, a state of this FMU or NULL.
        let s = self
            .slots
            .with_slot(reuse, |st| unsafe { abi::get_fmu_state::<M>(c, st) });
        self.checked("fmi3GetFMUState", s);
    }

    /// fmi3SetFMUState; the instance's time is then the state's (`time`, vr 0).
    pub(super) unsafe fn set_state(&mut self, i: u8, slot: u8) {
        let c = self.c(i);
        let st = self.slots.state(slot);
        // SAFETY: a live instance or NULL, a live state of this FMU or NULL.
        unsafe {
            self.check("fmi3SetFMUState", abi::set_fmu_state::<M>(c, st));
            let mut t = 0.0;
            if abi::get_float64::<M>(c, &FMI3_TIME_VR, 1, &mut t, 1) == OK {
                self.insts.set_time(i, t);
            }
        }
    }

    /// fmi3FreeFMUState of slot `slot` or of a NULL state.
    pub(super) unsafe fn free_state(&mut self, i: u8, slot: Option<u8>) {
        let c = self.c(i);
        let k = slot.and_then(|s| self.slots.slot(s));
        let mut st = k.map_or(ptr::null_mut(), |k| self.slots.states[k]);
        // SAFETY: a live instance or NULL, a live state of this FMU or NULL.
        let s = unsafe { abi::free_fmu_state::<M>(c, &mut st) };
        self.check("fmi3FreeFMUState", s);
        self.slots.put(k, st);
    }

    /// fmi3SerializedFMUStateSize of slot `slot` (or a NULL state), into a NULL pointer
    /// if `null`.
    pub(super) unsafe fn state_size(&mut self, i: u8, slot: u8, null: bool) {
        let st = self.slots.state(slot);
        let mut n = 0usize;
        let p = if null { ptr::null_mut() } else { &raw mut n };
        // SAFETY: a live instance or NULL, a live state of this FMU or NULL.
        let s = unsafe { abi::serialized_fmu_state_size::<M>(self.c(i), st, p) };
        self.check("fmi3SerializedFMUStateSize", s);
    }

    /// fmi3SerializeFMUState of slot `slot` into a buffer of the size the FMU asks for,
    /// give or take `size_delta / 32` bytes; a right-sized blob is kept for deserialising.
    pub(super) unsafe fn serialize(&mut self, i: u8, slot: u8, size_delta: i8) {
        let c = self.c(i);
        let Some(k) = self.slots.slot(slot) else {
            return;
        };
        let st = self.slots.states[k];
        let mut n = 0usize;
        // SAFETY: a live instance or NULL, a live state of this FMU.
        let s = unsafe { abi::serialized_fmu_state_size::<M>(c, st, &mut n) };
        if self.check("fmi3SerializedFMUStateSize", s) != OK {
            return;
        }
        let size = (n as i64 + size_delta as i64 / 32).max(0) as usize;
        let mut buf = vec![0u8; size];
        // SAFETY: `buf` holds `size` bytes.
        let s = unsafe { abi::serialize_fmu_state::<M>(c, st, buf.as_mut_ptr(), size) };
        if self.check("fmi3SerializeFMUState", s) == OK && size == n {
            self.slots.store_blob(buf);
        }
    }

    /// fmi3DeserializeFMUState of `blob` into a new slot or into slot `reuse`.
    pub(super) unsafe fn deserialize(&mut self, i: u8, blob: Blob, reuse: Option<u8>) {
        let c = self.c(i);
        let Some(bytes) = self.slots.bytes(blob) else {
            return;
        };
        let (p, n) = match &bytes {
            Some(b) => (b.as_ptr(), b.len()),
            None => (ptr::null(), 16),
        };
        // SAFETY: `n` bytes at `p` (or NULL), a live state of this FMU or NULL.
        let s = self.slots.with_slot(reuse, |st| unsafe {
            abi::deserialize_fmu_state::<M>(c, p, n, st)
        });
        self.checked("fmi3DeserializeFMUState", s);
    }
}
