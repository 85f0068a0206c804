//! The one random-number generator of the workbench, and seed derivation.
//!
//! Every run takes a seed; chain `k` of a run gets `derive_seed(seed, k)`, so a
//! chain's numbers depend only on the seed and its index, never on which thread
//! ran it or how many threads there were.

/// The generator every chain, pass and path draws from (rand's xoshiro256++),
/// named for what it is here rather than like rand's `Rng` trait.
pub use rand::rngs::Xoshiro256PlusPlus as Generator;
pub use rand::{RngExt, SeedableRng};

/// SplitMix64 finaliser: a bijective mix of 64 bits with good avalanche.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Seed of independent stream `index` of a run seeded with `seed`.
pub fn derive_seed(seed: u64, index: u64) -> u64 {
    mix64(
        mix64(seed ^ 0x9e37_79b9_7f4a_7c15).wrapping_add(index.wrapping_mul(0xd1b5_4a32_d192_ed03)),
    )
}

/// Generator for stream `index` of a run seeded with `seed`.
pub fn stream(seed: u64, index: u64) -> Generator {
    Generator::seed_from_u64(derive_seed(seed, index))
}

/// A uniform number in [0, 1) with 53 random bits.
#[inline(always)]
pub fn uniform(rng: &mut Generator) -> f64 {
    use rand::Rng as _;
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform ξ in [0, 1) with 53 random bits and, from the same draw, a
/// fair sign: the pair a symmetric step ±r(ξ) needs, for one generator call.
#[inline(always)]
pub fn uniform_and_sign(rng: &mut Generator) -> (f64, bool) {
    use rand::Rng as _;
    let bits = rng.next_u64();
    (
        (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64),
        bits & 1 == 1,
    )
}

/// FNV-1a of bytes: a stable 64-bit fingerprint (cache keys, scene identity).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

/// A stream index named by a label ("panel mix", "sweep 0.1"), so that a
/// named part of an experiment keeps its numbers when others are added.
pub fn hash_label(label: &str) -> u64 {
    fnv1a(label.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_is_in_unit_interval_and_streams_differ() {
        let mut a = stream(1, 0);
        let mut b = stream(1, 1);
        let xa: Vec<f64> = (0..1000).map(|_| uniform(&mut a)).collect();
        let xb: Vec<f64> = (0..1000).map(|_| uniform(&mut b)).collect();
        assert!(xa.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert_ne!(xa, xb);
        let mean = xa.iter().sum::<f64>() / 1000.0;
        assert!((mean - 0.5).abs() < 0.05);
    }
}
