//! The generator's random numbers: SplitMix64 (Steele, Lea & Flood 2014), the same stream for
//! a seed on every machine and every version of the project. (A crate's generator, `rand`'s
//! `StdRng`, may change its stream between releases, and a world of a seed must stay the
//! world users and tests refer to.)

/// A SplitMix64 stream.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

/// SplitMix64's finalizer: a bijective mix of all 64 bits.
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The stream of world `index` of `seed`, attempt `attempt`: independent of how many
    /// worlds are drawn, so world 3 of seed 7 is the same in a batch of 5 and of 500.
    pub fn for_world(seed: u64, index: u64, attempt: u64) -> Self {
        Self::new(mix(
            mix(mix(seed) ^ index) ^ attempt.wrapping_mul(0x9e37_79b9)
        ))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix(self.state)
    }

    /// Uniform in `[0, 1)` (53 random bits).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[low, high)`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.unit()
    }

    /// Uniform integer in `[low, high]`.
    pub fn integer(&mut self, low: usize, high: usize) -> usize {
        let span = (high - low + 1) as u64;
        low + (self.next_u64() % span) as usize
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}
