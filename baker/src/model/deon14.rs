//! `deon14`: the non-separable fiber scattering model of d'Eon, Marschner and Hanika
//! (SIGGRAPH 2014 talk, "A Fiber Scattering Model with Non-Separable Lobes"), as
//! reconstructed in docs/theory.md §2.5 and derived in docs/models.md (section `deon14`).
//!
//! Every lobe p ∈ {R, TT, TRT, res} has the form (energy form, docs/conventions.md)
//!
//!   S_p(θi, θo, φ) = N_p(θi, φ) · M_c(θo | θcone_p(θi, φ), v_p(θi, φ)),
//!
//! with d'Eon's cone-form longitudinal lobe M_c ([`fiberlut::longitudinal::mc`]), normalized
//! in θo for every (θi, φ). So the albedo of lobe p is exactly ∫ N_p dφ, and the per-lobe
//! triples ([`LobeParams`]) are all a table needs to store.
//!
//! * **R**: the published closed forms, θcone_R = −arcsin(sin θi − 2 sin a (cos(φ/2) cos a
//!   cos θi + sin a sin θi)) with a = −alpha (docs/conventions.md: positive alpha leans the scale
//!   normals toward the root), and √v_R = √2 β cos(φ/2), floored (see [`v_floor`]).
//! * **TT, TRT**: first-order normal-perturbation analysis (docs/models.md "TT and TRT: cone and variance"): for each
//!   offset h, the exit cone θ_k(h) and variance v_k(h) of the linearized specular chain,
//!   mixed over h with the rough azimuthal weights w(h) = A_p(h) D(φ − Φ_p(h)).
//! * **N_p** (p ≤ 2): ½ ∫ A_p(h) D(φ − Φ_p(h); σ_p(h)) dh, D a wrapped Gaussian whose width
//!   σ_p(h) is the first-order azimuthal deflection of the chain by the in-plane microfacet
//!   slopes (variance β²/2 per interface).
//! * **res** (p ≥ 3): the closed-form residual attenuation, spread uniformly in φ, around the
//!   first-order cone of the p = 3 chain. At σa = 0 the lobes sum to an albedo of exactly 1.
//!
//! The h-integral runs over the incidence angle γi = arcsin h with the midpoint rule
//! ([`Deon14Options`]); the per-θi node data are cached per thread, so repeated evaluations
//! at one θi (quadratures, table rows) cost one pass over the nodes per φ.

use core::f64::consts::{FRAC_PI_2, PI};
use std::cell::RefCell;
use std::rc::Rc;

use crate::FiberParams;
use fiberlut::longitudinal;
use fiberlut::{wrap_angle, Angles, InvalidInput, Rgb};

use super::{FiberModel, LobeAlbedo, Scattering};
use crate::physics::attenuation::attenuations;
use crate::physics::azimuthal::wrapped_gaussian;
use crate::physics::geometry::Entry;

pub use super::LobeParams;

/// Resolution of the h-integral: the midpoint rule in γi = arcsin h ∈ [−π/2, π/2].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Deon14Options {
    /// Number of equally spaced nodes in γi.
    pub nodes: usize,
}

impl Default for Deon14Options {
    /// 256 nodes: measured error in docs/models.md (deon14, "Numerics") and in the ignored
    /// test `measure_node_error`.
    fn default() -> Self {
        Deon14Options { nodes: 256 }
    }
}

/// Floor of every lobe variance, radians²: max((1e-5 β)², `longitudinal::V_MIN`)
/// (docs/theory.md §4.6).
///
/// It matters only for R near φ = π, where the seed's √v_R = √2 β cos(φ/2) goes to 0 while
/// N_R does not (the rough N_R is a convolution and stays positive through φ = π). The true
/// lobe there keeps a width of second order in β (docs/models.md "R: the published lobe", MC at β = 0.2); the
/// floor keeps S finite and is reached only within |cos(φ/2)| < 7.1e-6 of φ = π. It is kept
/// that small so that the seed's width √v_R, linear in cos(φ/2), stays linear up to φ = π:
/// tables interpolate √v linearly, and a wider floor would put a kink inside the last φ
/// interval (at 1e-4 β² it cost 4% of the width 1.4° from φ = π). It also keeps TT/TRT finite where
/// a first-order coefficient happens to vanish.
pub fn v_floor(beta: f64) -> f64 {
    (1e-10 * beta * beta).max(longitudinal::V_MIN)
}

