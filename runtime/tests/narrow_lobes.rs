//! Sampler against pdf on the shipped deon14 tables, where the R lobe narrows to the stored
//! floor σ = 1e-5 rad at |φ| = π (its width ∝ cos(φ/2)): the |φ| histogram in the cells next
//! to π against the integrated pdf, and ∫ pdf dω at several θi up to 0.3° from the tangent.
//!
//! Integrating such a pdf on a fixed θo grid is biased in those cells (a cone narrower than
//! the grid spacing is either hit or missed at every φ of the cell), so the θo quadrature here
//! adds nodes across every lobe's cone, placed from `lobe_shapes`: the integrals below are of
//! the pdf itself, accurate to about 1e-6.

mod common;

use common::Rng;
use fiberlut::{include_flut, Lut, Material, Query};

use std::f64::consts::{FRAC_PI_2, PI};

static DARK_BROWN: &[u8] = include_flut!("../../luts/default/dark_brown.flut");
static LIGHT_FUR: &[u8] = include_flut!("../../luts/default/light_fur.flut");

/// ∫ pdf(θi, θo, φ) cos θo dθo over [−π/2, π/2] (per radian of φ) by trapezoids on 1001
/// uniform nodes plus 241 nodes across ±12σ of each lobe's cone.
fn phi_marginal(m: &Material, q: &Query, ti: f32, phi: f32) -> f64 {
    let mut nodes: Vec<f64> = (0..=1000)
        .map(|k| -FRAC_PI_2 + k as f64 * PI / 1000.0)
        .collect();
    for s in m.lobe_shapes(q, ti, phi).iter().flatten() {
        let sd = (s.v as f64).sqrt();
        for k in -120..=120 {
            let t = s.theta_cone as f64 + sd * k as f64 * 0.1;
            if t.abs() < FRAC_PI_2 {
                nodes.push(t);
            }
        }
    }
    nodes.sort_by(f64::total_cmp);
    let f = |t: f64| m.pdf(q, ti, t as f32, phi) as f64 * t.cos();
    nodes
        .windows(2)
        .map(|w| 0.5 * (w[1] - w[0]) * (f(w[0]) + f(w[1])))
        .sum()
}

/// ∫ pdf over |φ| ∈ [a, b] and both signs of φ: the midpoint rule on `n` φ cells, exact where
/// the marginal is linear (between the table's φ nodes when the cells nest in them).
fn phi_mass(m: &Material, q: &Query, ti: f32, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    (0..n)
        .map(|k| 2.0 * h * phi_marginal(m, q, ti, (a + (k as f64 + 0.5) * h) as f32))
        .sum()
}

#[test]
fn phi_histogram_next_to_pi_matches_pdf() {
    let lut = Lut::from_bytes(DARK_BROWN).unwrap();
    let m = &lut.materials()[0];
    let q = Query::FULL;
    let ti = 0.2f32;
    let nphi = 64.0; // the table's φ cells: [π − kπ/64, π − (k − 1)π/64]
                     // Cells of |φ|: the last φ cell of the table in four parts (the narrowest cone in the
                     // first), then the two table cells before it.
    let edges = [
        PI,
        PI - PI / 1024.0,
        PI - PI / 256.0,
        PI - PI / 128.0,
        PI - PI / nphi,
        PI - 2.0 * PI / nphi,
        PI - 3.0 * PI / nphi,
    ];
    let n = 1_000_000usize;
    let mut counts = [0u64; 6];
    let mut rng = Rng(0x5eed_0f0f);
    for _ in 0..n {
        let s = m.sample(&q, ti, rng.u3()).unwrap();
        let x = s.phi.abs() as f64;
        if let Some(c) = (0..6).find(|&c| x > edges[c + 1] && x <= edges[c]) {
            counts[c] += 1;
        }
    }
    for c in 0..6 {
        let p = phi_mass(m, &q, ti, edges[c + 1], edges[c], 4);
        let e = p * n as f64;
        let z = (counts[c] as f64 - e) / (e * (1.0 - p)).sqrt();
        eprintln!(
            "|φ| ∈ [{:.5}, {:.5}]: {} samples, pdf {e:.1} ({z:+.2}σ)",
            edges[c + 1],
            edges[c],
            counts[c]
        );
        assert!(
            z.abs() < 4.5,
            "cell {c}: {} vs {e:.1} ({z:+.2}σ)",
            counts[c]
        );
    }
}

#[test]
fn pdf_integrates_to_one_up_to_the_tangent() {
    let q = Query::FULL;
    let near = FRAC_PI_2 as f32 - 0.005; // 89.7°
    for (name, bytes) in [("dark_brown", DARK_BROWN), ("light_fur", LIGHT_FUR)] {
        let lut = Lut::from_bytes(bytes).unwrap();
        let m = &lut.materials()[0];
        for ti in [-near, -1.0, 0.2, 1.4, near] {
            // 128 φ cells nest in the table's 64.
            let total = phi_mass(m, &q, ti, 0.0, PI, 128);
            eprintln!("{name} θi {ti}: ∫ pdf dω = {total:.6}");
            assert!((total - 1.0).abs() < 1e-4, "{name} θi {ti}: {total}");
        }
    }
}
