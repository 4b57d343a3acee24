//! One light path through the explicit rough dielectric cylinder (docs/theory.md §3.1–§3.2).
//!
//! Frame (docs/theory.md §1.1): (a, b, u) = (x, y, z), u the fiber axis root → tip, radius 1.
//! The beam arrives from ωi = (cos θi, 0, sin θi); a path starts at offset h ∈ [−1, 1] on the
//! entry point P₀ = (√(1 − h²), −h, ·) (the axial coordinate is irrelevant by translation
//! invariance). Every interface uses the mesonormal of the *same physical tilt*,
//! n_a(P) = cos a·n(P) + sin a·u with n(P) the outward radial normal and a = −alpha
//! (docs/conventions.md: alpha > 0 leans the scales toward the root).

use crate::physics::fresnel::{fresnel_dielectric, refracted_cos};

use super::microfacet::{reflect, refract, sample_beckmann, smith_g1, V3};
use super::rng::PathRng;
use super::walk::{scatter, Scatter};

/// Largest number of internal segments a single-scattering path may take. A path that would
/// start a 65th segment is terminated and its energy tallied as lost.
pub const MAX_SEGMENTS: u32 = 64;

/// The same cap with multiple scattering. Without masking losses, light trapped by total
/// internal reflection (internal rays beyond the critical angle, where only the roughness
/// random walk brings them back) survives long enough that 64 segments lose up to 4% at
/// small β; the cap is raised until that loss is below 1e-3 on the furnace grid (docs/mc.md).
pub const MAX_SEGMENTS_MULTIPLE: u32 = 4096;

/// The fiber and beam of one run, precomputed for the tracer.
#[derive(Clone, Copy, Debug)]
pub struct Scene {
    pub eta: f64,
    pub beta: f64,
    /// sin a and cos a of the physical tilt a = −alpha.
    pub sin_a: f64,
    pub cos_a: f64,
    pub sigma_a: [f64; 3],
    /// Direction toward the light, ωi = (cos θi, 0, sin θi).
    pub omega_i: V3,
    /// How the power arriving at an interface is shared out (see [`Projection`]).
    pub projection: Projection,
    /// What happens on the microsurface of each interface (see [`Scattering`]).
    pub scattering: Scattering,
}

/// The light transport on the microsurface of every interface.
///
/// * `Multiple` (default): the Smith microsurface random walk (walk.rs; Heitz et al. 2016):
///   light a facet sends back into the surface keeps scattering until it leaves, so each
///   interface conserves energy. Where the tilted mesonormal faces away from the light, the
///   interface event uses the untilted macro normal, and a ray that leaves a tilted interface
///   back into the fiber surface meets it again at the same point (docs/mc.md, "Multiple
///   scattering").
/// * `Single`: one facet per interface, separable Smith masking and Walter's weight
///   (microfacet.rs); light masked by the microsurface is lost.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scattering {
    #[default]
    Multiple,
    Single,
}

impl Scattering {
    /// The name used on the command line, in manifests and in JSON.
    pub const fn name(self) -> &'static str {
        match self {
            Scattering::Multiple => "multiple",
            Scattering::Single => "single",
        }
    }
    /// The mode of a name ([`Scattering::name`]).
    pub fn from_name(s: &str) -> Option<Scattering> {
        match s {
            "multiple" => Some(Scattering::Multiple),
            "single" => Some(Scattering::Single),
            _ => None,
        }
    }
}

/// Which normal measures the power an interface intercepts.
///
/// * `Macro` (default; docs/theory.md §3.1–§3.2): the smooth cylinder with its uniform h, so the
///   power on a surface element is ∝ ωin·n and the facets around n_a share all of it. Energy is
///   accounted exactly, but for alpha ≠ 0 the result is not reciprocal: the per-point kernel is
///   (ωin·n) f (ωout·n_a), whose reverse is (ωout·n) f (ωin·n_a) (the shading-normal
///   asymmetry; docs/mc.md, "Reciprocity").
/// * `Meso`: the tilted scale faces intercept ∝ ωin·n_a: every interface weight is multiplied
///   by ρ = (ωin·n_a)/(ωin·n). The kernel becomes (ωin·n_a) f (ωout·n_a), symmetric, so S is
///   reciprocal for any alpha (tested). The power 1 − ρ (the scale risers' share, which this
///   geometry does not model) is booked as lost; where ρ > 1 (the risers' shadow on the faces
///   is not modelled either) that booking is negative. Identical to `Macro` at alpha = 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Projection {
    #[default]
    Macro,
    Meso,
}

