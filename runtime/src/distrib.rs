//! Piecewise-linear distributions on uniform grids, each with sample, pdf and invert side by
//! side: [`Linear`] (one linear segment), [`PiecewiseLinear1D`] (nodes f_0 … f_{n−1} with
//! spacing h and their cumulative trapezoid integrals) and [`PiecewiseBilinear2D`] (rows of
//! such distributions blended linearly in the outer coordinate, sampled marginal first).
//!
//! The tables themselves live elsewhere (the file's f16/f32 records and the loader's CDFs);
//! these types are views given by accessor closures, so the same code serves every storage.
//! All densities are of the *unnormalized* piecewise-linear function divided by its integral.
//! Every inverse CDF maps [0, 1] into the support; zero-mass segments are never chosen.

use crate::real::Real;

/// The density p(t) = ((1 − t)a + tb) / ((a + b)/2) on [0, 1], a, b ≥ 0 (uniform when
/// a + b = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linear {
    pub a: f32,
    pub b: f32,
}

impl Linear {
    /// Inverse CDF: the root t ∈ [0, 1] of a t + (b − a) t²/2 = u (a + b)/2, written as
    /// t = u(a + b) / (a + √((1 − u)a² + u b²)) so that it has no cancellation.
    #[inline]
    pub fn sample(self, u: f32) -> f32 {
        let (a, b) = (self.a, self.b);
        if a == b || !(a + b > 0.0) {
            return u;
        }
        let d = a + (a * a * (1.0 - u) + b * b * u).safe_sqrt();
        if !(d > 0.0) {
            return u;
        }
        (u * (a + b) / d).clamp_to(0.0, 1.0)
    }

    /// p(t) for t ∈ [0, 1].
    #[inline]
    pub fn pdf(self, t: f32) -> f32 {
        let (a, b) = (self.a, self.b);
        if !(a + b > 0.0) {
            return 1.0;
        }
        ((1.0 - t) * a + t * b) / (0.5 * (a + b))
    }

    /// CDF: u(t) = (a t + (b − a) t²/2) / ((a + b)/2), the inverse of [`Linear::sample`].
    #[inline]
    pub fn invert(self, t: f32) -> f32 {
        let (a, b) = (self.a, self.b);
        if !(a + b > 0.0) {
            return t;
        }
        ((a * t + 0.5 * (b - a) * t * t) / (0.5 * (a + b))).clamp_to(0.0, 1.0)
    }
}

/// Find the segment i ∈ [0, n − 2] of a cumulative table cum(0) = 0 ≤ … ≤ cum(n − 1) that
/// holds `target`, with positive mass, and the position of `target` inside it in [0, 1].
#[inline]
pub fn search(n: usize, cum: impl Fn(usize) -> f32, target: f32) -> (usize, f32) {
    let (mut lo, mut hi) = (0usize, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if cum(mid) <= target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut i = lo;
    while i > 0 && cum(i + 1) <= cum(i) {
        i -= 1;
    }
    let (a, b) = (cum(i), cum(i + 1));
    let u = if b > a {
        ((target - a) / (b - a)).clamp_to(0.0, 1.0)
    } else {
        0.5
    };
    (i, u)
}

/// A piecewise-linear density on [0, (n − 1)h] with node values f(j) ≥ 0 and cumulative
/// integrals cum(j) = ∫₀^{jh} f (trapezoids, cum(0) = 0): p(x) = f(x) / cum(n − 1).
pub struct PiecewiseLinear1D<F, C> {
    pub n: usize,
    /// Node spacing h.
    pub h: f32,
    pub f: F,
    pub cum: C,
}

impl<F: Fn(usize) -> f32, C: Fn(usize) -> f32> PiecewiseLinear1D<F, C> {
    /// The integral cum(n − 1).
    #[inline]
    pub fn integral(&self) -> f32 {
        (self.cum)(self.n - 1)
    }

    /// x with density p, from u ∈ [0, 1]: the segment by the CDF, then the linear density
    /// inside it exactly ([`Linear::sample`]). Returns (segment j, fraction t, x = (j + t)h).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        let (j, uj) = search(self.n, &self.cum, u * self.integral());
        let t = Linear {
            a: (self.f)(j),
            b: (self.f)(j + 1),
        }
        .sample(uj);
        (j, t, (j as f32 + t) * self.h)
    }

    /// p(x) for x ∈ [0, (n − 1)h] (0 outside or when the integral is 0).
    pub fn pdf(&self, x: f32) -> f32 {
        let total = self.integral();
        if !(total > 0.0) || !(x >= 0.0) || x > (self.n - 1) as f32 * self.h {
            return 0.0;
        }
        let s = x / self.h;
        let j = (s as usize).min(self.n - 2);
        let t = s - j as f32;
        ((1.0 - t) * (self.f)(j) + t * (self.f)(j + 1)) / total
    }

    /// The CDF at x, the inverse of [`PiecewiseLinear1D::sample`].
    pub fn invert(&self, x: f32) -> f32 {
        let total = self.integral();
        if !(total > 0.0) {
            return 0.0;
        }
        let s = (x / self.h).clamp_to(0.0, (self.n - 1) as f32);
        let j = (s as usize).min(self.n - 2);
        let t = s - j as f32;
        let (a, b) = ((self.f)(j), (self.f)(j + 1));
        let seg = (self.cum)(j + 1) - (self.cum)(j);
        let inside = Linear { a, b }.invert(t) * seg;
        (((self.cum)(j) + inside) / total).clamp_to(0.0, 1.0)
    }
}

