//! Counter-based random numbers for the Monte Carlo.
//!
//! Every random number is a pure function of (seed, θi, path index, draw index): no state is
//! shared between paths or threads, so the result of a run does not depend on how paths are
//! scheduled (rayon may split the paths in any order). Each path draws from the project's
//! SplitMix64 stream ([`fiberlut::rng`]) started at a key hashed from (seed, θi, index) with
//! SplitMix64's finalizer, so that neighbouring path indices give unrelated streams.

use fiberlut::rng::{mix64, SplitMix64, GAMMA};

/// The random stream of one path.
#[derive(Clone, Copy, Debug)]
pub struct PathRng {
    stream: SplitMix64,
}

impl PathRng {
    /// The stream of path `index` of the run keyed by `seed` and the incidence angle's bits.
    #[inline]
    pub fn new(seed: u64, theta_bits: u64, index: u64) -> PathRng {
        let run = mix64(mix64(seed ^ 0x6A09_E667_F3BC_C909) ^ theta_bits);
        PathRng {
            stream: SplitMix64::new(mix64(run ^ mix64(index.wrapping_add(GAMMA)))),
        }
    }

    /// Next 64 random bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.stream.next_u64()
    }

    /// A uniform number in [0, 1) with 53 random bits.
    #[inline(always)]
    pub fn uniform(&mut self) -> f64 {
        self.stream.next_f64()
    }

    /// A uniform number in [0, 1) with 24 random bits (exact in f32).
    #[inline(always)]
    pub fn uniform_f32(&mut self) -> f32 {
        self.stream.next_f32()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_in_range_and_unbiased() {
        let mut r = PathRng::new(1, 0, 0);
        let n = 200_000;
        let mut s = 0.0;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            s += u;
        }
        // Mean 0.5, sd of the mean 1/sqrt(12 n) = 6.5e-4.
        assert!((s / n as f64 - 0.5).abs() < 4.0 * 6.5e-4);
    }

    #[test]
    fn streams_depend_on_every_key_part() {
        let a = PathRng::new(1, 7, 3).next_u64();
        assert_ne!(a, PathRng::new(2, 7, 3).next_u64());
        assert_ne!(a, PathRng::new(1, 8, 3).next_u64());
        assert_ne!(a, PathRng::new(1, 7, 4).next_u64());
        assert_eq!(a, PathRng::new(1, 7, 3).next_u64());
    }
}
