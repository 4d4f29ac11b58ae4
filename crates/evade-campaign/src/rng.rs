//! Seeding and random numbers: SplitMix64 for deriving per-encounter seeds and
//! as the generator itself (64-bit state, passes BigCrush, trivially
//! reproducible on every platform).

/// One SplitMix64 output step applied to `x` (the finaliser of Steele, Lea
/// and Flood 2014): a bijective 64-bit mix.
pub fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The seed of encounter `index` of a campaign seeded with `campaign_seed`:
/// `mix64(mix64(campaign_seed) ^ index)`. Depends on nothing else (not on the
/// thread, the chunk or the order of execution).
pub fn encounter_seed(campaign_seed: u64, index: u64) -> u64 {
    mix64(mix64(campaign_seed) ^ index)
}

/// A SplitMix64 random number generator.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let out = mix64(self.state);
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        out
    }

    /// A uniform number in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// True with probability `p`.
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A uniform index in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_is_in_unit_interval_and_seeds_differ() {
        let mut r = SplitMix64::new(7);
        for _ in 0..1000 {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
        }
        assert_ne!(encounter_seed(1, 0), encounter_seed(1, 1));
        assert_ne!(encounter_seed(1, 0), encounter_seed(2, 0));
    }
}
