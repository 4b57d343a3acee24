//! A small CPU fiber renderer: a lit lock of fibers drawn with four scattering functions
//! side by side (docs/render.md).
//!
//! The panels share the scene, the material parameters, the lights, the estimator, the
//! sample count and the random numbers, so their differences are the models':
//!
//! 1. `chiang16`: the separable far-field chiang16 (pbrt-v4's hair BSDF), with β_m and β_n
//!    mapped from the Beckmann β ([`chiang16_roughness`]);
//! 2. `deon14`: the analytic non-separable deon14;
//! 3. `deon14_table`: a deon14 lobe table baked in-process at the default resolution;
//! 4. `mc_table`: the Monte-Carlo-fitted table read from a `.flut` file.
//!
//! The material is the MC table's own: its parameters are read from the file's metadata, so
//! every panel uses exactly the parameters the MC table was baked from.

pub mod bvh;
pub mod camera;
pub mod image;
pub mod integrator;
pub mod light;
pub mod scene;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::FiberParams;
use fiberlut::format::Param;
use fiberlut::{AlignedBytes, Lut, Rgb};
use glam::Vec3A;

use self::bvh::Bvh;
use self::camera::Camera;
pub use self::image::{composite, Image};
use self::integrator::{Estimator, Integrator, Lighting};
use self::light::{PointLight, Sky};
use self::scene::{LockParams, Scene};
use crate::model::registry::{build, ModelKind, ModelOptions};
use crate::model::ModelError;
use crate::scatter::{Model, Scatter, Table};

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("invalid render setting {name}: {message}")]
    Config { name: &'static str, message: String },
    #[error("cannot read table {path}: {source}")]
    ReadTable {
        path: String,
        source: std::io::Error,
    },
    #[error("table {path}: {message}")]
    BadTable { path: String, message: String },
    #[error("material parameters: {0}")]
    Model(#[from] ModelError),
    #[error("baking the deon14 table: {0}")]
    Bake(String),
    #[error("cannot write {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error("PNG encoding: {0}")]
    Png(String),
    #[error("composite: {0}")]
    Composite(String),
}

/// What to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderConfig {
    /// Image size in pixels, each in [1, 8192].
    pub width: u32,
    pub height: u32,
    /// Camera samples per pixel, in [1, 65536].
    pub samples_per_pixel: u32,
    pub seed: u64,
    /// The MC-fitted table (its first material is used; its parameters define the material).
    pub mc_table: PathBuf,
    /// Uniform environment directions per fiber vertex, in [1, 1024].
    pub env_samples: u32,
    /// Fiber-to-fiber bounces after the first hit, at most 8.
    pub bounces: u32,
    /// Multiplier on radiance before the sRGB encoding, shared by every panel (> 0).
    pub exposure: f32,
}

impl RenderConfig {
    /// The shipped MC table, `luts/default/mc_medium_brown.flut` of this workspace.
    pub fn default_mc_table() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../luts/default/mc_medium_brown.flut")
    }

    /// Small and fast, for the report: 160×120, 4 spp.
    pub fn preview() -> RenderConfig {
        RenderConfig {
            width: 160,
            height: 120,
            samples_per_pixel: 4,
            ..RenderConfig::default()
        }
    }

    fn validate(&self) -> Result<(), RenderError> {
        let bad = |name: &'static str, message: String| Err(RenderError::Config { name, message });
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if !(1..=8192).contains(&v) {
                return bad(name, format!("{v} must lie in [1, 8192]"));
            }
        }
        if !(1..=65536).contains(&self.samples_per_pixel) {
            return bad(
                "samples_per_pixel",
                format!("{} must lie in [1, 65536]", self.samples_per_pixel),
            );
        }
        if !(1..=1024).contains(&self.env_samples) {
            return bad(
                "env_samples",
                format!("{} must lie in [1, 1024]", self.env_samples),
            );
        }
        if self.bounces > 8 {
            return bad("bounces", format!("{} must be at most 8", self.bounces));
        }
        if !(self.exposure.is_finite() && self.exposure > 0.0) {
            return bad(
                "exposure",
                format!("{} must be finite and positive", self.exposure),
            );
        }
        Ok(())
    }
}

impl Default for RenderConfig {
    /// The example's full quality: 480×360, 8 spp, 2 environment samples, 1 bounce.
    fn default() -> Self {
        RenderConfig {
            width: 480,
            height: 360,
            samples_per_pixel: 8,
            seed: 1,
            mc_table: RenderConfig::default_mc_table(),
            env_samples: 2,
            bounces: 1,
            exposure: 1.5,
        }
    }
}

