//! White-furnace table of the baseline models (σa = 0, alpha = 0) over the furnace grid of the model tests:
//! `cargo run --release -p fiberlut-bake --example furnace_table`. docs/models.md records it.
use fiberlut::Rgb;
use fiberlut_bake::model::registry::{build, ModelKind, ModelOptions};
use fiberlut_bake::FiberParams;
use rayon::prelude::*;

fn main() {
    let betas = [0.1, 0.3, 0.5, 0.7, 0.9];
    let thetas = [0.0f64, 30.0, 60.0, 85.0];
    for kind in [
        ModelKind::Deon11,
        ModelKind::Marschner03,
        ModelKind::Chiang16,
    ] {
        println!("\n{} total albedo (rows beta_m, columns theta_i; worst over beta_n in brackets for deon11 and chiang16)", kind.name());
        for &bm in &betas {
            let bns: &[f64] = if kind == ModelKind::Marschner03 {
                &[0.3]
            } else {
                &betas
            };
            let row: Vec<String> = thetas
                .par_iter()
                .map(|&t| {
                    let w: Vec<f64> = bns
                        .iter()
                        .map(|&bn| {
                            let p = FiberParams {
                                beta_m: bm,
                                beta_n: bn,
                                alpha: 0.0,
                                sigma_a: Rgb::zero(),
                                ..FiberParams::default()
                            };
                            let m = build(kind, &p, ModelOptions::default()).unwrap();
                            m.albedo(t.to_radians())
                                .iter()
                                .fold(Rgb::zero(), |a, x| a + *x)
                                .0[0]
                        })
                        .collect();
                    let worst = w
                        .iter()
                        .copied()
                        .max_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()))
                        .unwrap();
                    format!("{worst:.4}")
                })
                .collect();
            println!("  beta_m {bm}: {}", row.join("  "));
        }
    }
}