/// Largest first-order variance kept, radians². At grazing θi the first-order TT/TRT θ-variance
/// diverges as 1/cos²θi; beyond v ≈ 10 M_c is uniform in sin θo to 1e-4 anyway, and a finite
/// cap keeps 0 · v products in the h-mixture defined.
pub const V_CAP: f64 = 1e6;

/// Width of each node's azimuthal kernel relative to the node's own spacing in φ: the
/// resolution floor of D (see [`Deon14`]). At 1.0 the sum of node kernels is smooth to a
/// relative ripple of 2 e^{−2π²} ≈ 5e-9 (Poisson summation).
const KERNEL_FLOOR: f64 = 1.0;

/// Absolute lower bound of any node kernel's width, radians.
const SIGMA_MIN: f64 = 1e-9;

/// Physics-convention tilt: the axial lean of the outward mesonormal, positive toward +u
/// (tip). Contract alpha is positive toward the root, so this is −alpha (docs/conventions.md).
fn lean(alpha: f64) -> f64 {
    -alpha
}

/// The first-order chain of the smooth path of each order p at one offset, for one θi.
///
/// Entries are indexed by p = 0 (R), 1 (TT), 2 (TRT), 3 (p = 3, the residual's cone and
/// width). All derivatives are with respect to the microfacet slopes of each interface:
/// axial δ_j (toward +u) and in-plane ε_j (rotation of the normal about u), see
/// docs/models.md.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    /// Smooth exit azimuth Φ_p(h) = 2p γt − 2γi + pπ (not wrapped), p ≤ 2.
    pub phi: [f64; 3],
    /// dΦ_p/dγi = 2p k − 2 with k = dγt/dγi = C_i / C_t.
    pub dphi_dgamma: [f64; 3],
    /// In-plane coefficients a_j: ΔΦ_p = Σ_j a_j ε_j, p ≤ 2 (interfaces in path order).
    pub a: [[f64; 3]; 3],
    /// Axial coefficients c_j: Δ sin θo = Σ_j c_j δ_j, p ≤ 3 (interfaces in path order).
    pub c: [[f64; 4]; 4],
}

/// Number of interfaces of the order-p path.
const fn interfaces(p: usize) -> usize {
    if p == 0 {
        1
    } else {
        p + 1
    }
}

impl Chain {
    /// The chain at incidence `theta_i` and offset angle `gamma_i` (h = sin γi), index `eta`.
    pub fn new(theta_i: f64, gamma_i: f64, eta: f64) -> Chain {
        Chain::from_entry(&Entry::new(gamma_i.sin(), eta, theta_i), eta)
    }

    fn from_entry(e: &Entry, eta: f64) -> Chain {
        // C_i = cos θi cos γi: the external incidence cosine. C_t = η cos θt cos γt: the
        // internal incidence cosine times η (= η′ cos θi cos γt, finite at θi = ±π/2).
        let ci = e.cos_incidence;
        let ct = eta * e.cos_theta_t * e.gamma_t.cos();
        let kk = ci - ct;
        // k = dγt/dγi = cos γi / (η′ cos γt) ∈ [0, 1/η′].
        let k = ci / ct;
        let phi = [0, 1, 2].map(|p| e.phi(p));
        let dphi_dgamma = [0.0, 1.0, 2.0].map(|p: f64| 2.0 * p * k - 2.0);
        // In-plane chain (2-D, Bravais index η′; derived in docs/models.md). 1/k is infinite
        // at the silhouette and at θi = ±π/2: the azimuth is then fully randomized.
        let ik = 1.0 / k;
        let a = [
            [2.0, 0.0, 0.0],
            [(1.0 - k) * (2.0 - ik), 1.0 - ik, 0.0],
            [(1.0 - k) * (4.0 - ik), 4.0 - 2.0 * ik, 1.0 - ik],
        ];
        let c = [
            [2.0 * ci, 0.0, 0.0, 0.0],
            [kk, kk, 0.0, 0.0],
            [kk, -2.0 * ct, kk, 0.0],
            [kk, -2.0 * ct, -2.0 * ct, kk],
        ];
        Chain {
            phi,
            dphi_dgamma,
            a,
            c,
        }
    }

