//! FMU state: get, set, free, serialised size, serialise, deserialise; and [`Slots`],
//! the importer's bookkeeping of FMU states and serialised blobs, shared with the FMI 3.0
//! harness.

use super::*;

/// The FMU states the importer holds (none NULL) and the blobs it serialised
/// (`fmi2FMUstate` and `fmi3FMUState` are both `void*`).
#[derive(Default)]
pub(crate) struct Slots {
    pub(crate) states: Vec<*mut c_void>,
    pub(crate) blobs: Vec<Vec<u8>>,
}

impl Slots {
    pub(crate) fn slot(&self, s: u8) -> Option<usize> {
        (!self.states.is_empty()).then(|| s as usize % self.states.len())
    }

    /// The state in slot `s`, NULL if there is none.
    pub(crate) fn state(&self, s: u8) -> *mut c_void {
        self.slot(s).map_or(ptr::null_mut(), |k| self.states[k])
    }

    /// Call `f` with slot `reuse` (and store what it leaves there) or, if there is room,
    /// with a new NULL state (and keep it if `f` made one); drop the slots left NULL.
    /// `f`'s status, `None` if there was no room.
    pub(crate) fn with_slot(
        &mut self,
        reuse: Option<u8>,
        f: impl FnOnce(&mut *mut c_void) -> u32,
    ) -> Option<u32> {
        let s = match reuse.and_then(|s| self.slot(s)) {
            Some(k) => {
                let mut st = self.states[k];
                let s = f(&mut st);
                self.states[k] = st;
                Some(s)
            }
            None if self.states.len() < MAX_STATES => {
                let mut st = ptr::null_mut();
                let s = f(&mut st);
                if !st.is_null() {
                    self.states.push(st);
                }
                Some(s)
            }
            None => None,
        };
        self.states.retain(|s| !s.is_null());
        s
    }

    /// Slot `k` (from [`Slots::slot`]) now holds `st` (NULL: dropped).
    pub(crate) fn put(&mut self, k: Option<usize>, st: *mut c_void) {
        if let Some(k) = k {
            self.states[k] = st;
            self.states.retain(|s| !s.is_null());
        }
    }

    /// Keep a blob that a right-sized serialisation produced (the last `MAX_BLOBS`).
    pub(crate) fn store_blob(&mut self, b: Vec<u8>) {
        if self.blobs.len() >= MAX_BLOBS {
            self.blobs.remove(0);
        }
        self.blobs.push(b);
    }

    /// The bytes `blob` stands for: `Some(None)` for a NULL pointer, `None` if it names a
    /// stored blob and none is stored.
    pub(crate) fn bytes(&self, blob: Blob) -> Option<Option<Vec<u8>>> {
        match blob {
            Blob::Stored {
                idx,
                flips,
                truncate,
                fix,
            } => self.stored_blob(idx, &flips, truncate, fix).map(Some),
            Blob::Raw(b) => Some(Some(b)),
            Blob::Null(_) => Some(None),
        }
    }

    /// Stored blob `idx` with bytes of its body (all but the 8-byte checksum) flipped,
    /// truncated, and with the checksum recomputed if `fix` (so that the mutation reaches
    /// the decoder behind it); `None` if no blob is stored.
    fn stored_blob(
        &self,
        idx: u8,
        flips: &[(u16, u8)],
        truncate: Option<u16>,
        fix: bool,
    ) -> Option<Vec<u8>> {
        if self.blobs.is_empty() {
            return None;
        }
        let mut b = self.blobs[idx as usize % self.blobs.len()].clone();
        let n = b.len();
        let body = n.saturating_sub(8);
        for (pos, x) in flips.iter().take(16) {
            if body > 0 {
                b[*pos as usize % body] ^= *x;
            }
        }
        if let Some(t) = truncate {
            b.truncate(t as usize % (n + 1));
        }
        if fix && b.len() >= 8 {
            let body = b.len() - 8;
            let sum = model_description::hash::fnv1a64(&b[..body]);
            b[body..].copy_from_slice(&sum.to_le_bytes());
        }
        Some(b)
    }
}