impl Projection {
    /// The name used on the command line and in JSON.
    pub const fn name(self) -> &'static str {
        match self {
            Projection::Macro => "macro",
            Projection::Meso => "meso",
        }
    }
}

impl Scene {
    /// `alpha` in the contract's sign (radians, > 0 toward the root), θi in radians.
    pub fn new(eta: f64, beta: f64, alpha: f64, sigma_a: [f64; 3], theta_i: f64) -> Scene {
        let a = -alpha;
        let (st, ct) = libm::sincos(theta_i);
        Scene {
            eta,
            beta,
            sin_a: libm::sin(a),
            cos_a: libm::cos(a),
            sigma_a,
            omega_i: V3(ct.max(0.0), 0.0, st),
            projection: Projection::Macro,
            scattering: Scattering::Multiple,
        }
    }
}

/// What became of one path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The exit: number of internal segments p and the scattered direction ωo (unit).
    pub exit: Option<(u32, V3)>,
    /// Throughput carried out by the exit (zero without one), RGB.
    pub w: [f64; 3],
    /// Energy tallied as lost: Σ w·(1 − g) over the interface weights g, plus the whole
    /// throughput of a path terminated by masking, a back-facing scale, a geometric
    /// inconsistency or the segment cap. Absorbed energy is *not* in here.
    pub lost: [f64; 3],
    /// Why a path without an exit ended, and the throughput it carried then (that part of
    /// `lost`; the rest of `lost` is the weight complement Σ w·(1 − g)).
    pub terminated: Option<(Cause, [f64; 3])>,
}

/// Why a path ended without an exit (docs/mc.md, "What is lost").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// ωin·n_a ≤ 0: the back of a tilted scale (docs/theory.md §3.7).
    BackFacingScale = 0,
    /// ωin·m ≤ 0: a sampled facet seen from behind.
    FacetBehind = 1,
    /// The entry event (reflection or refraction) left on the wrong side of the mesosurface.
    BelowAtEntry = 2,
    /// An internal reflection left on the wrong side of the mesosurface.
    BelowAtInternalReflection = 3,
    /// An exit refraction left on the wrong side of the mesosurface.
    BelowAtExit = 4,
    /// An exit direction into the macro-surface (it would hit the fiber again).
    ReEntering = 5,
    /// A direction under the tilted mesosurface that points out of the circle.
    InconsistentChord = 6,
    /// The segment cap ([`MAX_SEGMENTS`], [`MAX_SEGMENTS_MULTIPLE`]).
    SegmentCap = 7,
    /// A microsurface walk longer than its event cap (walk.rs; multiple scattering only).
    MicrosurfaceCap = 8,
}

impl Cause {
    pub const COUNT: usize = 9;
    pub const ALL: [Cause; Cause::COUNT] = [
        Cause::BackFacingScale,
        Cause::FacetBehind,
        Cause::BelowAtEntry,
        Cause::BelowAtInternalReflection,
        Cause::BelowAtExit,
        Cause::ReEntering,
        Cause::InconsistentChord,
        Cause::SegmentCap,
        Cause::MicrosurfaceCap,
    ];
    /// The name used in JSON.
    pub const fn name(self) -> &'static str {
        match self {
            Cause::BackFacingScale => "back_facing_scale",
            Cause::FacetBehind => "facet_behind",
            Cause::BelowAtEntry => "below_surface_at_entry",
            Cause::BelowAtInternalReflection => "below_surface_at_internal_reflection",
            Cause::BelowAtExit => "below_surface_at_exit",
            Cause::ReEntering => "re_entering_exit",
            Cause::InconsistentChord => "inconsistent_chord",
            Cause::SegmentCap => "segment_cap",
            Cause::MicrosurfaceCap => "microsurface_cap",
        }
    }
}

#[inline(always)]
fn stop(mut lost: [f64; 3], w: [f64; 3], cause: Cause) -> Outcome {
    add_scaled(&mut lost, &w, 1.0);
    Outcome {
        exit: None,
        w: [0.0; 3],
        lost,
        terminated: Some((cause, w)),
    }
}

