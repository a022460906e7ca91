//! The scenario hash recorded in every generated crate: 64-bit FNV-1a over the bytes of
//! the scenario file, exactly as read (no normalization of line endings or whitespace).
//!
//! FNV-1a is not cryptographic; it identifies which scenario text a crate was generated
//! from (a changed comment changes the hash, so the checked-in examples go stale), it is
//! not a defence against deliberate collisions. Parameters: offset basis
//! `0xcbf29ce484222325`, prime `0x100000001b3`; for each byte, `h ^= byte; h *= prime`
//! (wrapping).

/// The FNV-1a 64 offset basis.
const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
/// The FNV-1a 64 prime.
const PRIME: u64 = 0x0100_0000_01b3;

/// Name of the algorithm, as written into the generated crates.
pub const ALGORITHM: &str = "FNV-1a 64";

/// The 64-bit FNV-1a hash of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(OFFSET_BASIS, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    use super::fnv1a64;

    #[test]
    fn published_test_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