/// One panel of a view.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// `chiang16`, `deon14`, `deon14_table` or `mc_table`.
    pub name: &'static str,
    /// A one-line description for captions.
    pub label: String,
    pub image: Image,
    /// Wall time of this panel's render, seconds (not part of the image).
    pub seconds: f64,
}

/// One lighting setup with its four panels.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// `front` (light on the camera side) or `back` (light behind the fibers, toward the
    /// camera).
    pub name: &'static str,
    pub panels: Vec<Panel>,
}

impl View {
    /// The four panels as a 2×2 composite with a 4-pixel black gap.
    pub fn composite(&self) -> Result<Image, RenderError> {
        let imgs: Vec<&Image> = self.panels.iter().map(|p| &p.image).collect();
        composite(&imgs, 2, 4)
    }
}

/// chiang16's (β_m, β_n) for a Beckmann β: the project's one mapping,
/// [`crate::model::roughness::pbrt_from_beckmann`].
pub fn chiang16_roughness(beta: f64) -> (f64, f64) {
    crate::model::roughness::pbrt_from_beckmann(beta)
}

/// A `.flut` file read into an aligned buffer.
pub fn read_table(path: &Path) -> Result<AlignedBytes, RenderError> {
    let bytes = std::fs::read(path).map_err(|source| RenderError::ReadTable {
        path: path.display().to_string(),
        source,
    })?;
    let aligned = AlignedBytes::copy_from(&bytes);
    Lut::from_bytes(aligned.as_bytes()).map_err(|e| RenderError::BadTable {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(aligned)
}

/// The fiber parameters recorded in a table's metadata (`eta`, `beta`, `alpha`, `sigma_a`;
/// the pbrt roughnesses are recomputed from β by [`chiang16_roughness`]).
pub fn table_params(params: &[Param], path: &Path) -> Result<FiberParams, RenderError> {
    let get = |name: &str, n: usize| -> Result<Vec<f64>, RenderError> {
        match params.iter().find(|p| p.name == name) {
            Some(p) if p.values.len() == n => Ok(p.values.clone()),
            Some(p) => Err(RenderError::BadTable {
                path: path.display().to_string(),
                message: format!(
                    "parameter {name} has {} values; the renderer needs a table baked at one value ({n})",
                    p.values.len()
                ),
            }),
            None => Err(RenderError::BadTable {
                path: path.display().to_string(),
                message: format!("the metadata records no parameter {name}"),
            }),
        }
    };
    let s = get("sigma_a", 3)?;
    let beta = get("beta", 1)?[0];
    let (beta_m, beta_n) = chiang16_roughness(beta);
    let p = FiberParams {
        eta: get("eta", 1)?[0],
        beta,
        beta_m,
        beta_n,
        alpha: get("alpha", 1)?[0],
        sigma_a: Rgb::new(s[0], s[1], s[2]),
    };
    p.validate().map_err(ModelError::from)?;
    Ok(p)
}

/// A deon14 lobe table of `p`, baked in-process exactly as `fiberlut bake` bakes a
/// `model = "deon14"` material at the default resolution (manifest entry → plan →
/// compute::compute → build_flut). Returns the file bytes and the resolution (θi × φ nodes).
pub fn bake_deon14_table(p: &FiberParams) -> Result<(AlignedBytes, (usize, usize)), RenderError> {
    let d = crate::bake::plan::DEFAULT_LOBE_RESOLUTION;
    let bytes = crate::bake::inline::model_table(
        ModelKind::Deon14,
        p,
        fiberlut::Representation::Lobe,
        d.theta_i,
        d.phi,
        0,
    )
    .map_err(RenderError::Bake)?;
    // The manifest takes alpha in degrees: check that the round trip kept the parameters.
    let lut = Lut::from_bytes(bytes.as_bytes())
        .map_err(|e| RenderError::Bake(format!("the baked table does not load: {e}")))?;
    let b = table_params(&lut.materials()[0].meta().params, Path::new("<render>"))?;
    let close = |a: f64, c: f64| (a - c).abs() <= 1e-12 * c.abs().max(1.0);
    if !(close(b.eta, p.eta)
        && close(b.beta, p.beta)
        && close(b.alpha, p.alpha)
        && b.sigma_a == p.sigma_a)
    {
        return Err(RenderError::Bake(format!(
            "planned parameters {b:?} differ from {p:?}"
        )));
    }
    Ok((bytes, (d.theta_i, d.phi)))
}

/// The camera, shared by both views, for a `width` × `height` image.
pub fn camera(width: u32, height: u32) -> Camera {
    Camera::look_at(
        Vec3A::new(0.0, -0.1, 4.0),
        Vec3A::new(0.0, -0.1, 0.0),
        Vec3A::Y,
        38f32.to_radians(),
        width,
        height,
    )
}

/// The environment of both views: a dim sky over a dark ground.
pub fn sky() -> Sky {
    Sky {
        zenith: Vec3A::new(0.06, 0.08, 0.13),
        horizon: Vec3A::new(0.05, 0.05, 0.05),
        ground: Vec3A::new(0.015, 0.012, 0.01),
    }
}

/// The two views' lights: `front` has the point light above and to the right of the camera;
/// `back` has it behind the lock, facing the camera (the TT glow).
pub fn lighting(view: &str) -> Lighting {
    // The back light is dimmer: the TT glow it produces would otherwise clip to white at
    // the shared exposure and hide its colour.
    let (position, intensity) = match view {
        "front" => (Vec3A::new(1.3, 1.4, 4.4), 60.0),
        _ => (Vec3A::new(0.35, 0.35, -3.6), 25.0),
    };
    Lighting {
        point: PointLight {
            position,
            intensity: Vec3A::splat(intensity),
        },
        sky: sky(),
    }
}

/// Render both views, four panels each (see the module documentation).
pub fn render_views(cfg: &RenderConfig) -> Result<Vec<View>, RenderError> {
    cfg.validate()?;
    let mc_bytes = read_table(&cfg.mc_table)?;
    let mc_lut = Lut::from_bytes(mc_bytes.as_bytes()).map_err(|e| RenderError::BadTable {
        path: cfg.mc_table.display().to_string(),
        message: e.to_string(),
    })?;
    let mc = mc_lut
        .materials()
        .first()
        .ok_or_else(|| RenderError::BadTable {
            path: cfg.mc_table.display().to_string(),
            message: "the file holds no material".into(),
        })?;
    let params = table_params(&mc.meta().params, &cfg.mc_table)?;
    let chiang = build(ModelKind::Chiang16, &params, ModelOptions::default())?;
    let deon = build(ModelKind::Deon14, &params, ModelOptions::default())?;
    let (d_bytes, (ni, nphi)) = bake_deon14_table(&params)?;
    let d_lut = Lut::from_bytes(d_bytes.as_bytes())
        .map_err(|e| RenderError::Bake(format!("the baked table does not load: {e}")))?;
    let d_mat = &d_lut.materials()[0];

    let mc_name = mc.name().to_string();
    let panels: [(&'static str, String, &dyn Scatter); 4] = [
        (
            "chiang16",
            format!(
                "chiang16 far field (separable), beta_m {:.3}, beta_n {:.3} from beta {}",
                params.beta_m, params.beta_n, params.beta
            ),
            &Model(chiang.as_ref()),
        ),
        (
            "deon14",
            "deon14 analytic".to_string(),
            &Model(deon.as_ref()),
        ),
        (
            "deon14_table",
            format!("deon14 lobe table, {ni}x{nphi} (theta_i x phi), baked in-process"),
            &Table::full(d_mat),
        ),
        (
            "mc_table",
            format!("MC-fitted lobe table '{mc_name}' (file)"),
            &Table::full(mc),
        ),
    ];

    let scene = Scene::lock(&LockParams::default());
    let bvh = Bvh::build(&scene);
    let mut views = Vec::new();
    for name in ["front", "back"] {
        let integrator = Integrator {
            scene: &scene,
            bvh: &bvh,
            camera: camera(cfg.width, cfg.height),
            lighting: lighting(name),
            estimator: Estimator {
                samples_per_pixel: cfg.samples_per_pixel,
                env_samples: cfg.env_samples,
                bounces: cfg.bounces,
                seed: cfg.seed,
            },
        };
        let mut out = Vec::new();
        for (pname, label, bsdf) in &panels {
            let t0 = Instant::now();
            let image = integrator.render(*bsdf, cfg.width, cfg.height, cfg.exposure);
            out.push(Panel {
                name: pname,
                label: label.clone(),
                image,
                seconds: t0.elapsed().as_secs_f64(),
            });
        }
        views.push(View { name, panels: out });
    }
    Ok(views)
}

/// Write every panel as `DIR/{view}_{panel}.png` and each view's 2×2 composite as
/// `DIR/render_{view}.png` (creating DIR); returns the paths written.
pub fn write_views(views: &[View], dir: &Path) -> Result<Vec<PathBuf>, RenderError> {
    std::fs::create_dir_all(dir).map_err(|source| RenderError::Write {
        path: dir.display().to_string(),
        source,
    })?;
    let mut written = Vec::new();
    for v in views {
        for p in &v.panels {
            let path = dir.join(format!("{}_{}.png", v.name, p.name));
            p.image.write_png(&path)?;
            written.push(path);
        }
        let path = dir.join(format!("render_{}.png", v.name));
        v.composite()?.write_png(&path)?;
        written.push(path);
    }
    Ok(written)
}
