//! Gauss–Legendre quadrature.

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1], computed by Newton's
/// iteration on the Legendre polynomial P_n from the Tricomi initial guesses
/// (Numerical Recipes §4.6). Exact for polynomials of degree ≤ 2n − 1.
#[derive(Clone, Debug)]
pub struct GaussLegendre {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    pub fn new(n: usize) -> GaussLegendre {
        let n = n.max(1);
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            let mut x = (core::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                // Recurrence (k+1) P_{k+1} = (2k+1) x P_k − k P_{k−1}.
                let (mut p0, mut p1) = (1.0, x);
                for k in 1..n {
                    let kf = k as f64;
                    let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
                    p0 = p1;
                    p1 = p2;
                }
                let (pn, pn1) = if n == 1 { (x, 1.0) } else { (p1, p0) };
                dp = nf * (x * pn - pn1) / (x * x - 1.0);
                let dx = pn / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            if n == 1 {
                x = 0.0;
                dp = 1.0;
            }
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        GaussLegendre { nodes, weights }
    }

    /// ∫_a^b f(x) dx.
    pub fn integrate(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| w * f(m + h * x))
            .sum::<f64>()
            * h
    }

    /// The rule's nodes and weights mapped to [a, b].
    pub fn mapped(&self, a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(move |(x, w)| (m + h * x, w * h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_polynomials() {
        for n in [1, 2, 5, 16, 64, 140] {
            let g = GaussLegendre::new(n);
            let s: f64 = g.weights.iter().sum();
            assert!((s - 2.0).abs() < 1e-13, "n={n}");
            let deg = 2 * n - 1;
            let v = g.integrate(0.0, 1.0, |x| x.powi(deg as i32));
            assert!((v - 1.0 / (deg as f64 + 1.0)).abs() < 1e-13, "n={n}: {v}");
        }
    }
}

/// Gauss–Kronrod 7–15 nodes (positive half, the rest by symmetry) and weights
/// (Piessens et al., QUADPACK `qk15`).
const GK15_X: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const GK15_WK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss 7-point weights for the odd-indexed Kronrod nodes (1, 3, 5) and the centre.
const GK15_WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One Gauss–Kronrod 15-point panel of a vector integrand: (Kronrod estimate, |K − G| error).
fn gk15<const N: usize>(f: &mut impl FnMut(f64) -> [f64; N], a: f64, b: f64) -> ([f64; N], f64) {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut k = [0.0; N];
    let mut g = [0.0; N];
    let fc = f(c);
    for n in 0..N {
        k[n] = GK15_WK[7] * fc[n];
        g[n] = GK15_WG[3] * fc[n];
    }
    for (j, &x) in GK15_X.iter().take(7).enumerate() {
        let (f1, f2) = (f(c - h * x), f(c + h * x));
        for n in 0..N {
            let s = f1[n] + f2[n];
            k[n] += GK15_WK[j] * s;
            if j % 2 == 1 {
                g[n] += GK15_WG[j / 2] * s;
            }
        }
    }
    let mut err = 0.0f64;
    for n in 0..N {
        k[n] *= h;
        g[n] *= h;
        err = err.max((k[n] - g[n]).abs());
    }
    (k, err)
}

/// Adaptive Gauss–Kronrod (7–15) integral of a vector-valued integrand over [a, b], started
/// from `initial` equal panels (so that narrow features are not missed by the first
/// estimate) and bisecting the panel with the largest error until the total error estimate
/// is below `abs_tol + rel_tol·max|∫f|` or `max_panels` is reached.
///
/// The result is deterministic: panels are processed in a fixed order.
pub fn adaptive_gk15<const N: usize>(
    mut f: impl FnMut(f64) -> [f64; N],
    a: f64,
    b: f64,
    initial: usize,
    abs_tol: f64,
    rel_tol: f64,
    max_panels: usize,
) -> [f64; N] {
    let initial = initial.max(1);
    let dx = (b - a) / initial as f64;
    let mut panels: Vec<(f64, f64, [f64; N], f64)> = (0..initial)
        .map(|i| {
            let (lo, hi) = (
                a + i as f64 * dx,
                if i + 1 == initial {
                    b
                } else {
                    a + (i + 1) as f64 * dx
                },
            );
            let (v, e) = gk15(&mut f, lo, hi);
            (lo, hi, v, e)
        })
        .collect();
    loop {
        let mut total = [0.0; N];
        let mut err = 0.0;
        let mut worst = 0;
        for (i, p) in panels.iter().enumerate() {
            for n in 0..N {
                total[n] += p.2[n];
            }
            err += p.3;
            if p.3 > panels[worst].3 {
                worst = i;
            }
        }
        let scale = total.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if err <= abs_tol + rel_tol * scale || panels.len() >= max_panels {
            return total;
        }
        let (lo, hi, _, _) = panels[worst];
        let mid = 0.5 * (lo + hi);
        let (v1, e1) = gk15(&mut f, lo, mid);
        let (v2, e2) = gk15(&mut f, mid, hi);
        panels[worst] = (lo, mid, v1, e1);
        panels.push((mid, hi, v2, e2));
    }
}

#[cfg(test)]
mod adaptive_tests {
    use super::*;

    #[test]
    fn resolves_a_narrow_peak() {
        // ∫ exp(−(x − 0.3)²/(2σ²)) over [−2, 2] with σ = 1e-3.
        let s = 1e-3;
        let v = adaptive_gk15(
            |x| [(-(x - 0.3f64).powi(2) / (2.0 * s * s)).exp(), 1.0],
            -2.0,
            2.0,
            8,
            1e-14,
            1e-12,
            4000,
        );
        let exact = s * (2.0 * core::f64::consts::PI).sqrt();
        assert!((v[0] - exact).abs() < 1e-12, "{} vs {exact}", v[0]);
        assert!((v[1] - 4.0).abs() < 1e-12);
    }
}
