#![allow(dead_code)] // each target uses a different part
//! Decoding fuzzer bytes into bounded numbers.

/// Reads numbers from the fuzzer's bytes; past the end it yields zeros.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    /// A number in [lo, hi] on a 16-bit grid, so exact cell boundaries and repeats occur.
    pub fn unit(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.u16() as f64 / 65535.0)
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}
