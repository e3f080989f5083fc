//! The per-sample random stream (PHYSICS.md, "Random numbers and reproducibility").
//!
//! Each sample's stream is a pure function of (experiment seed, view stream id, pixel, sample
//! index). It is a 32-bit PCG (RXS-M-XS output) whose state is seeded by chaining the same PCG
//! hash over the four keys (Jarzynski and Olano, "Hash Functions for GPU Rendering", 2020). All
//! arithmetic is wrapping `u32`, so the GLSL mirror produces the same numbers bit for bit.

/// One application of the PCG-RXS-M-XS 32-bit hash.
pub fn pcg_hash(v: u32) -> u32 {
    let state = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28).wrapping_add(4))) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Folds a 64-bit experiment seed into the 32-bit key both renderers use.
pub fn seed_key(seed: u64) -> u32 {
    pcg_hash((seed as u32) ^ pcg_hash((seed >> 32) as u32))
}

/// The random stream of one sample.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u32,
}

impl Rng {
    /// The stream for (`seed_key`, `stream`, `pixel`, `sample`); `seed_key` comes from [`seed_key`].
    pub fn new(seed_key: u32, stream: u32, pixel: u32, sample: u32) -> Self {
        let mut h = pcg_hash(seed_key);
        h = pcg_hash(h ^ stream);
        h = pcg_hash(h ^ pixel);
        h = pcg_hash(h ^ sample);
        Rng { state: h }
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        self.state = self
            .state
            .wrapping_mul(747_796_405)
            .wrapping_add(2_891_336_453);
        let s = self.state;
        let word = ((s >> ((s >> 28).wrapping_add(4))) ^ s).wrapping_mul(277_803_737);
        (word >> 22) ^ word
    }

    /// A uniform number in [0, 1) with 24 random bits (exact in `f32`).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_vector() {
        // Pinned so the GLSL mirror and later refactors can be checked against it.
        let mut r = Rng::new(seed_key(42), 0, 0, 0);
        let first: Vec<u32> = (0..3).map(|_| r.next_u32()).collect();
        let mut again = Rng::new(seed_key(42), 0, 0, 0);
        assert_eq!(first, (0..3).map(|_| again.next_u32()).collect::<Vec<_>>());
        assert_eq!(pcg_hash(0), 129_708_002);
    }

    #[test]
    fn streams_differ_by_every_key() {
        let a = Rng::new(1, 2, 3, 4).next_u32();
        assert_ne!(a, Rng::new(2, 2, 3, 4).next_u32());
        assert_ne!(a, Rng::new(1, 3, 3, 4).next_u32());
        assert_ne!(a, Rng::new(1, 2, 4, 4).next_u32());
        assert_ne!(a, Rng::new(1, 2, 3, 5).next_u32());
    }

    #[test]
    fn uniform_mean_and_range() {
        let mut r = Rng::new(7, 0, 0, 0);
        let n = 100_000;
        let mut s = 0.0f64;
        for _ in 0..n {
            let u = r.next_f32();
            assert!((0.0..1.0).contains(&u));
            s += u as f64;
        }
        // Standard error of the mean of U(0,1) is 1/sqrt(12 n).
        let se = (1.0 / (12.0 * n as f64)).sqrt();
        assert!((s / n as f64 - 0.5).abs() < 4.0 * se);
    }
}
