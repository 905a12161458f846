//! A small fast hasher for integer keys (vertex triples, cell coordinates).
//!
//! The default SipHash guards against adversarial keys, which costs about
//! a third of the weld time on large soups; here keys are coordinates, and
//! a multiply-rotate fold with a final avalanche spreads them well enough.

use std::hash::{BuildHasherDefault, Hasher};

/// Fold-and-multiply hasher; only `write_u64`/`write_u32` are fast paths.
#[derive(Default, Clone, Copy)]
pub(crate) struct FoldHasher(u64);

const K: u64 = 0x9E37_79B9_7F4A_7C15;

impl Hasher for FoldHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(b));
        }
    }

    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(K);
    }

    #[inline]
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }

    #[inline]
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        // murmur3's finaliser: every input bit reaches the high bits, which
        // the hash table uses for its control bytes.
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }
}

/// Hash-map builder using [`FoldHasher`].
pub(crate) type FoldBuild = BuildHasherDefault<FoldHasher>;

/// A `HashMap` with [`FoldHasher`].
pub(crate) type FastMap<K, V> = std::collections::HashMap<K, V, FoldBuild>;

/// Three 64-bit words hashed as three `write_u64` calls (an array would be
/// hashed as a byte slice with a length prefix, which is slower).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) struct Key3(pub [u64; 3]);

impl std::hash::Hash for Key3 {
    #[inline]
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u64(self.0[0]);
        state.write_u64(self.0[1]);
        state.write_u64(self.0[2]);
    }
}