    /// First-order azimuthal standard deviation of Φ_p for i.i.d. in-plane slopes of
    /// variance β²/2: σ = β √(Σ a_j² / 2). Infinite where 1/k is.
    pub fn sigma_phi(&self, p: usize, beta: f64) -> f64 {
        let s2: f64 = self.a[p].iter().map(|x| x * x).sum();
        if s2.is_finite() {
            beta * (0.5 * s2).sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// First-order cone of order p under a uniform axial lean `lean` (physics convention,
    /// toward +u): sin θ = −sin θi + lean Σ_j c_j, clamped to [−1, 1].
    pub fn cone(&self, p: usize, theta_i: f64, lean: f64) -> f64 {
        let s: f64 = self.c[p].iter().sum();
        (-theta_i.sin() + lean * s).clamp(-1.0, 1.0).asin()
    }

    /// First-order θo-variance of order p for i.i.d. axial slopes of variance β²/2:
    /// v = var(Δ sin θo) / cos² θi = (β²/2) Σ c_j² / cos² θi, capped at [`V_CAP`].
    pub fn variance(&self, p: usize, theta_i: f64, beta: f64) -> f64 {
        let s2: f64 = self.c[p][..interfaces(p)].iter().map(|x| x * x).sum();
        let c2 = theta_i.cos().powi(2).max(1e-300);
        (0.5 * beta * beta * s2 / c2).min(V_CAP)
    }
}

/// One h-node of the per-θi data.
#[derive(Clone, Copy, Debug)]
struct Node {
    /// ½ × the quadrature weight in h: N_p = Σ half_w A_p D.
    half_w: f64,
    /// A_p with the material's σa, RGB, p = 0..3 (3 = the closed-form residual).
    a: [Rgb<f64>; 4],
    /// Mean over RGB of `a`: the scalar weight of the cone/variance mixture.
    a_mean: [f64; 4],
    /// A_p at σa = 0, the fallback weight where absorption underflows every channel.
    a0: [f64; 4],
    /// Exit azimuth Φ_p, wrapped, p ≤ 2.
    phi: [f64; 3],
    /// Width of D at this node: max(first-order σ_p, node spacing in φ), p ≤ 2.
    sigma: [f64; 3],
    /// 1/sigma.
    inv_sigma: [f64; 3],
    /// First-order cone θ_k and variance v_k, p = 1..3 (index 0 unused: R uses the seed).
    theta: [f64; 4],
    v: [f64; 4],
    /// t = θ_k + θi (the offset from the untilted cone) and v_k + t², for the mixture sums.
    t: [f64; 4],
    q: [f64; 4],
}

/// Per-θi data: the nodes, the residual lobe and the lobe albedos.
#[derive(Debug)]
struct Slice {
    theta_i: f64,
    nodes: Vec<Node>,
    res: LobeParams,
    albedo: LobeAlbedo,
}

/// The `deon14` model. Build with [`Deon14::new`] (validates the parameters).
///
/// Numerics (derivation in docs/models.md): the h-integrals use the midpoint rule in γi.
/// Each node's wrapped Gaussian has width max(σ_p(h), spacing), where `spacing` =
/// |dΦ_p/dγi| × Δγ is the φ-distance to its neighbour: below that
/// resolution a sum of node kernels would be a comb rather than N_p. The floor changes N_p
/// only where the physical width is unresolved (β ≲ 0.02 at the default 256 nodes) and never
/// changes any lobe's albedo, since every kernel is normalized.
#[derive(Clone, Debug)]
pub struct Deon14 {
    params: FiberParams,
    options: Deon14Options,
    /// (γi, spacing in γi, weight in h) of each node over [−π/2, π/2].
    nodes: Vec<(f64, f64, f64)>,
}

thread_local! {
    /// The last per-θi slice built on this thread, with the model key it belongs to, and the
    /// last φ evaluated on it.
    static CACHE: RefCell<Option<CacheEntry>> = const { RefCell::new(None) };
}

struct CacheEntry {
    params: FiberParams,
    options: Deon14Options,
    slice: Rc<Slice>,
    last: Option<(u64, [LobeParams; 4])>,
}

impl Deon14 {
    /// The model with the default h-resolution. Errors name the offending parameter.
    pub fn new(params: FiberParams) -> Result<Deon14, InvalidInput> {
        Deon14::with_options(params, Deon14Options::default())
    }

    /// The model with an explicit h-resolution (≥ 1 panel of ≥ 1 point).
    pub fn with_options(
        params: FiberParams,
        options: Deon14Options,
    ) -> Result<Deon14, InvalidInput> {
        params.validate()?;
        let n = options.nodes.max(1);
        let options = Deon14Options { nodes: n };
        // Midpoint rule in γi: equal spacing Δ = π/n, so that a sum of node kernels whose
        // width is at least their spacing in φ is smooth (see KERNEL_FLOOR). The weights in h,
        // Δ cos γ, are rescaled so that they sum to exactly 2 (= ∫ dh): then Σ_p A_p = 1 per
        // node gives a white furnace of exactly 1. The rescaling is 1 + O(Δ²) (1.3e-5 at
        // n = 256), the midpoint rule's own error.
        let dg = PI / n as f64;
        let raw: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let g = -FRAC_PI_2 + (k as f64 + 0.5) * dg;
                (g, dg * g.cos())
            })
            .collect();
        let total: f64 = raw.iter().map(|x| x.1).sum();
        let nodes = raw
            .into_iter()
            .map(|(g, wh)| (g, dg, wh * 2.0 / total))
            .collect();
        Ok(Deon14 {
            params,
            options,
            nodes,
        })
    }

