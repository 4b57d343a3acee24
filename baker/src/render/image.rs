//! Linear RGB images, their sRGB 8-bit PNG encoding, and side-by-side composites.

use std::path::Path;

use super::RenderError;
use crate::io::atomic::write_atomic_with;

/// A linear-RGB f32 image (radiance, scene units) with the exposure its PNG is written with.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// Row-major from the top-left pixel.
    pub pixels: Vec<[f32; 3]>,
    /// Multiplier applied to the radiance before encoding (shared by every panel of a render).
    pub exposure: f32,
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

impl Image {
    /// A black image.
    pub fn new(width: u32, height: u32, exposure: f32) -> Image {
        Image {
            width,
            height,
            pixels: vec![[0.0; 3]; (width as usize) * (height as usize)],
            exposure,
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[(y as usize) * (self.width as usize) + x as usize]
    }

    /// 8-bit sRGB bytes, RGB interleaved: exposure · L, clipped to [0, 1] (a deliberate hard
    /// clip, no tone curve: what is over-exposed shows as white), then the sRGB curve. A
    /// non-finite value (which the renderer does not produce) encodes as 0.
    pub fn to_srgb8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.pixels.len() * 3);
        for p in &self.pixels {
            for &c in p {
                let v = c * self.exposure;
                let v = if v.is_finite() {
                    v.clamp(0.0, 1.0)
                } else {
                    0.0
                };
                out.push((srgb_encode(v) * 255.0 + 0.5) as u8);
            }
        }
        out
    }

    /// The PNG file bytes (8-bit sRGB, with the sRGB chunk).
    pub fn png_bytes(&self) -> Result<Vec<u8>, RenderError> {
        let mut buf = Vec::new();
        encode_png(self, &mut buf).map_err(|e| RenderError::Png(e.to_string()))?;
        Ok(buf)
    }

    /// Write the PNG atomically (temporary file, then rename; `crate::io::atomic`).
    pub fn write_png(&self, path: &Path) -> Result<(), RenderError> {
        write_atomic_with(path, |w| {
            encode_png(self, w).map_err(|e| std::io::Error::other(e.to_string()))
        })
        .map_err(|source| RenderError::Write {
            path: path.display().to_string(),
            source,
        })
    }
}

fn encode_png<W: std::io::Write>(img: &Image, w: W) -> Result<(), png::EncodingError> {
    let mut enc = png::Encoder::new(w, img.width, img.height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = enc.write_header()?;
    writer.write_image_data(&img.to_srgb8())?;
    writer.finish()
}

/// Panels side by side, `columns` per row, separated by `gap` pixels of black. Every image
/// must have the same size and exposure.
pub fn composite(images: &[&Image], columns: usize, gap: u32) -> Result<Image, RenderError> {
    let Some(first) = images.first() else {
        return Err(RenderError::Composite("no images".into()));
    };
    if columns == 0 {
        return Err(RenderError::Composite("columns must be at least 1".into()));
    }
    for im in images {
        if im.width != first.width || im.height != first.height {
            return Err(RenderError::Composite(format!(
                "panel sizes differ: {}x{} and {}x{}",
                first.width, first.height, im.width, im.height
            )));
        }
        if im.exposure != first.exposure {
            return Err(RenderError::Composite(format!(
                "panel exposures differ: {} and {}",
                first.exposure, im.exposure
            )));
        }
    }
    let rows = images.len().div_ceil(columns);
    let cols = columns.min(images.len());
    let (w, h) = (first.width, first.height);
    let out_w = cols as u32 * w + (cols as u32 - 1) * gap;
    let out_h = rows as u32 * h + (rows as u32 - 1) * gap;
    let mut out = Image::new(out_w, out_h, first.exposure);
    for (k, im) in images.iter().enumerate() {
        let (cx, cy) = ((k % columns) as u32, (k / columns) as u32);
        let (x0, y0) = (cx * (w + gap), cy * (h + gap));
        for y in 0..h {
            let dst = ((y0 + y) * out_w + x0) as usize;
            let src = (y * w) as usize;
            out.pixels[dst..dst + w as usize].copy_from_slice(&im.pixels[src..src + w as usize]);
        }
    }
    Ok(out)
}
