//! The project's random numbers, in one place: SplitMix64 to derive seeds
//! (and to draw the campaigns' encounters), xoshiro256** seeded through it for
//! the sensor noise streams, Gaussian deviates by Box–Muller.
//!
//! Written here rather than taken from a crate so that a seed gives the same
//! stream on every platform and every version of the project: the algorithms
//! are fixed, their reference outputs are tested below.

/// SplitMix64: one step of the generator that seeds xoshiro (Steele, Lea and
/// Flood 2014).
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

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
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let out = mix64(self.state);
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        out
    }

    /// Advances the stream by `steps` outputs at once (as many calls of
    /// [`SplitMix64::next_u64`] would: its state moves by a constant per
    /// output).
    pub fn skip(&mut self, steps: u64) {
        self.state = self
            .state
            .wrapping_add(steps.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    }

    /// A uniform number in [0, 1) with 53 random bits.
    #[inline]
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
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }
}

/// xoshiro256** (Blackman and Vigna 2018) with a cached second Box–Muller
/// deviate.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Rng {
    /// A generator whose state is four SplitMix64 outputs from `seed`.
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Self { s, spare: None }
    }

    /// Independent stream `index` of scenario seed `seed` (one per vehicle):
    /// the seed and the index are mixed through SplitMix64 first, so nearby
    /// seeds and indices give unrelated streams.
    pub fn stream(seed: u64, index: u64) -> Self {
        let mut sm = seed ^ 0x05EE_D0FE_7ADE;
        let a = splitmix64(&mut sm);
        let mut sm2 = a ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03);
        Self::new(splitmix64(&mut sm2))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1), 53 bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal deviate (Box–Muller; the second deviate of each pair
    /// is kept for the next call).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1]: no log(0).
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = libm::sqrt(-2.0 * libm::log(u1));
        // One argument reduction for both: the bits of `libm::sin` and
        // `libm::cos` (test `sincos_is_sin_and_cos_over_the_draws`).
        let (s, c) = libm::sincos(core::f64::consts::TAU * u2);
        self.spare = Some(r * s);
        r * c
    }

    /// Normal deviate of mean 0 and standard deviation `std`.
    pub fn gaussian(&mut self, std: f64) -> f64 {
        std * self.normal()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Rng::normal` takes its sine and cosine from one `libm::sincos`: the
    /// bits of `libm::sin` and `libm::cos` at every angle it draws, 2π·u
    /// for u in [0, 1) (every 2⁻²⁰th, drawn ones, the ends and the small
    /// angles where the two kernels' shortcuts differ).
    #[test]
    fn sincos_is_sin_and_cos_over_the_draws() {
        let tau = core::f64::consts::TAU;
        let same = |u: f64| {
            let x = tau * u;
            let (s, c) = libm::sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (libm::sin(x).to_bits(), libm::cos(x).to_bits()),
                "at u = {u:e}"
            );
        };
        for k in 0..(1u32 << 20) {
            same(f64::from(k) / f64::from(1u32 << 20));
        }
        let mut rng = SplitMix64::new(7);
        for _ in 0..(1 << 20) {
            same(rng.uniform());
        }
        same(1.0 - f64::EPSILON / 2.0);
        for e in 1..=1074 {
            same(libm::ldexp(1.0, -e));
            same(libm::ldexp(1.5, -e));
        }
    }

    #[test]
    fn skip_is_drawing() {
        let mut drawn = SplitMix64::new(42);
        for _ in 0..1000 {
            drawn.next_u64();
        }
        let mut skipped = SplitMix64::new(42);
        skipped.skip(1000);
        assert_eq!(drawn.next_u64(), skipped.next_u64());
        skipped.skip(0);
        assert_eq!(drawn.next_u64(), skipped.next_u64());
    }

    #[test]
    fn splitmix_reference() {
        // Reference values of SplitMix64 from seed 0.
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(&mut s), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn normal_moments() {
        let mut r = Rng::new(42);
        let n = 200_000;
        let (mut m, mut m2) = (0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            m += z;
            m2 += z * z;
        }
        m /= n as f64;
        m2 /= n as f64;
        assert!(m.abs() < 0.01, "{m}");
        assert!((m2 - 1.0).abs() < 0.02, "{m2}");
        let a: Vec<u64> = (0..4).map(|_| Rng::stream(1, 0).next_u64()).collect();
        assert!(a.iter().all(|x| *x == a[0]));
        assert_ne!(Rng::stream(1, 0).next_u64(), Rng::stream(1, 1).next_u64());
    }
}
