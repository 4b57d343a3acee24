//! The report's PNG figures, drawn with plotters into memory (text in the embedded DejaVu Sans:
//! a fresh machine has no system fonts) and written atomically.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::material::{HeatRow, Widths};
use super::pareto::ParetoPoint;

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("drawing {path}: {msg}")]
    Draw { path: String, msg: String },
    #[error("writing {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

static FONT: Once = Once::new();

/// Register the embedded font under the family name plotters asks for.
fn font() {
    FONT.call_once(|| {
        // The font is a valid TrueType file shipped inside the `dejavu` crate.
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| ())
            .expect("DejaVu Sans is a valid font");
    });
}

/// Draw into a w × h RGB canvas with `f` and write it to `path` as a PNG.
fn render(
    path: &Path,
    (w, h): (u32, u32),
    f: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    font();
    let shown = path.display().to_string();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        f(&root).map_err(|msg| PlotError::Draw {
            path: shown.clone(),
            msg,
        })?;
        root.present().map_err(|e| PlotError::Draw {
            path: shown.clone(),
            msg: e.to_string(),
        })?;
    }
    let png = encode_png(&buf, w, h).map_err(|msg| PlotError::Draw {
        path: shown.clone(),
        msg,
    })?;
    crate::io::atomic::write_atomic(path, &png).map_err(|source| PlotError::Write {
        path: shown,
        source,
    })
}

/// 8-bit RGB PNG bytes (deterministic: fixed compression settings, no timestamps).
pub fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A perceptually ordered sequential map (dark blue → teal → yellow; viridis-like control
/// points, linearly interpolated), t ∈ [0, 1].
fn sequential(t: f64) -> RGBColor {
    const P: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (P.len() - 1) as f64;
    let i = (x as usize).min(P.len() - 2);
    let f = x - i as f64;
    let l = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        l(P[i].0, P[i + 1].0),
        l(P[i].1, P[i + 1].1),
        l(P[i].2, P[i + 1].2),
    )
}

/// A diverging map: blue (−1) → white (0) → red (+1).
fn diverging(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let (r, g, b) = if t < 0.0 {
        (1.0 + t, 1.0 + t, 1.0)
    } else {
        (1.0, 1.0 - t, 1.0 - t)
    };
    let c = |x: f64| (255.0 * (0.15 + 0.85 * x)).round() as u8;
    if t < 0.0 {
        RGBColor(c(r), c(g), 255)
    } else {
        RGBColor(255, c(g), c(b))
    }
}

/// Decades shown by the value maps of a heat-map row.
pub const HEAT_DECADES: f64 = 3.0;

/// One row of heat maps over (φ, θo): the value panels on one log scale (the row's largest
/// value down [`HEAT_DECADES`] decades), the difference panels on one linear diverging scale
/// (± the row's largest value × `diff_scale`).
pub fn heat_row(path: &Path, row: &HeatRow, title: &str, diff_scale: f64) -> Result<(), PlotError> {
    let n = row.panels.len() as u32;
    let (pw, ph) = (300u32, 300u32);
    let peak = row.panels[..row.n_values]
        .iter()
        .flat_map(|p| p.1.iter())
        .cloned()
        .fold(0.0, f64::max);
    let (kk, ll) = (row.bins_theta_o, row.bins_phi);
    render(path, (pw * n, ph + 40), |root| {
        let (top, body) = root.split_vertically(40);
        top.titled(title, ("sans-serif", 18)).map_err(err)?;
        let areas = body.split_evenly((1, n as usize));
        for (p, (area, (label, values))) in areas.iter().zip(&row.panels).enumerate() {
            let is_value = p < row.n_values;
            let cap = if is_value {
                format!("{label} (log, {HEAT_DECADES} dec.)")
            } else {
                format!("{label} (±{:.0}% of peak)", 100.0 * diff_scale)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(cap, ("sans-serif", 13))
                .margin(6)
                .x_label_area_size(28)
                .y_label_area_size(34)
                .build_cartesian_2d(0f64..180f64, -90f64..90f64)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("φ (°)")
                .y_desc("θo (°)")
                .x_labels(5)
                .y_labels(7)
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| format!("{y:.0}"))
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(err)?;
            let cells = (0..kk).flat_map(|k| (0..ll).map(move |j| (k, j)));
            chart
                .draw_series(cells.map(|(k, j)| {
                    let v = values[k * ll + j];
                    let color = if is_value {
                        if v > 0.0 && peak > 0.0 {
                            sequential(1.0 + (v / peak).log10() / HEAT_DECADES)
                        } else {
                            sequential(0.0)
                        }
                    } else {
                        diverging(if peak > 0.0 {
                            v / (peak * diff_scale)
                        } else {
                            0.0
                        })
                    };
                    let s0 = -1.0 + 2.0 * k as f64 / kk as f64;
                    let s1 = -1.0 + 2.0 * (k + 1) as f64 / kk as f64;
                    let (t0, t1) = (s0.asin().to_degrees(), s1.asin().to_degrees());
                    let (p0, p1) = (
                        180.0 * j as f64 / ll as f64,
                        180.0 * (j + 1) as f64 / ll as f64,
                    );
                    Rectangle::new([(p0, t0), (p1, t1)], color.filled())
                }))
                .map_err(err)?;
        }
        Ok(())
    })
}

