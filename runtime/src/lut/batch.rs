//! The batch API: eval, pdf and sample over slices of queries in structure-of-arrays form,
//! for renderers that shade in packets. Every result is bit-identical to the single-query
//! call with the same inputs (the same functions on the same values, in the same order;
//! Rust never contracts a·b + c into a fused multiply-add, and SIMD lanes round like
//! scalars). The speed comes from doing the per-material dispatch once per batch and from
//! evaluating M_c for a block of queries as one fixed-width loop per lobe, which the
//! compiler vectorizes.

use super::block::Block;
use super::grid::{Elem, Point};
use super::lobe::mc;
use super::{dispatch, fast, with_blocks, Material};
use crate::conventions::Rgb;
use crate::format::Representation;
use crate::query::{Eval, Lod, Query, Sample};

/// Queries per block of the lobe-form evaluation.
const BLOCK: usize = 8;

/// SoA angles of a batch: entry k is the query (θi[k], θo[k], φ[k]).
#[derive(Clone, Copy, Debug)]
pub struct Directions<'a> {
    pub theta_i: &'a [f32],
    pub theta_o: &'a [f32],
    pub phi: &'a [f32],
}

impl Directions<'_> {
    fn len(&self) -> usize {
        self.theta_i
            .len()
            .min(self.theta_o.len())
            .min(self.phi.len())
    }
}

impl Material<'_> {
    /// [`Material::eval`]`(q, θi[k], θo[k], φ[k]).total` into `out[k]` for every k below the
    /// shortest of the four slices; returns that count (entries past it are untouched).
    pub fn eval_batch(&self, q: &Query, d: Directions, out: &mut [Rgb]) -> usize {
        let n = d.len().min(out.len());
        self.batch(q, d, n, |k, e, _| out[k] = e.total);
        n
    }

    /// [`Material::pdf`]`(q, θi[k], θo[k], φ[k])` into `out[k]`, as [`Material::eval_batch`].
    pub fn pdf_batch(&self, q: &Query, d: Directions, out: &mut [f32]) -> usize {
        let n = d.len().min(out.len());
        self.batch(q, d, n, |k, _, pdf| out[k] = pdf);
        n
    }

    /// [`Material::sample`]`(q, θi[k], [u0[k], u1[k], u2[k]])` into `out[k]` for every k
    /// below the shortest slice; returns that count.
    pub fn sample_batch(
        &self,
        q: &Query,
        theta_i: &[f32],
        u: [&[f32]; 3],
        out: &mut [Option<Sample>],
    ) -> usize {
        let n = theta_i
            .len()
            .min(u[0].len())
            .min(u[1].len())
            .min(u[2].len())
            .min(out.len());
        dispatch!(self, sample_batch_in, q, theta_i, u, &mut out[..n]);
        n
    }

    fn sample_batch_in<E: Elem, const NC: usize>(
        &self,
        data: &[E],
        q: &Query,
        theta_i: &[f32],
        u: [&[f32]; 3],
        out: &mut [Option<Sample>],
    ) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.sample_in::<E, NC>(data, q, theta_i[k], [u[0][k], u[1][k], u[2][k]]);
        }
    }

    fn batch(&self, q: &Query, d: Directions, n: usize, f: impl FnMut(usize, &Eval, f32)) {
        dispatch!(self, batch_in, q, d, n, f)
    }

    #[inline(always)]
    fn batch_in<E: Elem, const NC: usize>(
        &self,
        data: &[E],
        q: &Query,
        d: Directions,
        n: usize,
        mut f: impl FnMut(usize, &Eval, f32),
    ) {
        if self.repr == Representation::Dense {
            for k in 0..n {
                match self.point(q, d.theta_i[k], d.theta_o[k], d.phi[k]) {
                    Some(p) => {
                        let (e, pdf) = self.eval_dense::<E, NC>(data, &q.lod, &p);
                        f(k, &e, pdf)
                    }
                    None => f(k, &Eval::default(), 0.0),
                }
            }
            return;
        }
        let mut start = 0;
        while start < n {
            let len = BLOCK.min(n - start);
            self.lobe_block::<E, NC>(data, &q.lod, q, d, start, len, &mut f);
            start += len;
        }
    }

    /// One block of lobe-form queries: records per query, then M_c per lobe over the block
    /// (fixed width, vectorized), then the per-query sums of [`Material::accumulate_lobe`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn lobe_block<E: Elem, const NC: usize>(
        &self,
        data: &[E],
        lod: &Lod,
        q: &Query,
        d: Directions,
        start: usize,
        len: usize,
        f: &mut impl FnMut(usize, &Eval, f32),
    ) {
        let mut pts: [Option<Point>; BLOCK] = [None; BLOCK];
        let mut recs = [Block::default(); BLOCK];
        // Lanes without a valid query keep θ = 0, v = 0: evaluated, finite, never used.
        let mut to = [0.0f32; BLOCK];
        let mut tc = [[0.0f32; BLOCK]; 4];
        let mut var = [[0.0f32; BLOCK]; 4];
        for i in 0..len {
            let k = start + i;
            if let Some(p) = self.point(q, d.theta_i[k], d.theta_o[k], d.phi[k]) {
                let (r, c, v) =
                    with_blocks!(self, data, E, NC, |src| self.lobe_inputs(src, lod, &p));
                recs[i] = r;
                to[i] = p.theta_o;
                for s in 0..4 {
                    tc[s][i] = c[s];
                    var[s][i] = v[s];
                }
                pts[i] = Some(p);
            }
        }
        let mut cos_o = [0.0f32; BLOCK];
        for i in 0..BLOCK {
            cos_o[i] = fast::cos(to[i]).max(0.0);
        }
        let mut m = [[0.0f32; 4]; BLOCK];
        for s in 0..4 {
            let mut ms = [0.0f32; BLOCK];
            for i in 0..BLOCK {
                ms[i] = mc(to[i], cos_o[i], tc[s][i], var[s][i]);
            }
            for i in 0..BLOCK {
                m[i][s] = ms[i];
            }
        }
        for i in 0..len {
            match &pts[i] {
                Some(p) => {
                    let (e, pdf) = self.accumulate_lobe(lod, &p.corners, &recs[i], &m[i]);
                    f(start + i, &e, pdf)
                }
                None => f(start + i, &Eval::default(), 0.0),
            }
        }
    }
}
