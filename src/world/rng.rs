//! Seeded randomness that reproduces across machines and crate versions.
//!
//! The generator is ChaCha8 keyed directly by the seed bytes, and the draws below are written
//! out here rather than taken from `rand`'s distributions, whose algorithms may change between
//! versions: the same seed must give the same replay bytes forever (docs/rules.md, *Randomness*).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// Independent streams drawn from one seed, so that, say, a policy drawing more numbers never
/// shifts the dropout draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    Dropout = 1,
    Policy = 2,
    Generator = 3,
}

/// The generator for `stream` of `seed`.
pub fn seeded(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha8Rng::from_seed(key);
    rng.set_stream(stream as u64);
    rng
}

/// The generator for item `index` of `stream` of `seed`: one per generated map, so each map
/// depends only on the seed and its index, not on which thread made it or in what order.
pub fn seeded_item(seed: u64, stream: Stream, index: u64) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&index.to_le_bytes());
    key[16] = 1; // distinct from `seeded`, whose key ends in zeros
    let mut rng = ChaCha8Rng::from_seed(key);
    rng.set_stream(stream as u64);
    rng
}

/// A uniform float in [0, 1) with 53 random bits (exact on every machine).
pub fn unit_float(rng: &mut impl Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// A uniform integer in `0..n` (Lemire's multiply-and-reject method). `n` must be positive.
pub fn uniform_below(rng: &mut impl Rng, n: u64) -> u64 {
    debug_assert!(n > 0);
    let threshold = n.wrapping_neg() % n;
    loop {
        let wide = u128::from(rng.next_u64()) * u128::from(n);
        if (wide as u64) >= threshold {
            return (wide >> 64) as u64;
        }
    }
}

/// A Bernoulli trial with a fixed probability, compared in integers so no float rounding
/// differs between machines.
#[derive(Clone, Copy, Debug)]
pub struct Bernoulli {
    /// Success iff a uniform u64 is below this; `None` means always.
    threshold: Option<u64>,
}

impl Bernoulli {
    /// `p` must be within [0, 1].
    pub fn new(p: f64) -> Bernoulli {
        let threshold = if p >= 1.0 {
            None
        } else {
            // Exact: multiplying by a power of two only changes the exponent.
            Some((p * 18_446_744_073_709_551_616.0) as u64)
        };
        Bernoulli { threshold }
    }
    pub fn is_never(&self) -> bool {
        self.threshold == Some(0)
    }
    pub fn sample(&self, rng: &mut impl Rng) -> bool {
        let draw = rng.next_u64();
        self.threshold.is_none_or(|t| draw < t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_below_stays_in_range_and_hits_every_value() {
        let mut rng = seeded(7, Stream::Policy);
        let mut seen = [0u32; 5];
        for _ in 0..5000 {
            seen[uniform_below(&mut rng, 5) as usize] += 1;
        }
        assert!(seen.iter().all(|&c| (850..1150).contains(&c)), "{seen:?}");
    }

    #[test]
    fn the_same_seed_gives_the_same_draws_and_streams_differ() {
        let a: Vec<u64> = (0..4)
            .map(|_| seeded(3, Stream::Dropout).next_u64())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(
            seeded(3, Stream::Dropout).next_u64(),
            seeded(3, Stream::Policy).next_u64()
        );
    }

    #[test]
    fn seed_zero_first_draw_is_pinned() {
        // Guards cross-version reproducibility: if this changes, every replay changes.
        assert_eq!(seeded(0, Stream::Dropout).next_u64(), PINNED_FIRST_DRAW);
    }
    const PINNED_FIRST_DRAW: u64 = 14_557_467_404_244_061_995;

    #[test]
    fn bernoulli_extremes() {
        let mut rng = seeded(1, Stream::Dropout);
        assert!((0..100).all(|_| Bernoulli::new(1.0).sample(&mut rng)));
        assert!((0..100).all(|_| !Bernoulli::new(0.0).sample(&mut rng)));
        let hits = (0..10_000)
            .filter(|_| Bernoulli::new(0.25).sample(&mut rng))
            .count();
        assert!((2300..2700).contains(&hits), "{hits}");
    }
}
