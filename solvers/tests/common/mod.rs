//! Helpers shared by the integration tests.

/// A xorshift64 generator: the cheap deterministic stream behind the larger random instances (proptest
/// draws the seed, so failures shrink to a reproducible seed).
pub fn xorshift(seed: u64) -> impl FnMut() -> u64 {
    let mut state = seed | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}
