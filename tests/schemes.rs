//! The modern schemes with a membrane: what the paper's scheme keeps, they
//! keep too (docs/schemes.md, "The other scenes"), and what δ-SPH's
//! evolved density holds that the summed one does not ("δ-SPH").

use rbc_sph::run::{run, RunOptions};
use rbc_sph::scene::Scene;

/// The first cell's largest leakage and area change at the end of a run of
/// `text` (scene file `file`) with EDAC and the overrides `ov`.
fn edac_cell(text: &str, file: &str, ov: &[String]) -> (usize, f64) {
    let mut ov = ov.to_vec();
    ov.push("fluid.scheme=\"edac\"".to_string());
    let scene = Scene::from_str(text, file, &ov).unwrap();
    let o = run(&scene, &RunOptions::default()).unwrap();
    let c = &o.summary.metrics.cells[0];
    (c.max_leakage, c.area_change)
}

/// The coarse contraction with EDAC to U_m t/a = 2.7, past the throat: the
/// largest leakage and the area change of its cell, with `ε₊` as given.
fn edac_contraction(epsilon_positive: &str) -> (usize, f64) {
    edac_cell(
        include_str!("../cases/contraction-coarse.toml"),
        "contraction-coarse.toml",
        &[
            format!("fluid.artificial_stress_positive={epsilon_positive}"),
            "run.until=2.7".to_string(),
        ],
    )
}

/// The scene's positive-pressure artificial stress (`ε₊ = 0.2`), which holds
/// the cytoplasm in with the paper's scheme, holds it in with EDAC too.
/// Measured to 2.7: none out with it (area -9.3 %), 7 without it (area
/// -30.2 %; to 4: none and 35 out, -12.5 % and -54.1 %). Bound: no particle
/// out, as the paper's scheme keeps them all.
#[test]
fn edac_keeps_the_coarse_contractions_cytoplasm_in() {
    let (with, without) = (edac_contraction("0.2"), edac_contraction("0"));
    eprintln!("with ε₊: {with:?}; without: {without:?}");
    assert_eq!(with.0, 0, "EDAC with ε₊ leaked: {with:?}");
    // The control: without the term this scene leaks, so the check above
    // is the term's doing.
    assert!(
        without.0 > 0,
        "EDAC without ε₊ no longer leaks: {without:?}"
    );
}

/// The coarse channel's cell with EDAC to U_m t/a = 1: its area change,
/// with the pull of the cytoplasm's pressure to its EOS over `τ` or without.
fn edac_channel_area(tau: Option<&str>) -> f64 {
    let mut ov = vec!["run.until=1".to_string()];
    if let Some(t) = tau {
        ov.push(format!("fluid.edac_relaxation={t}"));
    }
    let text = include_str!("../cases/channel-coarse.toml");
    edac_cell(text, "channel-coarse.toml", &ov).1
}

/// EDAC's pressure alone lets the cell's cytoplasm compress; pulled to
/// the EOS of its summed density over τ = 0.1 it holds the area as the
/// paper's scheme does. Measured at U_m t/a = 1: -1.53 % with the pull,
/// -3.58 % without (-8.36 % at 4, where the pull keeps -1.52 %), the
/// paper's scheme -0.93 %. Bound: 2 %, between the two.
#[test]
fn edac_with_the_pull_holds_the_channel_cells_area() {
    let (pulled, free) = (edac_channel_area(Some("0.1")), edac_channel_area(None));
    eprintln!("area change with the pull {pulled:.4}, without {free:.4}");
    assert!(pulled.abs() <= 0.02, "area change {pulled} with the pull");
    // The control: without the pull the area falls beyond the bound.
    assert!(free.abs() > 0.02, "area change {free} without the pull");
}

/// The coarse shear twin to kt = 4 with the overrides `ov`: the largest
/// density error over the run and the cell's largest leakage.
fn coarse_shear(ov: &[&str]) -> (f64, usize) {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    let text = include_str!("../cases/shear-coarse.toml");
    let scene = Scene::from_str(text, "shear-coarse.toml", &ov).unwrap();
    let o = run(&scene, &RunOptions::default()).unwrap();
    let m = &o.summary.metrics;
    (m.max_density_error, m.cells[0].max_leakage)
}

/// δ-SPH's density, evolved from ρ0 with its diffusion, keeps the shear
/// cell's largest density error within the 1 % asked of a modern scheme,
/// and with its default positive-pressure artificial stress (ε₊ = 0.2; one
/// particle out here without it, four on the default scene) no particle
/// leaks. Measured: 0.69 %, none out; the paper's scheme with the same ε₊
/// 2.61 % (3.37 % without). Bound: the 1 % asked.
#[test]
fn delta_sph_holds_the_shear_cells_density_within_one_percent() {
    let delta = coarse_shear(&["fluid.scheme=\"delta-sph\""]);
    let paper = coarse_shear(&["fluid.artificial_stress_positive=0.2"]);
    eprintln!("δ-SPH {delta:?}; the paper's scheme {paper:?}");
    assert!(delta.0 <= 0.01, "δ-SPH's largest density error {}", delta.0);
    assert_eq!(delta.1, 0, "δ-SPH leaked {} particles", delta.1);
    // The control: the summed density of the same scene, with the same ε₊,
    // is beyond the bound, so the check above is δ-SPH's doing.
    assert!(
        paper.0 > 0.01,
        "the paper's scheme's density error {}",
        paper.0
    );
}

/// δ-SPH's density is a state variable, so a flow that starts with a
/// pressure (Taylor-Green) is seeded with the EOS's density for it: the
/// first evaluation then finds the exact field (Tait round trip, 1e-9 of
/// its amplitude ρ0 U²/2 allowed for), where a uniform ρ0 would give 0 and
/// launch sound waves. The paper's scheme sums its density from the lattice,
/// so its seeded density stays ρ0.
#[test]
fn delta_sph_starts_taylor_green_at_its_exact_pressure() {
    use rbc_sph::physics::eos_pressure;
    use rbc_sph::scene::seed;
    let text = include_str!("../cases/taylor-green.toml");
    let seeded_gap = |ov: &[&str]| {
        let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
        let scene = Scene::from_str(text, "taylor-green.toml", &ov).unwrap();
        let (s, _) = seed::seed(&scene);
        let f = &scene.file.fluid;
        let eos = |r: f64| eos_pressure(r, f.density, scene.sound_speed, f.background_pressure);
        let amplitude = s.p.iter().fold(0.0f64, |m, p| m.max(p.abs()));
        let gap = s
            .rho
            .iter()
            .zip(&s.p)
            .fold(0.0f64, |m, (&r, &p)| m.max((eos(r) - p).abs()));
        (gap, amplitude)
    };
    let (delta, amplitude) = seeded_gap(&["fluid.scheme=\"delta-sph\""]);
    assert!(amplitude > 0.49, "the exact field's amplitude {amplitude}");
    assert!(
        delta < 1e-9 * amplitude,
        "δ-SPH's seeded density misses the exact pressure by {delta:e}"
    );
    let (paper, _) = seeded_gap(&[]);
    assert!(paper > 0.49, "the paper's seeded density gives {paper}");
}
