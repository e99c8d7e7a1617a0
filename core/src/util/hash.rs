//! The project's one hash, 64-bit FNV-1a: the golden digest, the FMU's GUID and its state
//! checksum. Not cryptographic; chosen because it is tiny and the same on every target.

/// 64-bit FNV-1a hash (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    /// A fresh hash.
    pub const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    /// A fresh hash from another offset basis (for a second, independent 64-bit hash).
    pub const fn with_basis(basis: u64) -> Self {
        Self(basis)
    }
    /// Hashes bytes.
    pub fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    /// Hashes an integer (little-endian bytes).
    pub fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    /// Hashes a float by its bits (`-0.0` and `0.0` differ, every NaN payload counts).
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// The hash value.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// 64-bit FNV-1a of `bytes` from offset basis `basis` (the one hash of the project: digests,
/// the FMU's GUID and its state checksum).
pub fn fnv1a64(basis: u64, bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::with_basis(basis);
    h.bytes(bytes);
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        let mut h = Fnv1a::new();
        assert_eq!(h.finish(), 0xcbf2_9ce4_8422_2325);
        h.bytes(b"a");
        assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
        let mut h = Fnv1a::new();
        h.bytes(b"foobar");
        assert_eq!(h.finish(), 0x8594_4171_f739_67e8);
    }
}
