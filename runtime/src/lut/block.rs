//! The lobe form's records of all slots at one node, as one channel-major block: the unit
//! that evaluation interpolates, four lobes at once in SIMD lanes, from the stored array in
//! place or from a widened f32 copy ([`Material::widen`]).

use alloc::vec::Vec;

use super::grid::{Corners, Elem, HALF_PI};
use super::Material;
use crate::real::Real;

/// Channels per record: N (r, g, b), Δ = θcone + θi_node, σ = √v.
pub(super) const CHANNELS: usize = 5;

/// The records of the four slots at one (outer node, φ node): row `ch`, lane `s` is channel
/// `ch` of slot `s`. Grey records repeat their one N in the three colour rows; slots a
/// material does not store are zero. 80 bytes, aligned so that a row is one SIMD load.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub(super) struct Block(pub(super) [[f32; 4]; CHANNELS]);

impl Block {
    /// The mean of lane s's colour channels: N̄, the mean-channel N of [`super::mean3`].
    #[inline(always)]
    pub(super) fn mean(&self, s: usize) -> f32 {
        super::mean3(self.0[0][s], self.0[1][s], self.0[2][s])
    }

    /// Lane s set to the five channels `r`.
    #[inline(always)]
    fn set_lane(&mut self, s: usize, r: [f32; CHANNELS]) {
        for (row, x) in self.0.iter_mut().zip(r) {
            row[s] = x;
        }
    }
}

/// Where a material's blocks come from: the stored array, read and widened in place, or the
/// widened copy. Both interpolate with the same operations per slot, so they agree bit for
/// bit:
///
///   r = Σ_k (w_k (1 − pt) · b(k, pj) + w_k pt · b(k, pj + 1)),
///
/// summed in corner order, then row 3 (Δ = θcone + θi_node) turned into the cone angle
/// θcone = Δ − θi, clamped to [−π/2, π/2]. Row 3 holds the cone's offset from the specular
/// cone −θi (small for every lobe, so f16 keeps it precise); interpolating it and
/// subtracting θi interpolates the cone itself linearly in θi.
pub(super) trait Blocks {
    /// All slots interpolated at (outer corners, φ cell (pj, pt)), slot s in lane s.
    fn interpolate(&self, c: &Corners, pj: usize, pt: f32) -> Block;
    /// Slot s alone interpolated at (outer corners, φ cell (pj, pt)), channels as the rows of
    /// a block.
    fn interpolate_slot(&self, s: usize, c: &Corners, pj: usize, pt: f32) -> [f32; CHANNELS];
    /// N̄ of slot s at outer node k, φ node j (the sampler's piecewise-linear φ density).
    fn mean(&self, s: usize, k: usize, j: usize) -> f32;
}

/// The stored array of a lobe-form material, whose records are laid out per (slot, outer
/// node, φ node), NC colour channels and then Δ, σ.
pub(super) struct Stored<'m, 'd, E: Elem, const NC: usize> {
    pub(super) m: &'m Material<'d>,
    pub(super) data: &'m [E],
}

impl<E: Elem, const NC: usize> Stored<'_, '_, E, NC> {
    #[inline(always)]
    fn start(&self, s: usize, k: usize, j: usize) -> usize {
        ((s * self.m.n_outer + k) * self.m.phi.n + j) * (NC + 2)
    }

    /// One record of slot s at outer node k, φ node j, as a block's five channels.
    fn record(&self, s: usize, k: usize, j: usize) -> [f32; CHANNELS] {
        let i = self.start(s, k, j);
        // One record: one slice, one bounds check.
        let r = &self.data[i..i + NC + 2];
        let n = |ch: usize| r[if NC == 3 { ch } else { 0 }].widen();
        [n(0), n(1), n(2), r[NC].widen(), r[NC + 1].widen()]
    }

    /// The records of slot s at φ nodes j and j + 1, which are adjacent: one slice, one
    /// bounds check, widened as one straight loop of constant length (which the compiler
    /// vectorizes). The first 2 (NC + 2) values are the two records.
    #[inline(always)]
    fn records(&self, s: usize, k: usize, j: usize) -> [f32; 2 * CHANNELS] {
        let i = self.start(s, k, j);
        let src = &self.data[i..i + 2 * (NC + 2)];
        let mut rec = [0.0f32; 2 * CHANNELS];
        for (d, x) in rec.iter_mut().zip(src) {
            *d = x.widen();
        }
        rec
    }
}

