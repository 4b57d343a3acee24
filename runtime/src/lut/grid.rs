//! Table coordinates: the uniform (warped) axis grids, the multilinear weights of the outer
//! nodes, a query reduced to table coordinates, and the widening of stored values to f32.

use half::f16;

use super::{Material, MAX_CORNERS};
use crate::conventions::wrap_angle;
use crate::format::{Representation, Warp};
use crate::query::Query;
use crate::real::Real;

pub(super) const HALF_PI: f32 = core::f32::consts::FRAC_PI_2;

/// f16 → f32 for finite values, exactly and without branches or tables (the loader rejects
/// non-finite stored values, so the infinity/NaN encodings never reach it). The exponent is
/// rebiased by 127 − 15 = 112 for normal numbers; a subnormal m·2⁻²⁴ (and zero) is formed
/// as (2⁻¹⁴ + m·2⁻²⁴) − 2⁻¹⁴, where both terms are exact f32 and the difference is exact
/// (Sterbenz). Integer and select operations only (about 12 instructions), so it inlines and
/// vectorizes on every target, with or without `std`. `half`'s run-time-detected F16C
/// conversion was measured as the alternative: per value it is an out-of-line call behind a
/// feature check (the old hot path, 2,712 of 4,381 instructions per lobe-form eval in
/// records), and its slice form on the 10-value record pairs saved 0.4% (callgrind,
/// docs/runtime-speed.md).
#[inline(always)]
pub fn widen_f16(h: u16) -> f32 {
    let sign = ((h & 0x8000) as u32) << 16;
    let em = (h & 0x7fff) as u32;
    let normal = (em << 13) + (112 << 23);
    let sub = (f32::from_bits((em << 13) + (113 << 23)) - f32::from_bits(113 << 23)).to_bits();
    // All ones for subnormals and zero (exponent field 0), else all zeros: a bitwise select.
    let is_sub = ((em < 0x0400) as u32).wrapping_neg();
    f32::from_bits((sub & is_sub) | (normal & !is_sub) | sign)
}

/// A stored element type (f16 or f32) and its widening to f32.
pub(super) trait Elem: Copy {
    fn widen(self) -> f32;
}

impl Elem for f16 {
    #[inline(always)]
    fn widen(self) -> f32 {
        widen_f16(self.to_bits())
    }
}

impl Elem for f32 {
    #[inline(always)]
    fn widen(self) -> f32 {
        self
    }
}

/// The material's array as stored in the file (borrowed, never copied).
#[derive(Clone, Copy, Debug)]
pub(super) enum Data<'a> {
    F16(&'a [f16]),
    F32(&'a [f32]),
}

impl Data<'_> {
    /// Element i widened to f32 (cold paths: loading, exports).
    #[inline]
    pub(super) fn get(&self, i: usize) -> f32 {
        match self {
            Data::F16(s) => s[i].widen(),
            Data::F32(s) => s[i],
        }
    }
    /// Element i widened by `half`'s conversion, which also maps the non-finite encodings
    /// (for the loader's checks).
    pub(super) fn get_any(&self, i: usize) -> f32 {
        match self {
            Data::F16(s) => s[i].to_f32(),
            Data::F32(s) => s[i],
        }
    }
    pub(super) fn len(&self) -> usize {
        match self {
            Data::F16(s) => s.len(),
            Data::F32(s) => s.len(),
        }
    }
}

/// A uniform grid in warped coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Grid {
    pub(crate) warp: Warp,
    pub(crate) x0: f32,
    pub(crate) n: usize,
    /// (n − 1) / (x1 − x0), 0 when n = 1.
    pub(crate) scale: f32,
    /// (x1 − x0) / (n − 1), 0 when n = 1.
    pub(crate) step: f32,
    pub(crate) lo: f32,
    pub(crate) hi: f32,
}

impl Grid {
    pub(super) fn new(warp: Warp, lo: f64, hi: f64, n: u32) -> Grid {
        let w = |v: f64| match warp {
            Warp::Linear => v,
            Warp::Sin => libm::sin(v),
        };
        let (x0, x1) = (w(lo), w(hi));
        let n = n as usize;
        let (scale, step) = if n > 1 && x1 > x0 {
            (
                ((n - 1) as f64 / (x1 - x0)) as f32,
                ((x1 - x0) / (n - 1) as f64) as f32,
            )
        } else {
            (0.0, 0.0)
        };
        Grid {
            warp,
            x0: x0 as f32,
            n,
            scale,
            step,
            lo: lo as f32,
            hi: hi as f32,
        }
    }

    /// The warped coordinate of v ∈ [lo, hi] ⊂ [−π/2, π/2]. The sine is the polynomial of
    /// [`super::fast::sin`], which the shader evaluates operation for operation
    /// (`flut_sin_warp` in fiberlut.wgsl): the multilinear weights, and with them the sampler's
    /// choice among the outer nodes, are then the same on the GPU as here.
    #[inline]
    fn warped(&self, v: f32) -> f32 {
        match self.warp {
            Warp::Linear => v,
            Warp::Sin => super::fast::sin(v),
        }
    }

