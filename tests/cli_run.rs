//! `rbc-sph run` writes metrics.csv and summary.json with the keys other tools rely on.

use std::process::Command;

#[test]
fn run_writes_metrics_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            "cases/poiseuille.toml",
            "--backend",
            "cpu",
            "--until",
            "0.05",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("plan: sort"),
        "the Plan is printed at the start: {err}"
    );
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("time,step,dt,max_density_error"));
    // 0.05 at observe_every 0.02 → rows at 0.02, 0.0225, 0.04, 0.045, 0.05.
    assert_eq!(lines.len(), 1 + 5, "{csv}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scene",
        "backend",
        "adapter",
        "particles",
        "steps",
        "simulated_time",
        "wall_seconds",
        "particle_steps_per_second",
        "plan",
        "metrics",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks `{key}`");
    }
    assert_eq!(s["scene"], "poiseuille");
    assert_eq!(s["backend"], "cpu");
    let t = s["simulated_time"].as_f64().unwrap();
    assert!((t - 0.05).abs() < 1e-3, "simulated_time {t}");
    let e = s["metrics"]["linf_error"].as_f64().unwrap();
    assert!(
        e > 0.0 && e < 0.05,
        "start-up error at t=0.05 is small but measured: {e}"
    );
    // The seeded lattice with its walls sums to ρ0 but for the kernel's
    // lattice-sum error (measured 2e-4); no cell, so no regions.
    let seeded = s["metrics"]["seeded_density_error"].as_f64().unwrap();
    assert!(seeded > 0.0 && seeded < 1e-3, "seeded lattice: {seeded}");
    assert!(s["metrics"]["seeded_density_error_by_region"].is_null());
    let stages: Vec<&str> = s["plan"]["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        stages.contains(&"wall_pressure") && !stages.contains(&"skalak"),
        "{stages:?}"
    );
}