/// Where a path at offset h enters: the point (√(1 − h²), −h) on the unit circle and the
/// direction of travel −ωi.
#[inline(always)]
fn entry(scene: &Scene, h: f64) -> ((f64, f64), V3) {
    (((1.0 - h * h).max(0.0).sqrt(), -h), scene.omega_i.flip())
}

/// Cross the fiber from the unit-circle point (px, py) along the direction `d` (its
/// normal-plane components) to the chord's other end at parameter `t` = −2 p·d/|d|² of the
/// unit direction, i.e. path length t in fiber radii: the weights take the Beer–Lambert
/// factor exp(−σa t) per channel (σa in 1/radius). Returns the exit point, renormalized onto
/// the unit circle.
#[inline(always)]
fn chord(w: &mut [f64; 3], scene: &Scene, p: (f64, f64), d: (f64, f64), t: f64) -> (f64, f64) {
    let (px, py) = p;
    for (x, s) in w.iter_mut().zip(scene.sigma_a) {
        if s > 0.0 {
            *x *= libm::exp(-s * t);
        }
    }
    let (nx, ny) = (px + t * d.0, py + t * d.1);
    let r = 1.0 / (nx * nx + ny * ny).sqrt();
    (nx * r, ny * r)
}

#[inline(always)]
fn add_scaled(acc: &mut [f64; 3], w: &[f64; 3], s: f64) {
    for c in 0..3 {
        acc[c] += w[c] * s;
    }
}

/// Trace one path in the scene's [`Scattering`] mode.
#[inline]
pub fn trace(scene: &Scene, h: f64, rng: &mut PathRng) -> Outcome {
    match scene.scattering {
        Scattering::Multiple => trace_multiple(scene, h, rng),
        Scattering::Single => trace_single(scene, h, rng),
    }
}