    /// The h-resolution in use.
    pub fn options(&self) -> Deon14Options {
        self.options
    }

    /// Physics-convention tilt (lean of the outward normals toward +u), radians.
    fn lean(&self) -> f64 {
        lean(self.params.alpha)
    }

    /// The seed's R cone: θcone_R = −arcsin(sin θi − 2 sin a (cos(φ/2) cos a cos θi +
    /// sin a sin θi)), a = −alpha: the exact mirror of ωi about the tilted mesonormal at
    /// γ = φ/2 (docs/models.md "R: the published lobe").
    pub fn r_cone(&self, theta_i: f64, phi: f64) -> f64 {
        let a = self.lean();
        let (sa, ca) = a.sin_cos();
        let (st, ct) = theta_i.sin_cos();
        let s = st - 2.0 * sa * ((0.5 * phi).cos() * ca * ct + sa * st);
        -s.clamp(-1.0, 1.0).asin()
    }

    /// The seed's R variance 2β² cos²(φ/2), floored at [`v_floor`] (only near φ = π).
    pub fn r_variance(&self, phi: f64) -> f64 {
        let b = self.params.beta;
        let c = (0.5 * phi).cos();
        (2.0 * b * b * c * c).max(v_floor(b))
    }

    fn build_slice(&self, theta_i: f64) -> Slice {
        let p = &self.params;
        let lean = self.lean();
        let mut nodes = Vec::with_capacity(self.nodes.len());
        let mut albedo = [Rgb::zero(); 4];
        // Residual mixture sums (weights: mean A_res, fallback A_res at σa = 0).
        let ref_theta = -theta_i;
        let mut rs = [0.0f64; 3];
        let mut rs0 = [0.0f64; 3];
        for &(g, dg, wh) in &self.nodes {
            let e = Entry::new(g.sin(), p.eta, theta_i);
            let ch = Chain::from_entry(&e, p.eta);
            let a = attenuations(&e, p.eta, p.sigma_a);
            let a0 = attenuations(&e, p.eta, Rgb::zero()).map(|x| x.0[0]);
            let half_w = 0.5 * wh;
            let mut sigma = [0.0; 3];
            let mut phi = [0.0; 3];
            for q in 0..3 {
                let spacing = KERNEL_FLOOR * ch.dphi_dgamma[q].abs() * dg;
                // SIGMA_MIN only guards β = 0 at a node sitting exactly on a TRT caustic
                // (dΦ/dγ = 0), where both widths vanish.
                sigma[q] = ch.sigma_phi(q, p.beta).max(spacing).max(SIGMA_MIN);
                phi[q] = wrap_angle(ch.phi[q]);
            }
            let mut theta = [0.0; 4];
            let mut v = [0.0; 4];
            for q in 1..4 {
                theta[q] = ch.cone(q, theta_i, lean);
                v[q] = ch.variance(q, theta_i, p.beta);
            }
            let a_mean = a.map(|x| x.mean());
            let t = theta.map(|x| x - ref_theta);
            let q = [0, 1, 2, 3].map(|i| v[i] + t[i] * t[i]);
            for q in 0..4 {
                albedo[q] += a[q] * half_w;
            }
            let (w, w0) = (half_w * a_mean[3], half_w * a0[3]);
            let d = theta[3] - ref_theta;
            rs[0] += w;
            rs[1] += w * d;
            rs[2] += w * (v[3] + d * d);
            rs0[0] += w0;
            rs0[1] += w0 * d;
            rs0[2] += w0 * (v[3] + d * d);
            nodes.push(Node {
                half_w,
                a,
                a_mean,
                a0,
                phi,
                sigma,
                inv_sigma: sigma.map(|x| 1.0 / x),
                theta,
                v,
                t,
                q,
            });
        }
        let (cone, v) = if rs[0] > MIN_WEIGHT {
            mixture(rs, ref_theta, p.beta)
        } else if rs0[0] > 0.0 {
            mixture(rs0, ref_theta, p.beta)
        } else {
            // No residual energy at all (f = 0 or f = 1 on every node): any lobe will do.
            (
                ref_theta,
                v_floor(p.beta).max(0.5 * p.beta * p.beta).min(V_CAP),
            )
        };
        let res = LobeParams {
            n: albedo[3] * (0.5 / PI),
            cone,
            v,
        };
        Slice {
            theta_i,
            nodes,
            res,
            albedo,
        }
    }