    /// Cell index i ∈ [0, n − 2] and fraction t ∈ [0, 1] of warped coordinate x (clamped;
    /// NaN maps to the first cell).
    #[inline]
    pub(super) fn locate_x(&self, x: f32) -> (usize, f32) {
        if self.n < 2 {
            return (0, 0.0);
        }
        let s = ((x - self.x0) * self.scale).clamp_to(0.0, (self.n - 1) as f32);
        let i = (s as usize).min(self.n - 2);
        (i, (s - i as f32).clamp_to(0.0, 1.0))
    }

    #[inline]
    pub(super) fn locate(&self, v: f32) -> (usize, f32) {
        let v = v.clamp_to(self.lo, self.hi);
        self.locate_x(self.warped(v))
    }
}

/// Multilinear weights over the outer (params…, θi) nodes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Corners {
    pub(super) idx: [u32; MAX_CORNERS],
    pub(super) w: [f32; MAX_CORNERS],
    pub(super) n: usize,
    /// The θi the weights were computed for (after the mirror fold): lobe-form cones are
    /// stored relative to −θi and restored with it.
    pub(super) theta_i: f32,
}

/// A query reduced to table coordinates.
#[derive(Clone, Copy, Debug)]
pub(super) struct Point {
    pub(super) corners: Corners,
    /// θo after the mirror fold (lobe form), sin θo cell (dense form).
    pub(super) theta_o: f32,
    pub(super) xi: usize,
    pub(super) xt: f32,
    /// φ cell and fraction over [0, π].
    pub(super) pj: usize,
    pub(super) pt: f32,
}

impl Material<'_> {
    /// Multilinear weights of the outer nodes around (params, θi).
    #[inline]
    pub(super) fn corners(&self, params: &[f32], theta_i: f32) -> Corners {
        let mut c = Corners {
            idx: [0; MAX_CORNERS],
            w: [0.0; MAX_CORNERS],
            n: 1,
            theta_i,
        };
        if self.n_outer_axes == 1 {
            // θi only (no parameter axes): the two corners directly (the general loop gives
            // the same weights, 1·(1 − t) and 1·t).
            let g = &self.outer[0];
            let (i, t) = g.locate(theta_i);
            if g.n > 1 {
                c.idx[0] = i as u32;
                c.w[0] = 1.0 - t;
                c.idx[1] = i as u32 + 1;
                c.w[1] = t;
                c.n = 2;
            } else {
                c.w[0] = 1.0;
            }
            return c;
        }
        c.w[0] = 1.0;
        for a in 0..self.n_outer_axes {
            let g = &self.outer[a];
            let v = if a + 1 == self.n_outer_axes {
                theta_i
            } else {
                params.get(a).copied().unwrap_or(g.lo)
            };
            let (i, t) = g.locate(v);
            let n = g.n as u32;
            if g.n == 1 {
                continue;
            }
            let m = c.n;
            for k in 0..m {
                let base = c.idx[k] * n + i as u32;
                let w = c.w[k];
                c.idx[k] = base;
                c.w[k] = w * (1.0 - t);
                c.idx[m + k] = base + 1;
                c.w[m + k] = w * t;
            }
            c.n = 2 * m;
        }
        // Single-node axes contribute index 0: idx stays correct because n = 1.
        c
    }

    /// Sanitize and fold a query; `None` for non-finite input.
    #[inline(always)]
    pub(super) fn point(&self, q: &Query, theta_i: f32, theta_o: f32, phi: f32) -> Option<Point> {
        if !(theta_i.is_finite() && theta_o.is_finite() && phi.is_finite()) {
            return None;
        }
        let (mut ti, mut to) = (
            theta_i.clamp_to(-HALF_PI, HALF_PI),
            theta_o.clamp_to(-HALF_PI, HALF_PI),
        );
        if self.mirror && ti < 0.0 {
            ti = -ti;
            to = -to;
        }
        let corners = self.corners(q.params, ti);
        let (pj, pt) = self.phi.locate(wrap_angle(phi).abs());
        let (xi, xt) = if self.repr == Representation::Dense {
            // The polynomial sine the shader evaluates too (θo ∈ [−π/2, π/2]).
            self.theta_o.locate_x(super::fast::sin(to))
        } else {
            (0, 0.0)
        };
        Some(Point {
            corners,
            theta_o: to,
            xi,
            xt,
            pj,
            pt,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widen_f16_is_exact_for_every_finite_value() {
        for bits in 0..=u16::MAX {
            let h = f16::from_bits(bits);
            if !h.is_finite() {
                continue;
            }
            assert_eq!(
                widen_f16(bits).to_bits(),
                h.to_f32().to_bits(),
                "bits {bits:#06x}"
            );
        }
    }
}
