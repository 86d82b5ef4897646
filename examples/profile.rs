//! Print the x-velocity profile of a validation case at its end against the exact solution.
//! `cargo run --release --example profile -- cases/couette.toml [key=value...]`

use rbc_sph::run::{run, RunOptions};
use rbc_sph::state::Kind;
use rbc_sph::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::load(std::path::Path::new(&args[0]), &args[1..])?;
    let o = run(&scene, &RunOptions::default())?;
    let s = &o.state;
    let mut rows: Vec<(f64, f64, f64)> = (0..s.len())
        .filter(|&i| Kind::from_u32(s.kind[i]).is_moving())
        .map(|i| {
            let ex = rbc_sph::analysis::exact_velocity(&scene, s.pos[i], s.time)
                .map(|e| e.0[0])
                .unwrap_or(0.0);
            (s.pos[i][1], s.vel[i][0], ex)
        })
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (y, v, e) in rows.iter().step_by(rows.len() / 60 + 1) {
        println!("{y:.4} {v:.6} {e:.6} {:+.3e}", v - e);
    }
    Ok(())
}
