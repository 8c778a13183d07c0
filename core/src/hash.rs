//! A small, fully specified 64-bit hash for state fingerprints.
//!
//! Not cryptographic; chosen so that its definition is a few lines that any platform
//! computes identically (no `core::hash::Hasher` whose algorithm may change).

/// splitmix64's finaliser: a bijective 64-bit mixer.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Incremental hash over 64-bit words.
#[derive(Clone, Copy, Debug)]
pub struct StateHasher {
    state: u64,
    words: u64,
}

impl Default for StateHasher {
    fn default() -> Self {
        Self::new()
    }
}

impl StateHasher {
    /// A hasher with the fixed initial state.
    pub const fn new() -> Self {
        Self {
            state: 0x5110_de00_0000_0001,
            words: 0,
        }
    }
    /// Feed one 64-bit word.
    #[inline]
    pub fn word(&mut self, w: u64) {
        self.words = self.words.wrapping_add(1);
        self.state = mix(self.state ^ mix(w.wrapping_add(self.words)));
    }
    /// Feed the raw bits of an f64.
    #[inline]
    pub fn f64(&mut self, x: f64) {
        self.word(x.to_bits());
    }
    /// Feed an i128 as two words.
    #[inline]
    pub fn i128(&mut self, x: i128) {
        self.word(x as u64);
        self.word((x >> 64) as u64);
    }
    /// The hash so far.
    pub fn finish(&self) -> u64 {
        mix(self.state ^ self.words)
    }
}