#[test]
fn sweep_runs_every_variant_and_marks_the_cheapest() {
    // Two resolutions of Poiseuille start-up: one row each, the coarse one
    // faster, the fine one more accurate (the start-up error at t = 0.05 is
    // the discretisation's: 0.215 % and 0.177 % when this was written), so
    // neither is beaten on both counts and both are marked.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sw");
    let rows = rbc_sph::sweep::sweep(
        std::path::Path::new("cases/poiseuille.toml"),
        &["resolution.dx=0.025,0.0125".to_string()],
        &["run.until=0.05".to_string()],
        rbc_sph::run::BackendChoice::Cpu,
        &out,
    )
    .unwrap();
    assert_eq!(rows.len(), 2, "one row per variant");
    let (coarse, fine) = (&rows[0], &rows[1]);
    assert!(
        fine.particles > 3 * coarse.particles,
        "dx halved: {} and {} particles",
        coarse.particles,
        fine.particles
    );
    for r in &rows {
        assert!(
            r.error.is_finite() && r.error > 0.0 && r.wall_seconds > 0.0,
            "measured error and time: {r:?}"
        );
    }
    assert!(
        fine.error < coarse.error,
        "finer is more accurate: {} against {}",
        fine.error,
        coarse.error
    );
    assert!(
        coarse.pareto && fine.pareto,
        "neither run is beaten on both"
    );
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert_eq!(md.lines().count(), 2 + 2, "{md}");
    assert!(
        !md.contains("L/B") && !md.contains("NaN"),
        "no cell columns without a cell: {md}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2, "{csv}");
    assert!(out.join("sweep.png").exists());
}

/// A sweep written as jobs, run line by line through the shell (as GNU
/// parallel or a Slurm array would) and collected, gives the table a sweep
/// run in this process gives: the same variants, particles, steps and
/// errors (the CPU path is bitwise reproducible); a job not yet run is a
/// one-line error naming it.
#[test]
fn sweep_jobs_collect_to_the_same_table() {
    use rbc_sph::run::BackendChoice;
    let dir = tempfile::tempdir().unwrap();
    let (jobs, here) = (dir.path().join("jobs"), dir.path().join("here"));
    let case = std::path::Path::new("cases/poiseuille.toml");
    let vary = ["resolution.dx=0.025,0.0125".to_string()];
    let set = ["run.until=0.02".to_string()];
    let exe = std::path::Path::new(env!("CARGO_BIN_EXE_rbc-sph"));
    let n = rbc_sph::sweep::write_jobs(case, (&vary, &set), (BackendChoice::Cpu, None), &jobs, exe)
        .unwrap();
    assert_eq!(n, 2);
    let text = std::fs::read_to_string(jobs.join("jobs.txt")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(std::fs::read_to_string(jobs.join("slurm.sh"))
        .unwrap()
        .contains("--array=0-1"));
    let sh = |line: &str| Command::new("sh").args(["-c", line]).output().unwrap();
    assert!(sh(lines[0]).status.success());
    let early = rbc_sph::sweep::collect(&jobs).unwrap_err().to_string();
    assert!(
        early.contains("runs/001") && early.lines().count() == 1,
        "{early}"
    );
    assert!(sh(lines[1]).status.success());
    let merged = rbc_sph::sweep::collect(&jobs).unwrap();
    let direct = rbc_sph::sweep::sweep(case, &vary, &set, BackendChoice::Cpu, &here).unwrap();
    assert_eq!(merged.len(), direct.len());
    for (a, b) in merged.iter().zip(&direct) {
        assert_eq!(a.variant, b.variant);
        assert_eq!((a.particles, a.steps), (b.particles, b.steps));
        assert_eq!(a.error, b.error, "the same runs give the same error");
    }
    assert!(jobs.join("sweep.md").is_file());
}

#[test]
fn a_channel_run_prints_its_parachute_and_a_shear_run_does_not() {
    // The end-of-run summary gives a channel cell's parachute figures (the
    // scene is driven by a body force), and keeps them out of shear runs,
    // where they mean nothing.
    let printed = |case: &str| {
        let dir = tempfile::tempdir().unwrap();
        let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
            .args([
                "run",
                case,
                "--backend",
                "cpu",
                "--until",
                "0.02",
                "--frames",
                "0",
                "--out",
            ])
            .arg(dir.path().join("o"))
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout).to_string()
    };
    let channel = printed("cases/channel-coarse.toml");
    assert!(
        channel.contains("cell 0: parachute depth +") && channel.contains("centre thickness"),
        "{channel}"
    );
    let shear = printed("cases/shear-coarse.toml");
    assert!(
        shear.contains("cell 0: L/B") && !shear.contains("parachute"),
        "{shear}"
    );
    assert!(
        shear.contains("on the membrane") && shear.contains("farther away"),
        "a run with a cell prints where its density error sits: {shear}"
    );
}

#[test]
fn a_cell_run_splits_its_density_error_by_region() {
    // The three regions partition the fluid and membrane particles, so the
    // largest of their maxima is the run's max_density_error, bit for bit,
    // and metrics.csv carries the three columns.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            "cases/shear-coarse.toml",
            "--backend",
            "cpu",
            "--until",
            "0.1",
        ])
        .args(["--frames", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let m = &s["metrics"];
    let d = &m["max_density_error_by_region"];
    let parts: Vec<f64> = ["membrane", "near_membrane", "away"]
        .iter()
        .map(|k| d[k].as_f64().unwrap_or_else(|| panic!("no {k} in {d}")))
        .collect();
    assert!(
        parts.iter().all(|&x| x > 0.0),
        "every region has an error: {parts:?}"
    );
    let largest = parts.iter().cloned().fold(0.0, f64::max);
    assert_eq!(
        largest,
        m["max_density_error"].as_f64().unwrap(),
        "{parts:?}"
    );
    // The root mean square is the largest over the rows of metrics.csv's
    // column (printed to 7 digits), and never above the row's largest error.
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (c_rms, c_max) = (col("rms_density_error"), col("max_density_error"));
    let mut rms_largest: f64 = 0.0;
    for l in lines {
        let v: Vec<&str> = l.split(',').collect();
        let (rms, max): (f64, f64) = (v[c_rms].parse().unwrap(), v[c_max].parse().unwrap());
        assert!(
            rms > 0.0 && rms <= max,
            "rms {rms} against largest {max} in {l}"
        );
        rms_largest = rms_largest.max(rms);
    }
    let rms = m["rms_density_error"].as_f64().unwrap();
    assert!(
        (rms - rms_largest).abs() <= 1e-6 * rms,
        "summary {rms} against the csv's {rms_largest}"
    );
    // The seeded state (before any step) is split the same way.
    let sd = &m["seeded_density_error_by_region"];
    let seeded_largest = ["membrane", "near_membrane", "away"]
        .iter()
        .map(|k| {
            sd[k]
                .as_f64()
                .unwrap_or_else(|| panic!("no seeded {k} in {sd}"))
        })
        .fold(0.0, f64::max);
    assert_eq!(
        seeded_largest,
        m["seeded_density_error"].as_f64().unwrap(),
        "{sd}"
    );
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with("density_error_membrane,density_error_near_membrane,density_error_away"),
        "{csv}"
    );
}
