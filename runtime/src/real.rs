//! A minimal floating-point abstraction so that shared formulas are written once and
//! evaluated in `f64` by the baker and in `f32` by the runtime.
//!
//! Every transcendental goes through [`libm`], not the platform's libm, so that bakes are
//! bit-reproducible across operating systems (see docs/conventions.md).

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// Floating-point scalar used by the shared formulas (`f32` at run time, `f64` in the baker).
pub trait Real:
    Copy
    + Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + 'static
{
    const ZERO: Self;
    const ONE: Self;
    const TWO: Self;
    const HALF: Self;
    const PI: Self;
    /// Smallest positive normal number.
    const MIN_POSITIVE: Self;
    const EPSILON: Self;
    /// Largest finite value.
    const MAX: Self;

    fn from_f64(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    fn asin(self) -> Self;
    fn acos(self) -> Self;
    fn atan2(self, x: Self) -> Self;
    fn exp(self) -> Self;
    fn exp_m1(self) -> Self;
    fn ln(self) -> Self;
    fn ln_1p(self) -> Self;
    fn sqrt(self) -> Self;
    fn floor(self) -> Self;
    fn abs(self) -> Self;
    fn is_finite(self) -> bool;
    fn is_nan(self) -> bool;
    /// ln I₀e(x) = ln(e^{−x} I₀(x)) for x ≥ 0: accurate to 1e-12 relative in `f64`
    /// ([`crate::bessel::ln_i0e`]), to about 3e-7 in `f32`
    /// ([`crate::bessel::ln_i0e_f32`]).
    fn ln_i0e(self) -> Self;

    #[inline]
    fn max(self, o: Self) -> Self {
        if self >= o || o.is_nan() {
            self
        } else {
            o
        }
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        if self <= o || o.is_nan() {
            self
        } else {
            o
        }
    }
    /// Clamp to `[lo, hi]`; NaN maps to `lo`.
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self.is_nan() {
            lo
        } else {
            self.max(lo).min(hi)
        }
    }
    /// sin with the argument clamped to [−1, 1] first (for rounding just outside).
    #[inline]
    fn safe_asin(self) -> Self {
        self.clamp_to(-Self::ONE, Self::ONE).asin()
    }
    /// sqrt of max(x, 0) (for rounding just below zero).
    #[inline]
    fn safe_sqrt(self) -> Self {
        self.max(Self::ZERO).sqrt()
    }
}

macro_rules! impl_real {
    ($t:ty, $sin:ident, $cos:ident, $asin:ident, $acos:ident, $atan2:ident, $exp:ident,
     $expm1:ident, $ln:ident, $ln1p:ident, $sqrt:ident, $floor:ident, $fabs:ident, $lni0e:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const PI: Self = core::f64::consts::PI as $t;
            const MIN_POSITIVE: Self = <$t>::MIN_POSITIVE;
            const EPSILON: Self = <$t>::EPSILON;
            const MAX: Self = <$t>::MAX;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline]
            fn asin(self) -> Self {
                libm::$asin(self)
            }
            #[inline]
            fn acos(self) -> Self {
                libm::$acos(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline]
            fn exp(self) -> Self {
                libm::$exp(self)
            }
            #[inline]
            fn exp_m1(self) -> Self {
                libm::$expm1(self)
            }
            #[inline]
            fn ln(self) -> Self {
                libm::$ln(self)
            }
            #[inline]
            fn ln_1p(self) -> Self {
                libm::$ln1p(self)
            }
            #[inline]
            fn sqrt(self) -> Self {
                libm::$sqrt(self)
            }
            #[inline]
            fn floor(self) -> Self {
                libm::$floor(self)
            }
            #[inline]
            fn abs(self) -> Self {
                libm::$fabs(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline]
            fn ln_i0e(self) -> Self {
                $lni0e(self)
            }
        }
    };
}

impl_real!(
    f64,
    sin,
    cos,
    asin,
    acos,
    atan2,
    exp,
    expm1,
    log,
    log1p,
    sqrt,
    floor,
    fabs,
    crate::bessel::ln_i0e
);
impl_real!(
    f32,
    sinf,
    cosf,
    asinf,
    acosf,
    atan2f,
    expf,
    expm1f,
    logf,
    log1pf,
    sqrtf,
    floorf,
    fabsf,
    crate::bessel::ln_i0e_f32
);
