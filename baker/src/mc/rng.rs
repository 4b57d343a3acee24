//! Counter-based random numbers for the Monte Carlo.
//!
//! Every random number is a pure function of (seed, θi, path index, draw index): no state is
//! shared between paths or threads, so the result of a run does not depend on how paths are
//! scheduled (rust-notes.md, rayon recipe). The mixing function is SplitMix64's finalizer
//! (Steele, Lea, Flood 2014, "Fast splittable pseudorandom number generators"), applied to a
//! Weyl sequence: u_k = mix(key + (k + 1)·γ), γ = 0x9E3779B97F4A7C15. That is exactly the
//! SplitMix64 stream started at `key`, which passes BigCrush; distinct keys are themselves
//! hashed so that neighbouring path indices give unrelated streams.

/// SplitMix64's golden-ratio increment.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's 64-bit finalizer (variant 13 of Stafford's mixers).
#[inline(always)]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of one path.
#[derive(Clone, Copy, Debug)]
pub struct PathRng {
    state: u64,
}

impl PathRng {
    /// The stream of path `index` of the run keyed by `seed` and the incidence angle's bits.
    #[inline]
    pub fn new(seed: u64, theta_bits: u64, index: u64) -> PathRng {
        let run = mix64(mix64(seed ^ 0x6A09_E667_F3BC_C909) ^ theta_bits);
        PathRng {
            state: mix64(run ^ mix64(index.wrapping_add(GAMMA))),
        }
    }

    /// Next 64 random bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix64(self.state)
    }

    /// A uniform number in [0, 1) with 53 random bits.
    #[inline(always)]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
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