    /// Run `f` on the (cached) slice for θi.
    fn with_slice<R>(&self, theta_i: f64, f: impl FnOnce(&Slice, &mut CacheEntry) -> R) -> R {
        CACHE.with(|c| {
            let mut c = c.borrow_mut();
            let hit = matches!(&*c, Some(e) if e.params == self.params
                && e.options == self.options
                && e.slice.theta_i.to_bits() == theta_i.to_bits());
            if !hit {
                *c = Some(CacheEntry {
                    params: self.params,
                    options: self.options,
                    slice: Rc::new(self.build_slice(theta_i)),
                    last: None,
                });
            }
            let entry = c.as_mut().expect("cache filled above");
            let slice = Rc::clone(&entry.slice);
            f(&slice, entry)
        })
    }

    /// N_p, θcone_p and v_p for every lobe at (θi, φ), indexed by [`Lobe::index`]
    /// (radians; θi ∈ [−π/2, π/2] is clamped into range, φ is wrapped).
    pub fn lobe_params(&self, theta_i: f64, phi: f64) -> [LobeParams; 4] {
        let theta_i = theta_i.clamp(-FRAC_PI_2, FRAC_PI_2);
        let phi = wrap_angle(phi);
        self.with_slice(theta_i, |slice, entry| {
            if let Some((bits, lp)) = entry.last {
                if bits == phi.to_bits() {
                    return lp;
                }
            }
            let lp = self.lobe_params_on(slice, phi);
            entry.last = Some((phi.to_bits(), lp));
            lp
        })
    }

