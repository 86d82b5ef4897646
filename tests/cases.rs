//! Every scene in `cases/` and `cases/network/` loads, and steps a few times without a blow-up
//! ("cases are data": a broken case fails here, not in a user's hands).

use rbc_sph::run::{run, BackendChoice, RunOptions};
use rbc_sph::Scene;

#[test]
fn every_case_loads_and_steps() {
    let mut names = Vec::new();
    for dir in ["cases", "cases/network"] {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                names.push(path);
            }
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

#[test]
fn shear_drift_adds_one_velocity_to_every_particle() {
    // `flow.drift` is a Galilean shift: every particle, walls included,
    // starts with the undrifted velocity plus the drift, at the same place.
    let path = std::path::Path::new("cases/shear-coarse.toml");
    let plain = Scene::load(path, &[]).unwrap();
    let drifted = Scene::load(path, &["flow.drift=8".to_string()]).unwrap();
    let (a, _) = rbc_sph::scene::seed::seed(&plain);
    let (b, _) = rbc_sph::scene::seed::seed(&drifted);
    assert_eq!(a.pos, b.pos, "the drift moves no particle at the start");
    let wall = rbc_sph::state::Kind::Wall as u32;
    let walls = a.kind.iter().filter(|&&k| k == wall).count();
    assert!(walls > 0, "the shear twin has walls");
    for (i, (va, vb)) in a.vel.iter().zip(&b.vel).enumerate() {
        assert!(
            (vb[0] - va[0] - 8.0).abs() < 1e-12 && vb[1] == va[1],
            "particle {i} (kind {}): {va:?} became {vb:?}",
            a.kind[i]
        );
    }
}
