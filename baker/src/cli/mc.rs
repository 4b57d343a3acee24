//! `fiberlut mc`: the Monte Carlo ground truth at one θi (docs/cli.md).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::Args;
use fiberlut::Lobe;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::mc::{self, fit::fit_all, path::Projection, path::Scattering, McConfig};

/// Arguments of `fiberlut mc`. Angles in degrees.
#[derive(Args, Debug, Clone)]
pub struct McArgs {
    /// Incidence angle θi, degrees.
    #[arg(long = "theta-i", allow_hyphen_values = true)]
    pub theta_i: f64,
    /// Material parameters (the simulation reads eta, beta, alpha and the absorption given
    /// as --sigma-a, --eumelanin/--pheomelanin or --color).
    #[command(flatten)]
    pub params: super::params::ParamArgs,
    /// Number of paths (at least 64).
    #[arg(long)]
    pub paths: u64,
    /// Seed of the counter-based random numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Histogram bins in sin θo over [−1, 1].
    #[arg(long = "bins-theta-o", default_value_t = 64)]
    pub bins_theta_o: usize,
    /// Bins in |φ| over [0°, 180°].
    #[arg(long = "bins-phi", default_value_t = 36)]
    pub bins_phi: usize,
    /// Which normal measures the power an interface intercepts: `macro` (docs/theory.md §3.1,
    /// energy-exact) or `meso` (the tilted scale faces; reciprocal for any alpha). Equal at
    /// alpha = 0; see docs/mc.md.
    #[arg(long, default_value = "macro", value_parser = ["macro", "meso"])]
    pub projection: String,
    /// Light transport on the microsurface of each interface: `multiple` (the Smith random
    /// walk, energy-conserving) or `single` (one facet, light masked by the microsurface is
    /// lost); see docs/mc.md.
    #[arg(long, default_value = "multiple", value_parser = ["multiple", "single"])]
    pub scattering: String,
    /// Write the per-lobe histograms of S (1/sr) to this OpenEXR file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON document (docs/cli.md) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Build the library configuration from the command line (degrees → radians).
pub fn config(args: &McArgs) -> anyhow::Result<McConfig> {
    if !args.theta_i.is_finite() || args.theta_i.abs() > 90.0 {
        bail!(
            "invalid theta_i: {} degrees (must lie in [-90, 90])",
            args.theta_i
        );
    }
    let params = args.params.resolve()?;
    let cfg = McConfig {
        theta_i: args
            .theta_i
            .to_radians()
            .clamp(-core::f64::consts::FRAC_PI_2, core::f64::consts::FRAC_PI_2),
        params,
        paths: args.paths,
        seed: args.seed,
        bins_theta_o: args.bins_theta_o,
        bins_phi: args.bins_phi,
        projection: if args.projection == "meso" {
            Projection::Meso
        } else {
            Projection::Macro
        },
        scattering: Scattering::from_name(&args.scattering).unwrap_or_default(),
    };
    cfg.validate()?;
    Ok(cfg)
}

/// Run `fiberlut mc`.
pub fn run(args: McArgs) -> anyhow::Result<()> {
    let cfg = config(&args)?;
    let bar = ProgressBar::with_draw_target(Some(cfg.paths), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% {per_sec} eta {eta}")
            .expect("valid template"),
    );
    let start = Instant::now();
    let result = mc::simulate(&cfg, &|n| bar.inc(n))?;
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(out) = &args.out {
        mc::exr_out::write_histograms(&result, out)
            .with_context(|| format!("writing --out {}", out.display()))?;
    }
    if args.json {
        return emit(&format!("{}\n", mc::json::to_json(&result, seconds)));
    }
    emit(&table(&result, seconds))
}

/// Write to stdout; a closed pipe (`fiberlut mc … | head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|()| o.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("writing stdout"),
        _ => Ok(()),
    }
}

macro_rules! wl {
    ($o:expr, $($t:tt)*) => {{ use std::fmt::Write as _; let _ = writeln!($o, $($t)*); }};
}
macro_rules! w {
    ($o:expr, $($t:tt)*) => {{ use std::fmt::Write as _; let _ = write!($o, $($t)*); }};
}

fn table(r: &mc::McResult, seconds: f64) -> String {
    let mut out = String::new();
    let c = &r.config;
    let p = &c.params;
    wl!(
        out,
        "mc  theta_i = {:.3}°  eta = {}  beta = {}  alpha = {}°  sigma_a = {:?}  projection = {}  scattering = {}",
        c.theta_i.to_degrees(),
        p.eta,
        p.beta,
        crate::mc::json::deg(p.alpha),
        p.sigma_a.0,
        c.projection.name(),
        c.scattering.name()
    );
    wl!(
        out,
        "    {} paths, seed {}, {:.3} s ({:.2} M paths/s)",
        c.paths,
        c.seed,
        seconds,
        c.paths as f64 / seconds.max(1e-12) / 1e6
    );
    out.push('\n');
    wl!(
        out,
        "lobe   albedo (r, g, b)                      stderr (mean of rgb)"
    );
    let mean = |x: [f64; 3]| (x[0] + x[1] + x[2]) / 3.0;
    for l in Lobe::ALL {
        let a = r.lobe(l);
        wl!(
            out,
            "{:<5}  {:>10.6} {:>10.6} {:>10.6}   {:>10.2e}",
            l.name(),
            a.albedo[0],
            a.albedo[1],
            a.albedo[2],
            mean(a.stderr)
        );
    }
    let t = r.total_albedo();
    wl!(
        out,
        "{:<5}  {:>10.6} {:>10.6} {:>10.6}",
        "total",
        t[0],
        t[1],
        t[2]
    );
    wl!(
        out,
        "{:<5}  {:>10.6} {:>10.6} {:>10.6}   {:>10.2e}",
        "lost",
        r.lost[0],
        r.lost[1],
        r.lost[2],
        mean(r.lost_stderr)
    );
    let mut rest = mean(r.lost);
    w!(out, "lost by cause (mean of rgb):");
    for cause in crate::mc::path::Cause::ALL {
        let v = mean(r.lost_by_cause[cause as usize]);
        rest -= v;
        if v != 0.0 {
            w!(out, " {}={:.5}", cause.name(), v);
        }
    }
    wl!(out, " weight_complement={rest:.5}");
    out.push('\n');
    wl!(
        out,
        "per |phi| bin: N_p (per unit phi, mean of rgb), fitted cone (deg), sqrt(v) (rad)"
    );
    w!(out, "{:>13}", "phi");
    for l in Lobe::ALL {
        w!(
            out,
            " | {:>9} {:>7} {:>6}",
            format!("N_{}", l.name()),
            "cone",
            "sd"
        );
    }
    out.push('\n');
    let fits = fit_all(r);
    for j in 0..c.bins_phi {
        let (lo, hi) = r.phi_edges(j);
        w!(out, "{:>6.1}-{:>6.1}", lo.to_degrees(), hi.to_degrees());
        for f in &fits {
            match &f[j] {
                Some(f) => w!(
                    out,
                    " | {:>9.5} {:>7.2} {:>6.4}",
                    f.n.mean(),
                    f.cone.to_degrees(),
                    f.v.sqrt()
                ),
                None => w!(out, " | {:>9} {:>7} {:>6}", "0", "-", "-"),
            }
        }
        out.push('\n');
    }
    out
}
