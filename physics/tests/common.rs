//! Helpers shared by the physics tests.
#![allow(dead_code)]

use quadload_physics::{Input, State};

/// A small deterministic generator (xorshift64*), so the tests need no extra crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    pub fn state(&mut self) -> State {
        State::from([
            self.uniform(-3.0, 3.0),
            self.uniform(-3.0, 3.0),
            self.uniform(-1.5, 1.5),
            self.uniform(-1.5, 1.5),
            self.uniform(-2.0, 2.0),
            self.uniform(-2.0, 2.0),
            self.uniform(-3.0, 3.0),
            self.uniform(-3.0, 3.0),
        ])
    }
    pub fn input(&mut self) -> Input {
        Input::new(self.uniform(0.0, 6.0), self.uniform(0.0, 6.0))
    }
}