const SERIES: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

/// Longitudinal width √v and cone of R, TT and TRT against φ (3 rows × 2 columns); the
/// Monte Carlo as points, everything else as lines.
pub fn widths(path: &Path, w: &Widths, title: &str) -> Result<(), PlotError> {
    render(path, (1000, 960), |root| {
        let (top, body) = root.split_vertically(36);
        top.titled(title, ("sans-serif", 18)).map_err(err)?;
        let areas = body.split_evenly((3, 2));
        // One colour per contender, in order of first appearance.
        let mut whos: Vec<&str> = Vec::new();
        for c in &w.curves {
            if !whos.contains(&c.who.as_str()) {
                whos.push(&c.who);
            }
        }
        for (li, lobe) in ["r", "tt", "trt"].iter().enumerate() {
            for col in 0..2 {
                let area = &areas[2 * li + col];
                let curves: Vec<_> = w.curves.iter().filter(|c| c.lobe == *lobe).collect();
                let val = |p: &(f64, f64, f64)| if col == 0 { p.1 } else { p.2 };
                let all: Vec<f64> = curves
                    .iter()
                    .flat_map(|c| c.points.iter().map(val))
                    .filter(|x| x.is_finite())
                    .collect();
                let (mut lo, mut hi) = all
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| {
                        (a.0.min(x), a.1.max(x))
                    });
                if !lo.is_finite() {
                    (lo, hi) = (0.0, 1.0);
                }
                if col == 0 {
                    lo = 0.0;
                }
                let pad = 0.08 * (hi - lo).max(1e-3);
                let mut chart = ChartBuilder::on(area)
                    .caption(
                        format!(
                            "{} {}",
                            lobe.to_uppercase(),
                            if col == 0 {
                                "width √v (°)"
                            } else {
                                "cone θc (°)"
                            }
                        ),
                        ("sans-serif", 14),
                    )
                    .margin(8)
                    .x_label_area_size(28)
                    .y_label_area_size(44)
                    .build_cartesian_2d(0f64..180f64, (lo - pad)..(hi + pad))
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc("φ (°)")
                    .x_labels(7)
                    .x_label_formatter(&|x| format!("{x:.0}"))
                    .y_label_formatter(&|y| format!("{y:.1}"))
                    .label_style(("sans-serif", 11))
                    .draw()
                    .map_err(err)?;
                for c in curves {
                    let color = SERIES[whos.iter().position(|x| *x == c.who).unwrap_or(0) % 6];
                    let pts: Vec<(f64, f64)> = c
                        .points
                        .iter()
                        .map(|p| (p.0, val(p)))
                        .filter(|p| p.1.is_finite())
                        .collect();
                    if c.who == "Monte Carlo" {
                        chart
                            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                            .map_err(err)?
                            .label(c.who.clone())
                            .legend(move |(x, y)| Circle::new((x + 8, y), 3, color.filled()));
                    } else {
                        chart
                            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                            .map_err(err)?
                            .label(c.who.clone())
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                            });
                    }
                }
                if li == 0 && col == 0 {
                    chart
                        .configure_series_labels()
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK)
                        .label_font(("sans-serif", 11))
                        .draw()
                        .map_err(err)?;
                }
            }
        }
        Ok(())
    })
}

