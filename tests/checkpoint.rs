//! Checkpoints: a run killed with SIGKILL (its checkpoint possibly half
//! written) resumes from the last complete checkpoint and finishes with
//! output identical to an uninterrupted run, on each backend.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
}

fn run_args(backend: &str, until: &str, out: &Path) -> Vec<String> {
    run_args_with(backend, until, out, &[])
}

/// [`run_args`] with `--set` overrides.
fn run_args_with(backend: &str, until: &str, out: &Path, set: &[&str]) -> Vec<String> {
    run_args_of("cases/shear-coarse.toml", backend, until, out, set)
}

/// [`run_args_with`] for another scene.
fn run_args_of(scene: &str, backend: &str, until: &str, out: &Path, set: &[&str]) -> Vec<String> {
    [
        "run",
        scene,
        "--backend",
        backend,
        "--until",
        until,
        "--checkpoint-every",
        "0.1",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .chain(
        set.iter()
            .flat_map(|s| ["--set".to_string(), s.to_string()]),
    )
    .collect()
}

fn checkpoint_time(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["state"]["time"].as_f64()
}

fn kill_and_resume(backend: &str, until: &str) {
    kill_and_resume_with(backend, until, &[])
}

fn kill_and_resume_with(backend: &str, until: &str, set: &[&str]) {
    kill_and_resume_of("cases/shear-coarse.toml", backend, until, set)
}

fn kill_and_resume_of(scene: &str, backend: &str, until: &str, set: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let ok = bin()
        .args(run_args_of(scene, backend, until, &a, set))
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );

    let mut child = bin()
        .args(run_args_of(scene, backend, until, &b, set))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    // Wait for the second checkpoint, then kill without warning.
    while checkpoint_time(&b).is_none_or(|t| t < 0.15) {
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "no checkpoint appeared"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let at = checkpoint_time(&b).unwrap();
    // A kill mid-write leaves a partial temporary file; the checkpoint itself is whole.
    std::fs::write(b.join("checkpoint.tmp"), b"{\"source\": \"trunc").unwrap();
    assert!(
        !b.join("summary.json").exists(),
        "the killed run must not have finished"
    );

    let r = bin()
        .args(["resume", &b.display().to_string()])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("resuming at step"),
        "resumed from t = {at}"
    );
    assert_same_outputs(&a, &b, at);
}

/// The rows, final metrics and step count of two runs are identical, and
/// each run's throughput divides the steps it timed by its own seconds.
fn assert_same_outputs(a: &Path, b: &Path, at: f64) {
    let (ma, mb) = (
        std::fs::read(a.join("metrics.csv")).unwrap(),
        std::fs::read(b.join("metrics.csv")).unwrap(),
    );
    assert!(ma == mb, "metrics.csv differs after resuming from t = {at}");
    let sa: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    let sb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("summary.json")).unwrap()).unwrap();
    assert_eq!(sa["metrics"], sb["metrics"], "final metrics differ");
    assert_eq!(sa["steps"], sb["steps"]);
    // The throughput counts only the steps that the process's clock timed:
    // all of them in the one-go run, those after the checkpoint in the resumed one.
    let n = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
    assert_eq!(n(&sa, "steps_timed"), n(&sa, "steps"));
    assert!(
        n(&sb, "steps_timed") > 0.0 && n(&sb, "steps_timed") < n(&sb, "steps"),
        "resumed run timed {} of {} steps",
        n(&sb, "steps_timed"),
        n(&sb, "steps")
    );
    for s in [&sa, &sb] {
        let want = n(s, "particles") * n(s, "steps_timed") / n(s, "wall_seconds");
        assert!(
            (n(s, "particle_steps_per_second") / want - 1.0).abs() < 1e-9,
            "throughput {} for {want}",
            n(s, "particle_steps_per_second")
        );
    }
}

#[test]
fn killed_cpu_run_resumes_identically() {
    kill_and_resume("cpu", "0.6");
}

#[test]
fn killed_edac_run_resumes_identically() {
    // EDAC carries its pressure from step to step; everything else its
    // midpoint step needs is made again within the step.
    kill_and_resume_with("cpu", "0.4", &["fluid.scheme=\"edac\""]);
}

#[test]
fn killed_delta_sph_run_resumes_identically() {
    // δ-SPH carries its density from step to step; ρ(t) and the mean
    // velocities are made again within the step.
    kill_and_resume_with("cpu", "0.4", &["fluid.scheme=\"delta-sph\""]);
}

#[test]
fn killed_run_through_drawn_walls_resumes_identically() {
    // The coarse asymmetric loop: walls from a mask, cells at a hematocrit,
    // and sections whose cells-crossed counts run on from the rows the
    // checkpoint carries.
    kill_and_resume_of(
        "cases/network/loop-asymmetric-coarse.toml",
        "cpu",
        "1.0",
        &["run.observe_every=0.02"],
    );
}

#[test]
fn killed_gpu_run_resumes_identically() {
    kill_and_resume("gpu", "0.4");
}

