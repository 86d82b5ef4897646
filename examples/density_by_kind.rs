//! Density error by particle kind at the end of a run:
//! `cargo run --release --example density_by_kind -- cases/shear-coarse.toml [key=value...]`

use rbc_sph::run::{run, RunOptions};
use rbc_sph::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::load(std::path::Path::new(&args[0]), &args[1..])?;
    let o = run(&scene, &RunOptions::default())?;
    let s = &o.state;
    let rho0 = scene.file.fluid.density;
    for (k, name) in ["plasma", "cytoplasm", "membrane"].iter().enumerate() {
        let mut e: Vec<f64> = (0..s.len())
            .filter(|&i| s.kind[i] == k as u32)
            .map(|i| s.rho[i] / rho0 - 1.0)
            .collect();
        e.sort_by(f64::total_cmp);
        if e.is_empty() {
            continue;
        }
        let n = e.len();
        println!(
            "{name:<10} n={n:>6} min {:+.4} p1 {:+.4} median {:+.4} p99 {:+.4} max {:+.4}",
            e[0],
            e[n / 100],
            e[n / 2],
            e[n * 99 / 100],
            e[n - 1]
        );
    }
    Ok(())
}