/// A piecewise-bilinear density on [x0, x0 + (nx − 1)hx] × [0, (ny − 1)hy]: node values
/// f(i, j), per-row cumulative integrals cum(i, j) over y as in [`PiecewiseLinear1D`], and
/// the marginal cumulative xcum(i) = ∫ over x up to row i of the row integrals cum(i, ny − 1)
/// (trapezoids, exact for bilinear patches). Sampling draws x from the piecewise-linear
/// marginal, then y from the conditional, the linear blend of the two neighbouring rows.
pub struct PiecewiseBilinear2D<F, C, X> {
    pub nx: usize,
    pub ny: usize,
    pub x0: f32,
    pub hx: f32,
    pub hy: f32,
    pub f: F,
    pub cum: C,
    pub xcum: X,
}

impl<F, C, X> PiecewiseBilinear2D<F, C, X>
where
    F: Fn(usize, usize) -> f32,
    C: Fn(usize, usize) -> f32,
    X: Fn(usize) -> f32,
{
    /// (x, y) with the bilinear density from (u_x, u_y) ∈ [0, 1]²: the marginal in x, then
    /// the conditional in y. Returns (x, y).
    #[inline]
    pub fn sample(&self, ux: f32, uy: f32) -> (f32, f32) {
        let (nx, ny) = (self.nx, self.ny);
        let (i, ui) = search(nx, &self.xcum, ux * (self.xcum)(nx - 1));
        let tx = Linear {
            a: (self.cum)(i, ny - 1),
            b: (self.cum)(i + 1, ny - 1),
        }
        .sample(ui);
        let x = self.x0 + (i as f32 + tx) * self.hx;
        let row = PiecewiseLinear1D {
            n: ny,
            h: self.hy,
            f: |j| (1.0 - tx) * (self.f)(i, j) + tx * (self.f)(i + 1, j),
            cum: |j| (1.0 - tx) * (self.cum)(i, j) + tx * (self.cum)(i + 1, j),
        };
        let (_, _, y) = row.sample(uy);
        (x, y)
    }

    /// The density at (x, y) (0 outside or when the integral is 0).
    pub fn pdf(&self, x: f32, y: f32) -> f32 {
        let total = (self.xcum)(self.nx - 1);
        let xmax = (self.nx - 1) as f32 * self.hx;
        let ymax = (self.ny - 1) as f32 * self.hy;
        let sx = x - self.x0;
        if !(total > 0.0 && sx >= 0.0 && sx <= xmax && y >= 0.0 && y <= ymax) {
            return 0.0;
        }
        let (sx, sy) = (sx / self.hx, y / self.hy);
        let (i, j) = (
            (sx as usize).min(self.nx - 2),
            (sy as usize).min(self.ny - 2),
        );
        let (tx, ty) = (sx - i as f32, sy - j as f32);
        let f = |i, j| (self.f)(i, j);
        ((1.0 - tx) * ((1.0 - ty) * f(i, j) + ty * f(i, j + 1))
            + tx * ((1.0 - ty) * f(i + 1, j) + ty * f(i + 1, j + 1)))
            / total
    }

    /// The (u_x, u_y) that [`PiecewiseBilinear2D::sample`] maps to (x, y).
    pub fn invert(&self, x: f32, y: f32) -> (f32, f32) {
        let (nx, ny) = (self.nx, self.ny);
        let marginal = PiecewiseLinear1D {
            n: nx,
            h: self.hx,
            f: |i| (self.cum)(i, ny - 1),
            cum: &self.xcum,
        };
        let ux = marginal.invert(x - self.x0);
        let sx = ((x - self.x0) / self.hx).clamp_to(0.0, (nx - 1) as f32);
        let i = (sx as usize).min(nx - 2);
        let tx = Linear {
            a: (self.cum)(i, ny - 1),
            b: (self.cum)(i + 1, ny - 1),
        }
        .sample(marginal_fraction(&marginal, i, ux));
        let row = PiecewiseLinear1D {
            n: ny,
            h: self.hy,
            f: |j| (1.0 - tx) * (self.f)(i, j) + tx * (self.f)(i + 1, j),
            cum: |j| (1.0 - tx) * (self.cum)(i, j) + tx * (self.cum)(i + 1, j),
        };
        (ux, row.invert(y))
    }
}