impl<M: Model> Harness<M> {
    /// fmi2GetFMUstate into a new slot, into slot `reuse` (the FMU updates it), or with a
    /// NULL `FMUstate` pointer.
    pub(super) unsafe fn get_state(&mut self, i: u8, reuse: Option<u8>, null_ptr: bool) {
        let c = self.c(i);
        if null_ptr {
            // SAFETY: a live instance or NULL; the NULL pointer is the FMU's to reject.
            let s = unsafe { abi::get_fmu_state::<M>(c, ptr::null_mut()) };
            self.check("fmi2GetFMUstate", s);
            return;
        }
        // SAFETY: a live instance or NULL, a state of this FMU or NULL.
        let s = self
            .slots
            .with_slot(reuse, |st| unsafe { abi::get_fmu_state::<M>(c, st) });
        self.checked("fmi2GetFMUstate", s);
    }

    /// `check` of a status if there is one.
    fn checked(&self, name: &str, s: Option<fmi2Status>) {
        if let Some(s) = s {
            self.check(name, s);
        }
    }

    /// fmi2SetFMUstate; the instance's time is then the state's (asked for).
    pub(super) unsafe fn set_state(&mut self, i: u8, slot: u8) {
        let c = self.c(i);
        let st = self.slots.state(slot);
        // SAFETY: a live instance or NULL, a live state of this FMU or NULL.
        unsafe {
            self.check("fmi2SetFMUstate", abi::set_fmu_state::<M>(c, st));
            let mut t = 0.0;
            let last = fmi2StatusKind_fmi2LastSuccessfulTime;
            if abi::get_real_status::<M>(c, last, &mut t) == OK {
                self.set_time_of(i, t);
            }
        }
    }

    /// fmi2FreeFMUstate of slot `slot` or of a NULL state.
    pub(super) unsafe fn free_state(&mut self, i: u8, slot: Option<u8>) {
        let c = self.c(i);
        let k = slot.and_then(|s| self.slots.slot(s));
        let mut st = k.map_or(ptr::null_mut(), |k| self.slots.states[k]);
        // SAFETY: a live instance or NULL, a live state of this FMU or NULL.
        let s = unsafe { abi::free_fmu_state::<M>(c, &mut st) };
        self.check("fmi2FreeFMUstate", s);
        self.slots.put(k, st);
    }

    pub(super) unsafe fn state_size(&mut self, i: u8, slot: u8) {
        let st = self.slots.state(slot);
        let mut n = 0usize;
        // SAFETY: a live instance or NULL, a live state of this FMU or NULL.
        let s = unsafe { abi::serialized_fmu_state_size::<M>(self.c(i), st, &mut n) };
        self.check("fmi2SerializedFMUstateSize", s);
    }

    /// fmi2SerializeFMUstate of slot `slot` into a buffer of the size the FMU asks for,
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
        if self.check("fmi2SerializedFMUstateSize", s) != OK {
            return;
        }
        let size = (n as i64 + size_delta as i64 / 32).max(0) as usize;
        let mut buf = vec![0u8; size];
        // SAFETY: `buf` holds `size` bytes.
        let s = unsafe { abi::serialize_fmu_state::<M>(c, st, buf.as_mut_ptr().cast(), size) };
        if self.check("fmi2SerializeFMUstate", s) == OK && size == n {
            self.slots.store_blob(buf);
        }
    }

    /// fmi2DeSerializeFMUstate of `blob` into a new slot or into slot `reuse`.
    pub(super) unsafe fn deserialize(&mut self, i: u8, blob: Blob, reuse: Option<u8>) {
        let c = self.c(i);
        let Some(bytes) = self.slots.bytes(blob) else {
            return;
        };
        let (p, n) = match &bytes {
            Some(b) => (b.as_ptr().cast::<fmi2Byte>(), b.len()),
            None => (ptr::null(), 16),
        };
        // SAFETY: `n` bytes at `p` (or NULL), a live state of this FMU or NULL.
        let s = self.slots.with_slot(reuse, |st| unsafe {
            abi::deserialize_fmu_state::<M>(c, p, n, st)
        });
        self.checked("fmi2DeSerializeFMUstate", s);
    }
}
