//! The dense form: S_p stored per (outer node, sin θo node, φ node), interpolated
//! bilinearly in (sin θo, φ) inside a node and mixed over the outer nodes; sampled exactly
//! from the chosen node's piecewise-bilinear S̄ ([`PiecewiseBilinear2D`]).

use super::grid::{Elem, Point};
use super::{mean3, Material};
use crate::conventions::Rgb;
use crate::distrib::PiecewiseBilinear2D;
use crate::query::{Eval, Lod};
use crate::real::Real;

const PI: f32 = core::f32::consts::PI;

impl Material<'_> {
    /// S of slot s at a point, RGB (grey records repeat their one channel).
    #[inline(always)]
    fn dense_value<E: Elem, const NC: usize>(&self, data: &[E], s: usize, p: &Point) -> Rgb {
        let (nx, nphi) = (self.theta_o.n, self.phi.n);
        let c = &p.corners;
        let mut r = [0.0f32; 3];
        let w00 = (1.0 - p.xt) * (1.0 - p.pt);
        let w01 = (1.0 - p.xt) * p.pt;
        let w10 = p.xt * (1.0 - p.pt);
        let w11 = p.xt * p.pt;
        for k in 0..c.n {
            let w = c.w[k];
            if w == 0.0 {
                continue;
            }
            let b0 = (((s * self.n_outer + c.idx[k] as usize) * nx + p.xi) * nphi + p.pj) * NC;
            let b1 = b0 + nphi * NC;
            // Two rows of two adjacent records: two slices, two bounds checks.
            let (r0, r1) = (&data[b0..b0 + 2 * NC], &data[b1..b1 + 2 * NC]);
            for ch in 0..NC {
                r[ch] += w
                    * (w00 * r0[ch].widen()
                        + w01 * r0[NC + ch].widen()
                        + w10 * r1[ch].widen()
                        + w11 * r1[NC + ch].widen());
            }
        }
        if NC == 1 {
            r[1] = r[0];
            r[2] = r[0];
        }
        Rgb(r)
    }

    /// S and the sampling density at a point of a dense table.
    #[inline(always)]
    pub(super) fn eval_dense<E: Elem, const NC: usize>(
        &self,
        data: &[E],
        lod: &Lod,
        p: &Point,
    ) -> (Eval, f32) {
        let mut e = Eval::default();
        let mut dropped = Rgb::zero();
        let mut kept_mean = 0.0f32;
        for s in 0..self.n_slots {
            let lobe = self.slot_lobe[s];
            if !lod.lobes.contains(lobe) {
                dropped += self.slot_albedo(s, &p.corners);
                continue;
            }
            let v = self.dense_value::<E, NC>(data, s, p);
            kept_mean += v.mean();
            e.lobes[lobe.index()] = v;
            e.total += v;
        }
        self.finish(e, dropped, kept_mean, self.total_weight(&p.corners))
    }

    /// sin θo from the piecewise-linear marginal, then |φ| from the conditional.
    /// Returns (|φ|, θo).
    #[inline(always)]
    pub(super) fn sample_dense<E: Elem, const NC: usize>(
        &self,
        data: &[E],
        sk: usize,
        ux: f32,
        uphi: f32,
    ) -> (f32, f32) {
        let (nx, nphi) = (self.theta_o.n, self.phi.n);
        let xcdf = &self.xcdf[sk * nx..(sk + 1) * nx];
        let rows = &self.cdf[sk * nx * nphi..(sk + 1) * nx * nphi];
        let recs = &data[sk * nx * nphi * NC..(sk + 1) * nx * nphi * NC];
        let mean = |r: usize| {
            if NC == 1 {
                recs[r].widen()
            } else {
                let x = &recs[r..r + 3];
                mean3(x[0].widen(), x[1].widen(), x[2].widen())
            }
        };
        let d = PiecewiseBilinear2D {
            nx,
            ny: nphi,
            x0: self.theta_o.x0,
            hx: self.theta_o.step,
            hy: self.phi.step,
            f: |i: usize, j: usize| mean((i * nphi + j) * NC),
            cum: |i: usize, j: usize| rows[i * nphi + j],
            xcum: |i: usize| xcdf[i],
        };
        let (x, y) = d.sample(ux, uphi);
        // Rounding can step just outside the axes; the clamps put the sample back on them.
        let x = x.clamp_to(-1.0, 1.0);
        (y.clamp_to(0.0, PI), super::fast::asin(x))
    }
}
