//! Hard cases stay stable; an unstable run is caught by the detector with the
//! right cause and leaves its good rows intact.

use rbc_sph::run::{run, BackendChoice, RunOptions};
use rbc_sph::validate::HARD;
use rbc_sph::{Error, Plan, Scene};
use std::process::Command;

/// Twenty steps of every hard case on one backend: no blow-up, no leakage.
fn hard_cases_briefly(backend: BackendChoice) {
    for (path, text) in HARD {
        let scene = Scene::from_str(text, path, &[]).unwrap();
        let geo = rbc_sph::scene::seed::geometry(&scene);
        let (st, rings) = rbc_sph::scene::seed::seed(&scene);
        let dt = Plan::new(&scene, &rings, &st, &geo).dt;
        let opts = RunOptions {
            until: Some(20.0 * dt),
            backend,
            ..RunOptions::default()
        };
        let o = run(&scene, &opts).unwrap_or_else(|e| panic!("{path} on {backend:?}: {e}"));
        assert_eq!(o.summary.steps, 20, "{path}");
        for c in &o.summary.metrics.cells {
            assert_eq!(c.max_leakage, 0, "{path}: leakage");
            // Twenty steps cannot stretch a healthy membrane by 1 %.
            assert!(
                c.max_perimeter_drift < 0.01,
                "{path}: perimeter drift {}",
                c.max_perimeter_drift
            );
        }
    }
}

#[test]
fn hard_cases_step_on_cpu() {
    hard_cases_briefly(BackendChoice::Cpu);
}

#[test]
fn hard_cases_step_on_gpu() {
    hard_cases_briefly(BackendChoice::Gpu);
}

#[test]
fn three_times_the_viscous_limit_is_caught() {
    // Poiseuille is viscous-limited (Δt ≤ 0.125 h²/ν); at 3× the explicit
    // diffusion step is unstable and the speed runs away.
    let text = include_str!("../cases/poiseuille.toml");
    let scene = Scene::from_str(text, "poiseuille.toml", &["run.dt=3.375e-4".into()]).unwrap();
    match run(&scene, &RunOptions::default()) {
        Err(Error::BlowUp {
            step,
            time,
            cause,
            limit,
            ..
        }) => {
            assert!(step > 0 && time > 0.0);
            assert!(
                cause.contains("exceeds the sound speed") || cause.contains("non-finite"),
                "{cause}"
            );
            assert!(
                limit.starts_with("viscous"),
                "the likely limit should be the viscous one: {limit}"
            );
        }
        Ok(_) => panic!("a run at 3× the viscous limit finished"),
        Err(e) => panic!("wrong error: {e}"),
    }
}

#[test]
fn blow_up_exits_3_and_keeps_the_good_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bu");
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            "cases/poiseuille.toml",
            "--backend",
            "cpu",
            "--frames",
            "0",
            "--set",
            "run.dt=3.375e-4",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        r.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let err = String::from_utf8_lossy(&r.stderr);
    let line = err.lines().last().unwrap();
    for word in [
        "blow-up at step",
        "t = ",
        "particle",
        "likely limit: viscous",
    ] {
        assert!(line.contains(word), "`{word}` not in `{line}`");
    }
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(
        !rows.is_empty(),
        "the good rows before the blow-up are kept"
    );
    for row in rows {
        let speed: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
        assert!(
            speed.is_finite() && speed < 20.0,
            "a bad row was written: {row}"
        );
    }
    assert!(
        !out.join("summary.json").exists(),
        "no summary for a run that did not finish"
    );
}