#[test]
fn resume_until_extends_a_finished_run() {
    // A run to 0.25 with checkpoints every 0.1, extended from its last
    // checkpoint (t = 0.2) to 0.4, must give the rows and final metrics of a
    // run made to 0.4 at once (shear-coarse fixes observe_every, so both have
    // one schedule).
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for (until, dir) in [("0.4", &a), ("0.25", &b)] {
        let r = bin().args(run_args("cpu", until, dir)).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let at = checkpoint_time(&b).expect("a checkpoint before the end");
    assert!((0.15..0.25).contains(&at), "last checkpoint at t = {at}");
    // An end before the checkpoint is refused, with exit code 2, naming the file.
    let bad = bin()
        .args(["resume", &b.display().to_string(), "--until", "0.1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("checkpoint.json") && msg.contains("--until"),
        "{msg}"
    );
    let r = bin()
        .args(["resume", &b.display().to_string(), "--until", "0.4"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_same_outputs(&a, &b, at);
}

/// A suspension extended from its checkpoint is the run made at once: the
/// same metrics.csv (the suspension's columns included) byte for byte and
/// the same metrics.suspension.
#[test]
fn a_suspension_resumes_identically() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = |until: &str, out: &Path| -> Vec<String> {
        let fixed = [
            "run",
            "cases/suspension/channel-coarse.toml",
            "--backend",
            "cpu",
            "--set",
            "run.observe_every=0.02",
            "--checkpoint-every",
            "0.05",
            "--until",
        ];
        let tail = [until.to_string(), "--out".into(), out.display().to_string()];
        fixed.iter().map(|s| s.to_string()).chain(tail).collect()
    };
    for (until, dir) in [("0.16", &a), ("0.13", &b)] {
        let r = bin().args(args(until, dir)).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let at = checkpoint_time(&b).expect("a checkpoint before the end");
    let r = bin()
        .args(["resume", &b.display().to_string(), "--until", "0.16"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_same_outputs(&a, &b, at);
    let csv = std::fs::read_to_string(a.join("metrics.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("discharge_hematocrit"));
}

/// A summary's cell figures derive from its rows alone: the rows of a longer
/// run, replayed up to an earlier time, give the figures of a run that ended
/// there (what `validate --group steady` reads the default cell at kt = 40
/// by). Exact equality: the same observations through the same arithmetic.
#[test]
fn replayed_rows_give_a_shorter_runs_cell_figures() {
    use rbc_sph::run::{run, shear_rate, track_cells, BackendChoice, RunOptions};
    let scene = rbc_sph::Scene::load(Path::new("cases/shear-coarse.toml"), &[]).unwrap();
    let go = |until: f64| {
        run(
            &scene,
            &RunOptions {
                until: Some(until),
                backend: BackendChoice::Cpu,
                ..RunOptions::default()
            },
        )
        .unwrap()
    };
    let (short, long) = (go(0.3), go(0.6));
    let upto = long
        .rows
        .iter()
        .take_while(|r| r.time <= 0.3 + r.dt)
        .count();
    assert_eq!(upto, short.rows.len(), "the rows to t = 0.3");
    let geo = rbc_sph::scene::seed::geometry(&scene);
    let tr = &track_cells(&geo, 1, &long.rows[..upto])[0];
    let c = &short.summary.metrics.cells[0];
    let k = shear_rate(&scene);
    assert_eq!(tr.tank_treading_rate() / k, c.tank_treading_omega_over_k);
    assert_eq!(tr.rotation_rate().abs() / k, c.rotation_over_k);
    assert_eq!(tr.tumbling_rate(), c.tumbling_rate);
    assert_eq!(tr.motion(), c.motion);
    // And the longer run's own figures differ: the replay is not its summary.
    assert_ne!(
        long.summary.metrics.cells[0].tank_treading_omega_over_k,
        c.tank_treading_omega_over_k
    );
}

/// A checkpoint written before the density-error regions existed (its rows
/// lack them) resumes into a `metrics.csv` whose rows all have the header's
/// columns: the header stays as it was, and the new rows leave the regions out.
#[test]
fn a_checkpoint_without_density_regions_resumes_into_a_consistent_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let b = tmp.path().join("b");
    let r = bin().args(run_args("cpu", "0.25", &b)).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let path = b.join("checkpoint.json");
    let mut ck: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let rows = ck["rows"].as_array_mut().unwrap();
    assert!(!rows.is_empty());
    for row in rows.iter_mut() {
        assert!(row
            .as_object_mut()
            .unwrap()
            .remove("density_regions")
            .is_some());
    }
    std::fs::write(&path, serde_json::to_vec(&ck).unwrap()).unwrap();
    let r = bin()
        .args(["resume", &b.display().to_string(), "--until", "0.4"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(b.join("metrics.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(!header.contains("density_error_away"), "{header}");
    let width = header.split(',').count();
    let mut n = 0;
    for l in lines {
        assert_eq!(l.split(',').count(), width, "{l}");
        n += 1;
    }
    assert!(n >= 7, "rows to t = 0.4 at observe_every 0.05: {n}");
}