/// Trace one path with single scattering on each interface (docs/theory.md §3.2, "particle/power
/// tracing", throughput w starts at 1).
///
/// Energy bookkeeping: at an interface of weight g the throughput becomes w·g and w·(1 − g) is
/// added to `lost`; a terminated path adds its whole w. So for σa = 0, Σ exits + Σ lost = N to
/// rounding, path by path. With Option A sampling (microfacet.rs) g fluctuates around its mean
/// and can exceed 1 at grazing incidence, so a single path's lost contribution can be negative;
/// its *expectation* is exactly the single-scattering Smith loss of docs/theory.md §3.7.
#[inline]
pub fn trace_single(scene: &Scene, h: f64, rng: &mut PathRng) -> Outcome {
    let (mut w, mut lost) = ([1.0f64; 3], [0.0f64; 3]);
    let ((mut px, mut py), mut d) = entry(scene, h);
    let mut p: u32 = 0;
    loop {
        // Outward mesonormal n_a = cos a·n + sin a·u (docs/theory.md §3.1).
        let n_out = V3(scene.cos_a * px, scene.cos_a * py, scene.sin_a);
        let inside = p > 0;
        // ν: the mesonormal on the incident side; η_rel = n_t / n_i.
        let (nu, eta_rel) = if inside {
            (n_out.flip(), 1.0 / scene.eta)
        } else {
            (n_out, scene.eta)
        };
        let w_in = d.flip();
        let c_in = w_in.dot(nu);
        if c_in <= 0.0 {
            // The back of a tilted scale (docs/theory.md §3.7, "tilt-induced invisibility").
            return stop(lost, w, Cause::BackFacingScale);
        }
        let (m, cos_m) = sample_beckmann(nu, scene.beta, rng.uniform(), rng.uniform());
        let c = w_in.dot(m);
        if c <= 0.0 {
            // A facet seen from behind: zero weight (the χ⁺ of G₁(ωin, m)).
            return stop(lost, w, Cause::FacetBehind);
        }
        // Exact dielectric Fresnel on the facet; 1 under total internal reflection.
        let f = fresnel_dielectric(c, eta_rel);
        let xi = rng.uniform();
        let (w_out, reflected) = match refracted_cos(c, eta_rel) {
            Some(ct) if xi >= f => (refract(w_in, m, c, ct, eta_rel), false),
            _ => (reflect(w_in, m, c), true),
        };
        // The outgoing direction must lie on the mesosurface side its event implies
        // (docs/theory.md §3.2): above for a reflection, below for a refraction.
        let c_out = w_out.dot(nu);
        if (reflected && c_out <= 0.0) || (!reflected && c_out >= 0.0) {
            let cause = if p == 0 {
                Cause::BelowAtEntry
            } else if reflected {
                Cause::BelowAtInternalReflection
            } else {
                Cause::BelowAtExit
            };
            return stop(lost, w, cause);
        }
        // Walter et al. 2007, Eq. 41 with separable Smith: g = |ωin·m| G₁(ωin) G₁(ωout) /
        // (|ωin·ν| |m·ν|). The χ⁺ sign conditions hold by the checks above.
        let g = c * smith_g1(c_in, scene.beta) * smith_g1(c_out.abs(), scene.beta) / (c_in * cos_m);
        let g = match scene.projection {
            Projection::Macro => g,
            // ρ = (ωin·n_a)/(ωin·n) on the incident side; ωin·n > 0 on entry (h ∈ (−1, 1))
            // and at every chord's end (the chord arrives from inside the circle).
            Projection::Meso => {
                let c_macro = if inside {
                    -(w_in.0 * px + w_in.1 * py)
                } else {
                    w_in.0 * px + w_in.1 * py
                };
                if c_macro <= 0.0 {
                    return stop(lost, w, Cause::BackFacingScale);
                }
                g * c_in / c_macro
            }
        };
        add_scaled(&mut lost, &w, 1.0 - g);
        for x in w.iter_mut() {
            *x *= g;
        }
        let exits = reflected != inside;
        if exits {
            // Leaving the fiber. A direction into the macro-surface would hit the fiber again
            // at once: multiple bounces on the microsurface are outside the single-scattering
            // model, so it is lost. This is the reverse of the entry condition ωi·n > 0, so
            // it keeps the simulation reciprocal (docs/theory.md §1.4c).
            if w_out.0 * px + w_out.1 * py <= 0.0 {
                return stop(lost, w, Cause::ReEntering);
            }
            return Outcome {
                exit: Some((p, w_out)),
                w,
                lost,
                terminated: None,
            };
        }
        if p >= MAX_SEGMENTS {
            return stop(lost, w, Cause::SegmentCap);
        }
        // Travel inside along the chord: t = −2 (P·d⊥)/|d⊥|² is the 3-D length because d is a
        // unit vector (docs/theory.md §3.2). P·d⊥ ≥ 0 means the ray, although below the tilted
        // mesosurface, points out of the circle: the scale geometry is inconsistent there, and
        // the path is lost (never happens at a = 0).
        d = w_out;
        let q = d.0 * d.0 + d.1 * d.1;
        let pd = px * d.0 + py * d.1;
        if pd >= 0.0 || q < 1e-300 {
            return stop(lost, w, Cause::InconsistentChord);
        }
        (px, py) = chord(&mut w, scene, (px, py), (d.0, d.1), -2.0 * pd / q);
        p += 1;
    }
}

/// Most consecutive interface events at one point without a chord between them. The rules of
/// [`trace_multiple`] allow two (a tilted event, then one about the macro normal, whose exit is
/// always consistent); a third means the geometry is degenerate (rounding at grazing).
const MAX_REHITS: u32 = 3;