impl<E: Elem, const NC: usize> Blocks for Stored<'_, '_, E, NC> {
    #[inline(always)]
    fn interpolate(&self, c: &Corners, pj: usize, pt: f32) -> Block {
        let mut b = Block::default();
        for s in 0..self.m.n_slots {
            b.set_lane(s, self.interpolate_slot(s, c, pj, pt));
        }
        b
    }

    #[inline(always)]
    fn interpolate_slot(&self, s: usize, c: &Corners, pj: usize, pt: f32) -> [f32; CHANNELS] {
        let rl = NC + 2;
        let mut acc = [0.0f32; CHANNELS];
        for k in 0..c.n {
            let w = c.w[k];
            if w == 0.0 {
                continue;
            }
            let rec = self.records(s, c.idx[k] as usize, pj);
            let (w0, w1) = (w * (1.0 - pt), w * pt);
            for ch in 0..rl {
                acc[ch] += w0 * rec[ch] + w1 * rec[rl + ch];
            }
        }
        let mut r = if NC == 3 {
            acc
        } else {
            [acc[0], acc[0], acc[0], acc[1], acc[2]]
        };
        r[3] = cone(r[3], c.theta_i);
        r
    }

    #[inline(always)]
    fn mean(&self, s: usize, k: usize, j: usize) -> f32 {
        let i = self.start(s, k, j);
        if NC == 1 {
            self.data[i].widen()
        } else {
            let x = &self.data[i..i + 3];
            super::mean3(x[0].widen(), x[1].widen(), x[2].widen())
        }
    }
}

/// The widened copy: blocks per (outer node, φ node), φ fastest.
pub(super) struct Widened<'m> {
    pub(super) blocks: &'m [Block],
    pub(super) nphi: usize,
    /// Grey records: N̄ is the one stored N (not the mean of its three copies, which can
    /// differ from it in the last bit).
    pub(super) grey: bool,
}

impl Blocks for Widened<'_> {
    #[inline(always)]
    fn interpolate(&self, c: &Corners, pj: usize, pt: f32) -> Block {
        let mut acc = Block::default();
        for k in 0..c.n {
            let w = c.w[k];
            if w == 0.0 {
                continue;
            }
            let i = c.idx[k] as usize * self.nphi + pj;
            let b = &self.blocks[i..i + 2];
            let (w0, w1) = (w * (1.0 - pt), w * pt);
            for ch in 0..CHANNELS {
                for s in 0..4 {
                    acc.0[ch][s] += w0 * b[0].0[ch][s] + w1 * b[1].0[ch][s];
                }
            }
        }
        for s in 0..4 {
            acc.0[3][s] = cone(acc.0[3][s], c.theta_i);
        }
        acc
    }

    /// All four lanes as one SIMD interpolation, then lane s: fewer instructions than
    /// gathering the lane first.
    #[inline(always)]
    fn interpolate_slot(&self, s: usize, c: &Corners, pj: usize, pt: f32) -> [f32; CHANNELS] {
        self.interpolate(c, pj, pt).0.map(|row| row[s])
    }

    #[inline(always)]
    fn mean(&self, s: usize, k: usize, j: usize) -> f32 {
        let b = &self.blocks[k * self.nphi + j];
        if self.grey {
            b.0[0][s]
        } else {
            b.mean(s)
        }
    }
}

impl Material<'_> {
    /// The blocks of every (outer node, φ node) from the stored array (exact: f16 → f32 is).
    pub(super) fn widened_blocks<E: Elem, const NC: usize>(&self, data: &[E]) -> Vec<Block> {
        let src = Stored::<E, NC> { m: self, data };
        let nphi = self.phi.n;
        let mut out = Vec::with_capacity(self.n_outer * nphi);
        for k in 0..self.n_outer {
            for j in 0..nphi {
                let mut b = Block::default();
                for s in 0..self.n_slots {
                    b.set_lane(s, src.record(s, k, j));
                }
                out.push(b);
            }
        }
        out
    }
}

/// The cone angle θcone from the interpolated Δ = θcone + θi_node at θi, kept on the sphere.
#[inline(always)]
fn cone(delta: f32, theta_i: f32) -> f32 {
    (delta - theta_i).clamp_to(-HALF_PI, HALF_PI)
}