    fn lobe_params_on(&self, s: &Slice, phi: f64) -> [LobeParams; 4] {
        let beta = self.params.beta;
        let theta_i = s.theta_i;
        let ref_theta = -theta_i;
        let mut n = [Rgb::zero(); 3];
        // Mixture sums per lobe p = 1, 2: [Σw, Σw(θ−ref), Σw(v + (θ−ref)²)], with σa and at
        // σa = 0; and the node of smallest normalized distance, for lobes with no weight.
        let mut m = [[0.0f64; 3]; 3];
        let mut m0 = [[0.0f64; 3]; 3];
        let mut nearest = [(f64::INFINITY, 0usize); 3];
        for (idx, node) in s.nodes.iter().enumerate() {
            for p in 0..3 {
                let sigma = node.sigma[p];
                // Both angles lie in (−π, π]: the wrapped distance is |Δ| or 2π − |Δ|.
                let raw = (phi - node.phi[p]).abs();
                let dist = if raw > PI { 2.0 * PI - raw } else { raw };
                let z = dist * node.inv_sigma[p];
                if z < nearest[p].0 {
                    nearest[p] = (z, idx);
                }
                // Beyond 8.9σ (with every other image beyond π) D < 1e-17 of its peak.
                if sigma < PI / 8.9 && z > 8.9 {
                    continue;
                }
                let d = azimuthal_kernel(dist, sigma);
                let hw = node.half_w * d;
                n[p] += node.a[p] * hw;
                if p > 0 {
                    let (w, w0) = (hw * node.a_mean[p], hw * node.a0[p]);
                    let (t, q) = (node.t[p], node.q[p]);
                    m[p][0] += w;
                    m[p][1] += w * t;
                    m[p][2] += w * q;
                    m0[p][0] += w0;
                    m0[p][1] += w0 * t;
                    m0[p][2] += w0 * q;
                }
            }
        }
        let mut out = [LobeParams::default(); 4];
        out[0] = LobeParams {
            n: n[0],
            cone: self.r_cone(theta_i, phi),
            v: self.r_variance(phi),
        };
        for p in 1..3 {
            let (cone, v) = if m[p][0] > MIN_WEIGHT {
                mixture(m[p], ref_theta, beta)
            } else if m0[p][0] > MIN_WEIGHT {
                mixture(m0[p], ref_theta, beta)
            } else {
                // No node reaches φ (N_p = 0 here): continue the lobe of the nearest node.
                let node = &s.nodes[nearest[p].1];
                (node.theta[p], node.v[p].max(v_floor(beta)))
            };
            out[p] = LobeParams { n: n[p], cone, v };
        }
        out[3] = s.res;
        out
    }
}

/// The wrapped Gaussian D(φ; σ) at wrapped distance `dist` = |wrap(φ)| ≤ π. For σ < π/8.9
/// only the nearest image matters: every other one is at least π away, so it is below
/// e^{−π²/2σ²} < e^{−39} of D's peak (equal to [`wrapped_gaussian`] to that and to rounding;
/// tested), and one exp does.
#[inline]
fn azimuthal_kernel(dist: f64, sigma: f64) -> f64 {
    if sigma < PI / 8.9 {
        let z = dist / sigma;
        (-0.5 * z * z).exp() * FRAC_1_SQRT_2PI / sigma
    } else {
        wrapped_gaussian(dist, sigma)
    }
}

const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// Smallest mixture weight trusted for a weighted mean (below it the sums may be denormal).
const MIN_WEIGHT: f64 = 1e-280;

/// Cone and variance of an h-mixture from its sums [Σw, Σw t, Σw (v + t²)], t = θ − ref:
/// θcone = ref + Σw t/Σw, v = Σw (v_k + (θ_k − θcone)²)/Σw.
fn mixture(s: [f64; 3], ref_theta: f64, beta: f64) -> (f64, f64) {
    let mean = s[1] / s[0];
    let v = s[2] / s[0] - mean * mean;
    let cone = (ref_theta + mean).clamp(-FRAC_PI_2, FRAC_PI_2);
    (cone, v.clamp(v_floor(beta), V_CAP))
}

impl FiberModel for Deon14 {
    fn name(&self) -> &'static str {
        "deon14"
    }

    fn params(&self) -> &FiberParams {
        &self.params
    }

    /// The lobe form of its [`Deon14::lobe_params`], which define the model.
    fn lobe_params(&self, theta_i: f64, phi: f64) -> Option<[LobeParams; 4]> {
        Some(Deon14::lobe_params(self, theta_i, phi))
    }

    fn eval(&self, a: &Angles<f64>) -> Scattering {
        Scattering::from_lobe_params(&Deon14::lobe_params(self, a.theta_i, a.phi), a.theta_o)
    }

    /// ∫ S_p dωo = ∫ N_p dφ exactly: M_c is normalized for every (θi, φ), and every node's
    /// wrapped Gaussian integrates to 1 over the circle, so ∫ N_p dφ = ½ Σ w_h A_p(h), the
    /// same h-quadrature that defines N_p (tested against quadrature of N_p in φ and of
    /// [`FiberModel::eval`]).
    fn albedo(&self, theta_i: f64) -> LobeAlbedo {
        let theta_i = theta_i.clamp(-FRAC_PI_2, FRAC_PI_2);
        self.with_slice(theta_i, |s, _| s.albedo)
    }
}

#[cfg(test)]
mod tests;
