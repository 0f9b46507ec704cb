//! Seeded random numbers for the random suites and for D-GPMP2-COLREGs' seeds: [`SplitMix64`].

/// rand's SplitMix64 (`rand_xoshiro`), a small, well-mixed, seedable generator (the suites and
/// D-GPMP2-COLREGs' seeds need reproducibility, not cryptography). The same seed gives the same
/// stream on every platform and version of this crate, so the same seed gives the same suite:
/// `SplitMix64::new(7)` starts 7191089600892374487, 309689372594955804, 16616101746815609346
/// (tested), the reference SplitMix64 of Steele, Lea and Flood (2014) seeded with 7.
///
/// ```
/// let mut a = planning::rng::SplitMix64::new(7);
/// assert_eq!(a.next_u64(), 7191089600892374487);
/// let u = a.uniform(2.0, 4.0);
/// assert!((2.0..4.0).contains(&u));
/// ```
#[derive(Debug, Clone)]
pub struct SplitMix64(rand_xoshiro::SplitMix64);

impl SplitMix64 {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        use rand_xoshiro::rand_core::SeedableRng;
        SplitMix64(rand_xoshiro::SplitMix64::seed_from_u64(seed))
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        use rand_xoshiro::rand_core::Rng;
        self.0.next_u64()
    }
    /// Uniform in `[lo, hi)`: the top 53 bits as a fraction of 2⁵³.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}
