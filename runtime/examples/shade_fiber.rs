//! Shade one fiber sample with glam vectors (the math types Bevy uses): a shipped table, a
//! fiber tangent, a direction toward a light and a direction toward the camera.
//!
//! ```text
//! cargo run -p fiberlut --features glam --example shade_fiber
//! ```
//!
//! Radiance toward the camera from a small light of radiance Li subtending a solid angle Ω
//! (docs/conventions.md, energy form, no cosine factor): Lo ≈ S(ωi → ωo) · Li · Ω. Then one
//! importance-sampled continuation ωo' from ωi, whose Monte Carlo weight S / pdf multiplies
//! the radiance arriving along it.

use fiberlut::{include_flut, Lobe, Lut, Material, Query};
use glam::Vec3;

/// What [`shade`] computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// S(ωi → ωo), 1/sr, RGB.
    pub s: Vec3,
    /// Lo = S · Li · Ω toward the camera.
    pub radiance: Vec3,
    /// One sampled direction ωo' from ωi: (unit direction, S/pdf, pdf per sr, lobe).
    pub sampled: Option<(Vec3, Vec3, f32, Option<Lobe>)>,
}

/// Shade one point of a fiber: `tangent` along the fiber (root → tip), `to_light` and
/// `to_camera` pointing away from it (none needs to be normalized); `light` is Li (RGB) over a
/// solid angle `omega` (sr); `rnd` are three uniform numbers in [0, 1) for the sample.
pub fn shade(
    m: &Material,
    tangent: Vec3,
    to_light: Vec3,
    to_camera: Vec3,
    light: Vec3,
    omega: f32,
    rnd: [f32; 3],
) -> Option<Shading> {
    let q = Query::FULL;
    let e = m.eval_vec3(&q, tangent, to_light, to_camera)?;
    let s = Vec3::from_array(e.total.0);
    let sampled = m.sample_vec3(&q, tangent, to_light, rnd).map(|ws| {
        (
            Vec3::from_array(ws.wo),
            Vec3::from_array(ws.sample.weight.0),
            ws.sample.pdf,
            ws.sample.lobe,
        )
    });
    Some(Shading {
        s,
        radiance: s * light * omega,
        sampled,
    })
}

/// The example's scene: a fiber along +y; a light 0.5 rad toward the tip from the fiber's
/// normal plane; the camera near the R highlight cone (θo ≈ −θi − 2α), 0.3 rad off
/// backscatter in azimuth.
pub fn scene() -> (Vec3, Vec3, Vec3) {
    let tangent = Vec3::new(0.0, 1.0, 0.0);
    let to_light = Vec3::new(0.878, 0.479, 0.0);
    let to_camera = Vec3::new(0.804, -0.540, 0.249);
    (tangent, to_light, to_camera)
}

pub fn main() {
    let lut = Lut::from_bytes(include_flut!("../../luts/default/dark_brown.flut"))
        .expect("the shipped table loads");
    let m = lut.material("dark_brown").expect("material dark_brown");
    let (tangent, to_light, to_camera) = scene();
    // A white light of radiance 5 subtending 0.01 sr.
    let sh = shade(
        m,
        tangent,
        to_light,
        to_camera,
        Vec3::splat(5.0),
        0.01,
        [0.3, 0.7, 0.2],
    )
    .expect("non-degenerate directions");
    let a = fiberlut::angles_from_world(
        tangent.to_array(),
        to_light.to_array(),
        to_camera.to_array(),
    )
    .expect("angles");
    println!(
        "fiber frame: theta_i {:.4} rad, theta_o {:.4} rad, phi {:.4} rad",
        a.theta_i, a.theta_o, a.phi
    );
    println!("S(wi -> wo) = {} 1/sr", sh.s);
    println!("Lo toward the camera = {}", sh.radiance);
    match sh.sampled {
        Some((wo, weight, pdf, lobe)) => println!(
            "sampled wo' = {wo} (lobe {}), pdf {pdf} 1/sr, weight S/pdf = {weight}",
            lobe.map_or("isotropic", Lobe::name)
        ),
        None => println!("no sample (zero albedo)"),
    }
}