/// Error against run time: tables as circles whose area grows with their bytes, the analytic
/// models as labelled triangles; log–log. `error` picks the error shown.
pub fn pareto(
    path: &Path,
    points: &[ParetoPoint],
    title: &str,
    error: impl Fn(&ParetoPoint) -> Option<f64>,
) -> Result<(), PlotError> {
    let shown: Vec<(&ParetoPoint, f64)> = points
        .iter()
        .filter_map(|p| {
            error(p)
                .filter(|e| *e > 0.0 && e.is_finite())
                .map(|e| (p, e))
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for (p, e) in &shown {
        x0 = x0.min(p.eval_ns);
        x1 = x1.max(p.eval_ns);
        y0 = y0.min(*e);
        y1 = y1.max(*e);
    }
    if shown.is_empty() {
        (x0, x1, y0, y1) = (1.0, 10.0, 1e-3, 1.0);
    }
    let max_bytes = points.iter().filter_map(|p| p.bytes).max().unwrap_or(1) as f64;
    render(path, (900, 640), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (x0 / 1.6..x1 * 1.6).log_scale(),
                (y0 / 1.6..y1 * 1.6).log_scale(),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("eval time (ns per call, log)")
            .y_desc("ε (log)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.2e}"))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        for (kind, color) in [("lobe", SERIES[2]), ("dense", SERIES[1])] {
            let pts: Vec<_> = shown.iter().filter(|(p, _)| p.kind == kind).collect();
            chart
                .draw_series(pts.iter().map(|(p, e)| {
                    let b = p.bytes.unwrap_or(0) as f64 / max_bytes;
                    let r = (3.0 + 22.0 * b.sqrt()).round() as i32;
                    Circle::new((p.eval_ns, *e), r, color.mix(0.55).filled())
                }))
                .map_err(err)?
                .label(format!("{kind} tables (area ∝ bytes)"))
                .legend(move |(x, y)| Circle::new((x + 8, y), 5, color.filled()));
            chart
                .draw_series(
                    pts.iter().map(|(p, e)| {
                        Text::new(p.label.clone(), (p.eval_ns, *e), ("sans-serif", 11))
                    }),
                )
                .map_err(err)?;
        }
        let a: Vec<_> = shown.iter().filter(|(p, _)| p.kind == "analytic").collect();
        chart
            .draw_series(
                a.iter()
                    .map(|(p, e)| TriangleMarker::new((p.eval_ns, *e), 7, BLACK.filled())),
            )
            .map_err(err)?
            .label("analytic models")
            .legend(|(x, y)| TriangleMarker::new((x + 8, y), 5, BLACK.filled()));
        chart
            .draw_series(a.iter().map(|(p, e)| {
                Text::new(
                    format!("  {}", p.label),
                    (p.eval_ns, *e),
                    ("sans-serif", 12),
                )
            }))
            .map_err(err)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        Ok(())
    })
}

/// The seed's claim: R-lobe ε of deon14, the best separable model and the oracle separable
/// lobe per setting (log y).
pub fn claim(path: &Path, labels: &[String], series: &[(&str, Vec<f64>)]) -> Result<(), PlotError> {
    let all: Vec<f64> = series
        .iter()
        .flat_map(|s| s.1.iter().cloned())
        .filter(|x| *x > 0.0 && x.is_finite())
        .collect();
    let lo = all.iter().cloned().fold(f64::INFINITY, f64::min).min(1.0);
    let hi = all.iter().cloned().fold(0.0, f64::max).max(lo * 10.0);
    let n = labels.len().max(1);
    render(path, (960, 520), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "R lobe against the Monte Carlo: ε per (β, θi)",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), (lo / 1.5..hi * 1.5).log_scale())
            .map_err(err)?;
        let labels = labels.to_vec();
        chart
            .configure_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_desc("ε (noise-debiased, log)")
            .y_label_formatter(&|y| format!("{y:.2e}"))
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(err)?;
        for (si, (name, ys)) in series.iter().enumerate() {
            let color = SERIES[si % 6];
            let pts: Vec<(f64, f64)> = ys
                .iter()
                .enumerate()
                .filter(|(_, y)| **y > 0.0 && y.is_finite())
                .map(|(i, y)| (i as f64, *y))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(err)?
                .label(name.to_string())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        Ok(())
    })
}
