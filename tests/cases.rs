//! Every scene in `cases/` loads, and steps a few times without a blow-up
//! ("cases are data": a broken case fails here, not in a user's hands).

use rbc_sph::run::{run, BackendChoice, RunOptions};
use rbc_sph::Scene;

#[test]
fn every_case_loads_and_steps() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir("cases").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            names.push(path);
        }
    }
    names.sort();
    assert!(names.len() >= 20, "found {} cases", names.len());
    for path in names {
        let scene = Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        // Five steps at the scene's own Δt.
        let dt = {
            let geo = rbc_sph::scene::seed::geometry(&scene);
            let (st, rings) = rbc_sph::scene::seed::seed(&scene);
            rbc_sph::Plan::new(&scene, &rings, &st, &geo).dt
        };
        let o = run(
            &scene,
            &RunOptions {
                until: Some(5.0 * dt),
                backend: BackendChoice::Cpu,
                ..RunOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(o.summary.steps, 5, "{}", path.display());
        let m = &o.summary.metrics;
        // Below the blow-up detector's bound (the seeded rim tips start high, src/stability.rs).
        assert!(
            m.max_density_error < rbc_sph::stability::MAX_DENSITY_ERROR,
            "{}: density error {}",
            path.display(),
            m.max_density_error
        );
        for c in &m.cells {
            assert_eq!(c.leakage, 0, "{}: leakage at the start", path.display());
        }
    }
}
