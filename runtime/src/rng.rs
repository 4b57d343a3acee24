//! The project's one pseudorandom generator: SplitMix64 (Steele, Lea & Flood 2014, "Fast
//! Splittable Pseudorandom Number Generators").
//!
//! The state advances by the golden-ratio increment γ = 0x9E3779B97F4A7C15 (a Weyl sequence)
//! and each output is the state passed through a 64-bit finalizer (variant 13 of Stafford's
//! mixers): u_k = mix(seed + k·γ), k = 1, 2, …. The stream passes BigCrush. It is not
//! cryptographic. Tests, benchmarks, the baker's held-out checks and the Monte Carlo all draw
//! from it, so a given seed gives the same numbers on every platform and thread count (each
//! consumer derives a seed per independent stream with [`mix64`]).

/// SplitMix64's increment, ⌊2⁶⁴/φ⌋ rounded to odd.
pub const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's finalizer: a bijection of u64 that mixes every input bit into every output
/// bit.
#[inline(always)]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A SplitMix64 stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    /// The Weyl state; the next output is `mix64(state + GAMMA)`.
    pub state: u64,
}

impl SplitMix64 {
    /// The stream whose state starts at `seed`.
    #[inline]
    pub const fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix64(self.state)
    }

    /// A uniform number in [0, 1): the top 53 bits of [`SplitMix64::next_u64`] times 2⁻⁵³.
    #[inline(always)]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in [0, 1): the top 24 bits of [`SplitMix64::next_u64`] times 2⁻²⁴.
    #[inline(always)]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published first outputs of SplitMix64 seeded with 0 (the reference C code).
    #[test]
    fn matches_reference_stream() {
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn uniforms_lie_in_the_unit_interval() {
        let mut r = SplitMix64::new(7);
        let (mut s, n) = (0.0, 100_000);
        for _ in 0..n {
            let (u, v) = (r.next_f64(), r.next_f32());
            assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
            s += u;
        }
        // Mean ½; the standard deviation of the mean is 1/√(12n) ≈ 9.1e-4.
        assert!((s / f64::from(n) - 0.5).abs() < 4.0 * 9.2e-4);
    }
}
