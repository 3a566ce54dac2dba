//! A small, safe byte format for [`Model::serialize`](crate::Model::serialize) and
//! [`Model::deserialize`](crate::Model::deserialize): little-endian fixed-width
//! integers, `f64` as its bit pattern (so a round trip is bit-identical, NaN payloads and
//! `-0.0` included), and length-prefixed byte strings. Every read is bounds-checked and
//! returns a [`ModelError`] on truncation, so a model's `deserialize` never panics on a
//! short or foreign blob.
//!
//! ```
//! use fmi2_export::serial::{Reader, Writer};
//!
//! let mut bytes = Vec::new();
//! let mut w = Writer::new(&mut bytes);
//! w.u32(3);
//! w.f64s(&[1.0, -0.0, f64::MIN_POSITIVE]);
//! w.bool(true);
//!
//! let mut r = Reader::new(&bytes);
//! assert_eq!(r.u32().unwrap(), 3);
//! let mut x = [0.0; 3];
//! r.f64s(&mut x).unwrap();
//! assert_eq!(x[1].to_bits(), (-0.0f64).to_bits());
//! assert!(r.bool().unwrap());
//! r.finish().unwrap(); // nothing left over
//! assert!(Reader::new(&bytes[..5]).u64().is_err());
//! ```

use crate::error::{ModelError, ModelResult};

/// Appends values to a byte vector.
#[derive(Debug)]
pub struct Writer<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> Writer<'a> {
    /// A writer appending to `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        Self { out }
    }
    /// Append raw bytes (no length prefix).
    pub fn raw(&mut self, bytes: &[u8]) {
        self.out.extend_from_slice(bytes);
    }
    /// Append a `u32`.
    pub fn u32(&mut self, v: u32) {
        self.raw(&v.to_le_bytes());
    }
    /// Append a `u64`.
    pub fn u64(&mut self, v: u64) {
        self.raw(&v.to_le_bytes());
    }
    /// Append an `i32`.
    pub fn i32(&mut self, v: i32) {
        self.raw(&v.to_le_bytes());
    }
    /// Append an `f64`, bit-exact.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// Append each `f64` of `v` (no length prefix: read back with [`Reader::f64s`]
    /// into a slice of the same length).
    pub fn f64s(&mut self, v: &[f64]) {
        v.iter().for_each(|&x| self.f64(x));
    }
    /// Append a `bool` as one byte, 0 or 1.
    pub fn bool(&mut self, v: bool) {
        self.raw(&[u8::from(v)]);
    }
    /// Append a byte string with a `u64` length prefix.
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.raw(v);
    }
}

/// Reads values written by [`Writer`], in the same order, with bounds checks.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    rest: &'a [u8],
    offset: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self {
            rest: bytes,
            offset: 0,
        }
    }
    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.rest.len()
    }
    /// The next `n` raw bytes.
    pub fn raw(&mut self, n: usize) -> ModelResult<&'a [u8]> {
        if n > self.rest.len() {
            return Err(ModelError::error(format!(
                "truncated data: {n} bytes needed at offset {}, {} left",
                self.offset,
                self.rest.len()
            )));
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        self.offset += n;
        Ok(head)
    }
    fn array<const N: usize>(&mut self) -> ModelResult<[u8; N]> {
        let mut a = [0; N];
        a.copy_from_slice(self.raw(N)?);
        Ok(a)
    }
    /// A `u32`.
    pub fn u32(&mut self) -> ModelResult<u32> {
        self.array().map(u32::from_le_bytes)
    }
    /// A `u64`.
    pub fn u64(&mut self) -> ModelResult<u64> {
        self.array().map(u64::from_le_bytes)
    }
    /// An `i32`.
    pub fn i32(&mut self) -> ModelResult<i32> {
        self.array().map(i32::from_le_bytes)
    }
    /// An `f64`, bit-exact.
    pub fn f64(&mut self) -> ModelResult<f64> {
        self.u64().map(f64::from_bits)
    }
    /// Fill `out` with `out.len()` `f64`s.
    pub fn f64s(&mut self, out: &mut [f64]) -> ModelResult {
        for x in out {
            *x = self.f64()?;
        }
        Ok(())
    }
    /// A `bool`; bytes other than 0 and 1 are rejected.
    pub fn bool(&mut self) -> ModelResult<bool> {
        let offset = self.offset;
        match self.array::<1>()? {
            [0] => Ok(false),
            [1] => Ok(true),
            [b] => Err(ModelError::error(format!(
                "invalid boolean byte {b} at offset {offset}"
            ))),
        }
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self) -> ModelResult<&'a [u8]> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| ModelError::error(format!("invalid length {n}")))?;
        self.raw(n)
    }
    /// Succeeds if everything was read (a longer blob is not ours).
    pub fn finish(&self) -> ModelResult {
        match self.rest.len() {
            0 => Ok(()),
            n => Err(ModelError::error(format!(
                "unexpected trailing data: {n} bytes after offset {}",
                self.offset
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_bit_exact() {
        let values = [
            0.0,
            -0.0,
            1.0 / 3.0,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::from_bits(0x7ff8_dead_beef_0001),
        ];
        let mut bytes = Vec::new();
        let mut w = Writer::new(&mut bytes);
        w.f64s(&values);
        w.u32(u32::MAX);
        w.u64(1 << 40);
        w.i32(-7);
        w.bool(false);
        w.bytes(b"model");
        let mut r = Reader::new(&bytes);
        let mut back = [0.0; 8];
        r.f64s(&mut back).unwrap();
        assert_eq!(values.map(f64::to_bits), back.map(f64::to_bits));
        assert_eq!(r.u32().unwrap(), u32::MAX);
        assert_eq!(r.u64().unwrap(), 1 << 40);
        assert_eq!(r.i32().unwrap(), -7);
        assert!(!r.bool().unwrap());
        assert_eq!(r.bytes().unwrap(), b"model");
        assert_eq!(r.remaining(), 0);
        r.finish().unwrap();
    }

    #[test]
    fn truncation_and_garbage_are_errors() {
        let mut bytes = Vec::new();
        Writer::new(&mut bytes).bytes(b"abcdef");
        for n in 0..bytes.len() {
            let err = Reader::new(&bytes[..n]).bytes().unwrap_err();
            assert!(err.message.contains("truncated"), "{}", err.message);
        }
        let huge = u64::MAX.to_le_bytes();
        assert!(Reader::new(&huge).bytes().is_err());
        assert!(
            Reader::new(&[2])
                .bool()
                .unwrap_err()
                .message
                .contains("invalid boolean byte 2")
        );
        let mut r = Reader::new(&[1, 2]);
        r.bool().unwrap();
        assert!(
            r.finish()
                .unwrap_err()
                .message
                .contains("unexpected trailing data: 1 bytes after offset 1")
        );
    }
}