/// The fraction inside segment i of the cumulative position u · integral (the `u` that
/// [`search`] would return for segment i).
fn marginal_fraction<F, C>(d: &PiecewiseLinear1D<F, C>, i: usize, u: f32) -> f32
where
    F: Fn(usize) -> f32,
    C: Fn(usize) -> f32,
{
    let (a, b) = ((d.cum)(i), (d.cum)(i + 1));
    if b > a {
        ((u * d.integral() - a) / (b - a)).clamp_to(0.0, 1.0)
    } else {
        0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec::Vec;

    /// Nodes and trapezoid cumulative integrals of a test function.
    fn table(n: usize, h: f32, f: impl Fn(f32) -> f32) -> (Vec<f32>, Vec<f32>) {
        let v: Vec<f32> = (0..n).map(|j| f(j as f32 * h)).collect();
        let mut c = alloc::vec![0.0f32];
        for j in 0..n - 1 {
            let last = c[j];
            c.push(last + 0.5 * h * (v[j] + v[j + 1]));
        }
        (v, c)
    }

    #[test]
    fn linear_sample_inverts_cdf_and_pdf_integrates() {
        for (a, b) in [
            (1.0f32, 1.0f32),
            (0.0, 2.0),
            (3.0, 0.5),
            (0.0, 0.0),
            (1e-6, 5.0),
        ] {
            let d = Linear { a, b };
            let mut integral = 0.0;
            for k in 0..=1000 {
                let u = k as f32 / 1000.0;
                let t = d.sample(u);
                assert!((0.0..=1.0).contains(&t));
                assert!((d.invert(t) - u).abs() < 2e-5, "a {a} b {b} u {u}");
                let w = if k == 0 || k == 1000 { 0.5 } else { 1.0 };
                integral += w * d.pdf(u) / 1000.0;
            }
            assert!((integral - 1.0).abs() < 1e-4, "a {a} b {b}: {integral}");
        }
    }

    #[test]
    fn piecewise_linear_1d_round_trip_and_density() {
        let h = 0.1;
        // Zero mass in the first two segments and a kink: exercises the zero-mass skip.
        let (v, c) = table(33, h, |x| (x - 0.2).max(0.0) * (2.0 + (7.0 * x).sin()));
        let d = PiecewiseLinear1D {
            n: 33,
            h,
            f: |j| v[j],
            cum: |j| c[j],
        };
        for k in 0..=400 {
            let u = k as f32 / 400.0;
            let (j, t, x) = d.sample(u);
            assert!(j < 32 && (0.0..=1.0).contains(&t));
            assert!(x >= 0.2 - 1e-6, "sampled zero-density region at u {u}: {x}");
            assert!((d.invert(x) - u).abs() < 1e-4, "u {u} x {x}");
        }
        // pdf = derivative of the CDF.
        for k in 1..319 {
            let x = k as f32 * 0.01 + 0.005;
            let e = 1e-3;
            let num = (d.invert(x + e) - d.invert(x - e)) / (2.0 * e);
            assert!((num - d.pdf(x)).abs() < 2e-2 * d.pdf(x).max(0.1), "x {x}");
        }
        assert_eq!(d.pdf(-0.1), 0.0);
        assert_eq!(d.pdf(3.3), 0.0);
    }

    #[test]
    fn piecewise_bilinear_2d_round_trip_and_density() {
        let (nx, ny, hx, hy, x0) = (9usize, 17usize, 0.25f32, 0.2f32, -1.0f32);
        let g = |x: f32, y: f32| (1.2 - x * x) * (1.0 + y) + 0.3 * (x * y).sin().abs();
        let f: Vec<f32> = (0..nx * ny)
            .map(|k| g(x0 + (k / ny) as f32 * hx, (k % ny) as f32 * hy))
            .collect();
        let mut cum = Vec::new();
        let mut xcum = Vec::new();
        let mut prev = 0.0f32;
        let mut acc = 0.0f32;
        for i in 0..nx {
            let (_, c) = table(ny, hy, |y| g(x0 + i as f32 * hx, y));
            let row = c[ny - 1];
            if i > 0 {
                acc += 0.5 * hx * (prev + row);
            }
            xcum.push(acc);
            prev = row;
            cum.extend(c);
        }
        let d = PiecewiseBilinear2D {
            nx,
            ny,
            x0,
            hx,
            hy,
            f: |i, j| f[i * ny + j],
            cum: |i, j| cum[i * ny + j],
            xcum: |i| xcum[i],
        };
        let mut integral = 0.0f64;
        for a in 0..200 {
            for b in 0..200 {
                let (x, y) = (x0 + (a as f32 + 0.5) * 0.01, (b as f32 + 0.5) * 0.016);
                integral += d.pdf(x, y) as f64 * 0.01 * 0.016;
            }
        }
        assert!((integral - 1.0).abs() < 2e-3, "{integral}");
        for a in 1..20 {
            for b in 1..20 {
                let (ux, uy) = (a as f32 / 20.0, b as f32 / 20.0);
                let (x, y) = d.sample(ux, uy);
                let (vx, vy) = d.invert(x, y);
                assert!(
                    (vx - ux).abs() < 1e-4 && (vy - uy).abs() < 1e-4,
                    "{ux},{uy}"
                );
            }
        }
    }
}
