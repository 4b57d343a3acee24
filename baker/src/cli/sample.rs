//! `fiberlut sample --lut FILE --theta-i D --count N [--seed S] --csv`: importance samples
//! of a baked table, drawn by the runtime's exact sampler.

use std::io::Write;
use std::path::PathBuf;

use super::lut::TableArgs;
use super::source::with_table;
use anyhow::bail;
use clap::Args;

#[derive(Args, Debug)]
pub struct SampleArgs {
    /// A baked .flut table (analytic models are sampled through their tables)
    #[arg(long)]
    pub lut: PathBuf,
    #[command(flatten)]
    pub table: TableArgs,
    /// Incident longitudinal angle, degrees
    #[arg(long = "theta-i", allow_hyphen_values = true)]
    pub theta_i: f64,
    /// Number of samples
    #[arg(long, default_value_t = 16)]
    pub count: u64,
    /// Seed of the sample sequence
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print CSV (the only output format; the flag is accepted for the contract's sake)
    #[arg(long)]
    pub csv: bool,
}

/// Most samples one call prints.
pub const MAX_COUNT: u64 = 100_000_000;

/// Run `fiberlut sample`.
pub fn run(args: SampleArgs) -> anyhow::Result<()> {
    if !args.theta_i.is_finite() || args.theta_i.abs() > 90.0 {
        bail!(
            "invalid theta_i: {} degrees (must lie in [-90, 90])",
            args.theta_i
        );
    }
    if args.count == 0 || args.count > MAX_COUNT {
        bail!(
            "invalid count: {} (must lie in [1, {MAX_COUNT}])",
            args.count
        );
    }
    with_table(&args.lut, &args.table, |t| {
        let stdout = std::io::stdout();
        let mut out = std::io::BufWriter::new(stdout.lock());
        writeln!(
            out,
            "theta_o,phi,lobe,pdf,s_r,s_g,s_b,weight_r,weight_g,weight_b"
        )?;
        let mut st = fiberlut::rng::SplitMix64::new(args.seed);
        let ti = args.theta_i.to_radians() as f32;
        for _ in 0..args.count {
            let u = [0, 1, 2].map(|_| st.next_f64() as f32);
            // No sample where the table scatters no energy at θi (every lobe is black).
            let Some(s) = t.material.sample(&t.query, ti, u) else {
                bail!(
                    "the table has zero albedo at theta_i = {}: nothing to sample",
                    args.theta_i
                );
            };
            let (v, w) = (s.value.0, s.weight.0);
            writeln!(
                out,
                "{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                s.theta_o.to_degrees(),
                s.phi.to_degrees(),
                s.lobe.map_or("isotropic", |l| l.name()),
                s.pdf,
                v[0],
                v[1],
                v[2],
                w[0],
                w[1],
                w[2]
            )?;
        }
        out.flush()?;
        Ok(())
    })
}