/// Trace one path with the microsurface random walk on each interface (walk.rs).
///
/// The same path as [`trace_single`] (entry, chords, absorption, lobe label p = internal
/// segments) with every interface replaced by a walk that conserves energy. Tilt (a ≠ 0) needs
/// three rules, none of which fires at a = 0:
/// * a ray that meets the tilted mesosurface from behind (ωin·n_a ≤ 0, while ωin·n > 0) is
///   scattered about the untilted normal ±n (the scale's riser, not modelled in detail);
/// * an exit that heads into the fiber (ωo·n ≤ 0) meets the surface again at the same point,
///   from outside;
/// * an internal direction that points out of the circle (P·d⊥ ≥ 0) meets the surface again
///   at the same point, from inside.
///
/// A re-hit is not an internal segment: p counts chords only. With `Projection::Meso` every
/// interface weight is ρ = (ωin·n_a)/(ωin·n) (1 for events about n). Energy: for σa = 0 and
/// `Projection::Macro`, w stays 1 and a path is lost only to the segment or event caps.
#[inline]
pub fn trace_multiple(scene: &Scene, h: f64, rng: &mut PathRng) -> Outcome {
    let (mut w, mut lost) = ([1.0f64; 3], [0.0f64; 3]);
    let ((mut px, mut py), mut d) = entry(scene, h);
    let mut p: u32 = 0;
    let mut inside = false;
    let mut rehits = 0u32;
    loop {
        let n_macro = V3(px, py, 0.0);
        let n_out = V3(scene.cos_a * px, scene.cos_a * py, scene.sin_a);
        let (mut nu, eta_rel, n_side) = if inside {
            (n_out.flip(), 1.0 / scene.eta, n_macro.flip())
        } else {
            (n_out, scene.eta, n_macro)
        };
        let w_in = d.flip();
        let mut c_in = w_in.dot(nu);
        if c_in <= 0.0 {
            // Behind the tilted scale: the untilted normal (w_in·n_side ≥ 0 on entry, at a
            // chord's end and at every re-hit).
            nu = n_side;
            c_in = w_in.dot(nu);
        }
        if scene.projection == Projection::Meso && nu != n_side {
            let c_macro = w_in.dot(n_side);
            if c_macro <= 0.0 {
                return stop(lost, w, Cause::BackFacingScale);
            }
            let g = c_in / c_macro;
            add_scaled(&mut lost, &w, 1.0 - g);
            for x in w.iter_mut() {
                *x *= g;
            }
        }
        let w_out = match scatter(w_in, nu, scene.beta, eta_rel, rng) {
            Scatter::Reflected(o) => o,
            Scatter::Transmitted(o) => {
                inside = !inside;
                o
            }
            Scatter::Cap => return stop(lost, w, Cause::MicrosurfaceCap),
        };
        d = w_out;
        let pd = px * d.0 + py * d.1;
        if !inside {
            if pd > 0.0 {
                return Outcome {
                    exit: Some((p, w_out)),
                    w,
                    lost,
                    terminated: None,
                };
            }
            // Back into the fiber surface: the next event is at the same point.
            rehits += 1;
            if rehits >= MAX_REHITS {
                return stop(lost, w, Cause::ReEntering);
            }
            continue;
        }
        let q = d.0 * d.0 + d.1 * d.1;
        if pd >= 0.0 || q < 1e-300 {
            // Inside, but heading out of the circle (or along the axis): the same point again.
            rehits += 1;
            if rehits >= MAX_REHITS {
                return stop(lost, w, Cause::InconsistentChord);
            }
            continue;
        }
        if p >= MAX_SEGMENTS_MULTIPLE {
            return stop(lost, w, Cause::SegmentCap);
        }
        rehits = 0;
        (px, py) = chord(&mut w, scene, (px, py), (d.0, d.1), -2.0 * pd / q);
        p += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smooth tilted R exit at offset h is the mirror of ωi about n_a (docs/models.md "R: the published lobe"):
    /// sin θr = −sin θi + 2(ωi·n_a) sin a.
    #[test]
    fn smooth_tilted_mirror() {
        let alpha = 3f64.to_radians();
        let scene = Scene::new(1.55, 0.0, alpha, [0.0; 3], 0.3);
        let mut found = 0;
        for k in 0..200 {
            let mut rng = PathRng::new(3, 0, k);
            let h = -0.8 + 0.008 * k as f64;
            let o = trace(&scene, h, &mut rng);
            if let Some((0, wo)) = o.exit {
                let a = -alpha;
                let gamma = libm::asin(h);
                let wi_n = libm::cos(a) * libm::cos(0.3) * libm::cos(gamma)
                    + libm::sin(a) * libm::sin(0.3);
                let want = -libm::sin(0.3) + 2.0 * wi_n * libm::sin(a);
                assert!((wo.2 - want).abs() < 1e-12, "h={h}: {} vs {want}", wo.2);
                found += 1;
            }
        }
        assert!(found > 0);
    }

    /// σa = 0: exit weight + lost = 1 for every single path, to rounding.
    #[test]
    fn per_path_energy_balance() {
        let scene = Scene::new(1.55, 0.3, 0.05, [0.0; 3], 0.7);
        for k in 0..2000 {
            let mut rng = PathRng::new(5, 1, k);
            let h = 2.0 * rng.uniform() - 1.0;
            let o = trace(&scene, h, &mut rng);
            for c in 0..3 {
                assert!((o.w[c] + o.lost[c] - 1.0).abs() < 1e-12, "{o:?}");
            }
        }
    }
}
