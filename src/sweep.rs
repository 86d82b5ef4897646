//! `rbc-sph sweep`: what accuracy costs in time. Runs the grid of variants
//! of one scene, measures each run's error (against the exact solution for
//! the validation flows, against the finest run for the cell metrics) and
//! its wall time, and writes `sweep.csv`, `sweep.md` and `sweep.png` (error
//! against wall time, log-log, the cheapest run at each error level marked).

use crate::error::{Error, Result};
use crate::run::suspension::{nan_if_null, SuspensionSummary};
use crate::run::{self, BackendChoice, RunOptions, Summary};
use crate::scene::Scene;
use image::RgbImage;
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::Path;

/// One run of the sweep.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepRow {
    /// The overrides of this variant.
    pub variant: Vec<(String, String)>,
    /// Backend that ran it.
    pub backend: String,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Wall seconds.
    pub wall_seconds: f64,
    /// The error measure (see [`sweep`]).
    pub error: f64,
    /// Cell metrics `(L/B, θ, ω/k, ΔP/P0)` of cell 0, when there is a cell.
    pub cell: Option<[f64; 4]>,
    /// The suspension's figures (scenes with `[suspension]`).
    pub suspension: Option<SuspensionSummary>,
    /// On the cheapest-for-its-error front.
    pub pareto: bool,
}

fn parse_vary(v: &str) -> Result<(String, Vec<String>)> {
    let (k, vals) = v
        .split_once('=')
        .ok_or_else(|| Error::Backend(format!("--vary {v}: give key=v1,v2,...")))?;
    let vals: Vec<String> = vals
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    if vals.is_empty() {
        return Err(Error::Backend(format!("--vary {v}: no values")));
    }
    Ok((k.trim().to_string(), vals))
}

/// The cartesian product of the `--vary` lists; the key `backend` picks the
/// backend. Keys joined by `+` move together: `a+b=1:2,3:4` gives (a=1, b=2)
/// and (a=3, b=4) (resolution and membrane nodes, say).
fn grid(varies: &[(String, Vec<String>)]) -> Result<Vec<Vec<(String, String)>>> {
    let mut out = vec![Vec::new()];
    for (k, vals) in varies {
        let keys: Vec<&str> = k.split('+').collect();
        let mut options = Vec::new();
        for v in vals {
            let parts: Vec<&str> = v.split(':').collect();
            if parts.len() != keys.len() {
                return Err(Error::Backend(format!(
                    "--vary {k}={v}: {} keys but {} values",
                    keys.len(),
                    parts.len()
                )));
            }
            options.push(
                keys.iter()
                    .zip(parts)
                    .map(|(k, p)| (k.to_string(), p.to_string()))
                    .collect::<Vec<_>>(),
            );
        }
        out = out
            .into_iter()
            .flat_map(|base| {
                options.iter().map(move |o| {
                    let mut b = base.clone();
                    b.extend(o.iter().cloned());
                    b
                })
            })
            .collect();
    }
    Ok(out)
}

/// What a sweep reads of a run's `summary.json`: the same fields whether the
/// run happened in this process or as a job on another machine.
#[derive(Debug, Clone, serde::Deserialize)]
struct Digest {
    backend: String,
    particles: usize,
    steps: u64,
    #[serde(deserialize_with = "nan_if_null")]
    wall_seconds: f64,
    metrics: DigestMetrics,
}

#[derive(Debug, Clone, serde::Deserialize)]
struct DigestMetrics {
    linf_error: Option<f64>,
    decay_error: Option<f64>,
    cells: Vec<DigestCell>,
    suspension: Option<SuspensionSummary>,
}

#[derive(Debug, Clone, serde::Deserialize)]
struct DigestCell {
    #[serde(deserialize_with = "nan_if_null")]
    aspect_ratio: f64,
    #[serde(deserialize_with = "nan_if_null")]
    inclination_deg: f64,
    #[serde(deserialize_with = "nan_if_null")]
    tank_treading_omega_over_k: f64,
    #[serde(deserialize_with = "nan_if_null")]
    perimeter_change: f64,
}

impl Digest {
    fn of(s: &Summary) -> Result<Digest> {
        serde_json::to_value(s)
            .and_then(serde_json::from_value)
            .map_err(|e| Error::Backend(format!("summary: {e}")))
    }

    fn row(self, variant: Vec<(String, String)>) -> SweepRow {
        let m = self.metrics;
        SweepRow {
            variant,
            backend: self.backend,
            particles: self.particles,
            steps: self.steps,
            wall_seconds: self.wall_seconds,
            error: m.decay_error.or(m.linf_error).unwrap_or(f64::NAN),
            // Cell 0's figures describe one cell, not a suspension: a
            // suspension's sweep has no error (its study table reads it).
            cell: m.cells.first().filter(|_| m.suspension.is_none()).map(|c| {
                [
                    c.aspect_ratio,
                    c.inclination_deg,
                    c.tank_treading_omega_over_k,
                    c.perimeter_change,
                ]
            }),
            suspension: m.suspension,
            pareto: false,
        }
    }
}

/// One variant of the sweep: its overrides (as given, `backend` included),
/// the backend it runs on and its scene (loaded, so a bad variant is an
/// error before anything runs).
struct Variant {
    overrides: Vec<(String, String)>,
    backend: BackendChoice,
    scene: Scene,
}

/// Every variant of the grid, each scene loaded and checked.
fn variants(
    case: &Path,
    varies: &[String],
    base: &[String],
    default_backend: BackendChoice,
) -> Result<Vec<Variant>> {
    let varies: Vec<(String, Vec<String>)> = varies
        .iter()
        .map(|v| parse_vary(v))
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for v in grid(&varies)? {
        let mut ov: Vec<String> = base.to_vec();
        let mut backend = default_backend;
        for (k, val) in &v {
            if k == "backend" {
                backend = match val.as_str() {
                    "cpu" => BackendChoice::Cpu,
                    "gpu" => BackendChoice::Gpu,
                    "auto" => BackendChoice::Auto,
                    other => {
                        return Err(Error::Backend(format!(
                            "--vary backend={other}: use cpu, gpu or auto"
                        )))
                    }
                };
            } else {
                ov.push(format!("{k}={val}"));
            }
        }
        out.push(Variant {
            scene: Scene::load(case, &ov)?,
            overrides: v,
            backend,
        });
    }
    Ok(out)
}

fn create_dir(out: &Path) -> Result<()> {
    crate::output::check_out_dir(out, true)?;
    std::fs::create_dir_all(out).map_err(|e| io(out, e))
}

fn io(p: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: p.display().to_string(),
        reason: e.to_string(),
    }
}

/// Run the sweep. The error of a validation flow is its `linf_error` (Taylor-
/// Green: the decay error); with cells it is the largest relative change of
/// `L/B`, `θ`, `ω/k` (the tank-treading rate) and `1 + ΔP/P0` against the finest run (most particles, then most steps);
/// a suspension has none (`-` in `sweep.md`), and its figures go to the study's table.
pub fn sweep(
    case: &Path,
    varies: &[String],
    base: &[String],
    default_backend: BackendChoice,
    out: &Path,
) -> Result<Vec<SweepRow>> {
    let variants = variants(case, varies, base, default_backend)?;
    create_dir(out)?;
    let bar = ProgressBar::new(variants.len() as u64);
    if let Ok(st) =
        ProgressStyle::with_template("sweep {bar:30} {pos}/{len} elapsed {elapsed} ETA {eta} {msg}")
    {
        bar.set_style(st);
    }
    let mut rows = Vec::new();
    for v in variants {
        bar.set_message(label(&v.overrides));
        let o = run::run(
            &v.scene,
            &RunOptions {
                backend: v.backend,
                ..RunOptions::default()
            },
        )?;
        rows.push(Digest::of(&o.summary)?.row(v.overrides));
        bar.inc(1);
    }
    bar.finish_and_clear();
    finish(out, rows)
}

fn label(v: &[(String, String)]) -> String {
    v.iter()
        .map(|(k, x)| format!("{k}={x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The jobs' list (`sweep-jobs.json` in the sweep's directory): what
/// `--collect` reads back.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct Jobs {
    case: String,
    jobs: Vec<Job>,
}

#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct Job {
    overrides: Vec<(String, String)>,
    /// The run's directory, relative to the sweep's.
    out: String,
}

/// Write the sweep as independent jobs instead of running it: `jobs.txt`
/// (one `rbc-sph run` command a line, for GNU parallel: `parallel -j N <
/// jobs.txt`), `slurm.sh` (a Slurm job array over the same lines) and
/// `sweep-jobs.json` (for `--collect`); each job writes a checkpoint every
/// `checkpoint_every` of simulated time, if given, so that `rbc-sph resume`
/// can extend it. Returns the number of jobs.
pub fn write_jobs(
    case: &Path,
    (varies, base): (&[String], &[String]),
    (default_backend, checkpoint_every): (BackendChoice, Option<f64>),
    out: &Path,
    exe: &Path,
) -> Result<usize> {
    let variants = variants(case, varies, base, default_backend)?;
    create_dir(out)?;
    let abs = |p: &Path| std::path::absolute(p).map_err(|e| io(p, e));
    let (case_abs, out_abs, exe) = (abs(case)?, abs(out)?, abs(exe)?);
    let q = |p: &str| {
        shlex::try_quote(p)
            .map(|c| c.into_owned())
            .map_err(|e| io(out, e))
    };
    let mut lines = String::new();
    let mut jobs = Vec::new();
    for (k, v) in variants.iter().enumerate() {
        let dir = format!("runs/{k:03}");
        let backend = match v.backend {
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
            BackendChoice::Auto => "auto",
        };
        let mut line = format!(
            "{} run {} --backend {backend} --force --out {}",
            q(&exe.display().to_string())?,
            q(&case_abs.display().to_string())?,
            q(&out_abs.join(&dir).display().to_string())?
        );
        if let Some(t) = checkpoint_every {
            line.push_str(&format!(" --checkpoint-every {t}"));
        }
        let own = v.overrides.iter().filter(|(k, _)| k != "backend");
        for o in base
            .iter()
            .cloned()
            .chain(own.map(|(k, x)| format!("{k}={x}")))
        {
            line.push_str(&format!(" --set {}", q(&o)?));
        }
        lines.push_str(&line);
        lines.push('\n');
        jobs.push(Job {
            overrides: v.overrides.clone(),
            out: dir,
        });
    }
    let n = jobs.len();
    let slurm = format!(
        "#!/bin/bash\n#SBATCH --job-name=rbc-sph-sweep\n#SBATCH --array=0-{}\n#SBATCH --cpus-per-task=2\n# One line of jobs.txt per array task; afterwards: rbc-sph sweep --collect {}\nset -euo pipefail\neval \"$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {})\"\n",
        n - 1,
        q(&out_abs.display().to_string())?,
        q(&out_abs.join("jobs.txt").display().to_string())?
    );
    let list = Jobs {
        case: case_abs.display().to_string(),
        jobs,
    };
    let json = serde_json::to_string_pretty(&list).map_err(|e| io(out, e))?;
    for (name, text) in [
        ("jobs.txt", lines),
        ("slurm.sh", slurm),
        ("sweep-jobs.json", json),
    ] {
        std::fs::write(out.join(name), text).map_err(|e| io(&out.join(name), e))?;
    }
    Ok(n)
}

/// Merge the summaries of a sweep written by [`write_jobs`] and run as
/// jobs: the same `sweep.csv`, `sweep.md` and `sweep.png` as a sweep run
/// here. Every job must have finished (its `summary.json` there).
pub fn collect(dir: &Path) -> Result<Vec<SweepRow>> {
    let path = dir.join("sweep-jobs.json");
    let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
    let list: Jobs = serde_json::from_str(&text).map_err(|e| io(&path, e))?;
    let missing: Vec<&str> = list
        .jobs
        .iter()
        .filter(|j| !dir.join(&j.out).join("summary.json").is_file())
        .map(|j| j.out.as_str())
        .collect();
    if !missing.is_empty() {
        let what = format!(
            "{} of {} jobs have no summary.json yet ({})",
            missing.len(),
            list.jobs.len(),
            missing.join(", ")
        );
        return Err(io(dir, what));
    }
    let mut rows = Vec::new();
    for j in list.jobs {
        let p = dir.join(&j.out).join("summary.json");
        let text = std::fs::read_to_string(&p).map_err(|e| io(&p, e))?;
        let d: Digest = serde_json::from_str(&text).map_err(|e| io(&p, e))?;
        rows.push(d.row(j.overrides));
    }
    finish(dir, rows)
}

/// The errors of cell runs against the finest, the cheapest-for-its-error
/// front, and the outputs.
fn finish(out: &Path, mut rows: Vec<SweepRow>) -> Result<Vec<SweepRow>> {
    // Cells: error against the finest run (most particles, then most steps:
    // the smallest Re or Δt among equals).
    if let Some(fine) = rows
        .iter()
        .max_by_key(|r| (r.particles, r.steps))
        .and_then(|r| r.cell)
    {
        for r in rows.iter_mut() {
            if let Some(c) = r.cell {
                let rel = |a: f64, b: f64| ((a - b) / b).abs();
                r.error = rel(c[0], fine[0])
                    .max(rel(c[1], fine[1]))
                    .max(rel(c[2], fine[2]))
                    .max(rel(1.0 + c[3], 1.0 + fine[3]));
            }
        }
    }
    // The cheapest run for each error level: no other run is both faster and more accurate.
    for i in 0..rows.len() {
        let (e, t) = (rows[i].error, rows[i].wall_seconds);
        rows[i].pareto = !e.is_nan() && !rows.iter().any(|o| o.wall_seconds < t && o.error <= e);
    }
    write_outputs(out, &rows)?;
    crate::blood::write(out, &rows)?;
    Ok(rows)
}

fn write_outputs(out: &Path, rows: &[SweepRow]) -> Result<()> {
    let keys: Vec<String> = rows
        .first()
        .map(|r| r.variant.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    let mut csv = keys.join(",");
    csv.push_str(",backend,particles,steps,wall_seconds,error,aspect_ratio,inclination_deg,omega_over_k,perimeter_change,pareto\n");
    // The table's cell columns only where a variant has a cell (the CSV keeps
    // them, NaN, so its columns are the same for every scene).
    let cells = rows.iter().any(|r| r.cell.is_some());
    let cell_head = if cells {
        " L/B | θ | ω/k | ΔP/P0 |"
    } else {
        ""
    };
    let mut md = format!(
        "| {} | backend | particles | steps | wall s | error |{cell_head} cheapest |\n",
        keys.join(" | ")
    );
    let columns = keys.len() + if cells { 10 } else { 6 };
    md.push_str(&format!("|{}\n", "---|".repeat(columns)));
    for r in rows {
        let vals: Vec<&str> = r.variant.iter().map(|(_, v)| v.as_str()).collect();
        let c = r.cell.unwrap_or([f64::NAN; 4]);
        let _ = writeln!(
            csv,
            "{},{},{},{},{:.3},{:.6e},{:.5},{:.4},{:.5},{:.5},{}",
            vals.join(","),
            r.backend,
            r.particles,
            r.steps,
            r.wall_seconds,
            r.error,
            c[0],
            c[1],
            c[2],
            c[3],
            r.pareto
        );
        let cell_cols = if cells {
            format!(
                " {:.3} | {:.2} | {:.3} | {:+.2} % |",
                c[0],
                c[1],
                c[2],
                100.0 * c[3]
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.1} | {} |{cell_cols} {} |",
            vals.join(" | "),
            r.backend,
            r.particles,
            r.steps,
            r.wall_seconds,
            if r.error.is_nan() {
                "-".to_string()
            } else {
                format!("{:.3} %", 100.0 * r.error)
            },
            if r.pareto { "◀" } else { "" }
        );
    }
    let io = |p: &Path, e: std::io::Error| Error::Io {
        path: p.display().to_string(),
        reason: e.to_string(),
    };
    std::fs::write(out.join("sweep.csv"), csv).map_err(|e| io(&out.join("sweep.csv"), e))?;
    std::fs::write(out.join("sweep.md"), &md).map_err(|e| io(&out.join("sweep.md"), e))?;
    print!("{md}");
    let png = out.join("sweep.png");
    let err = |e: String| Error::Io {
        path: png.display().to_string(),
        reason: e,
    };
    plot_error_vs_time(rows)
        .map_err(err)?
        .save(&png)
        .map_err(|e| err(e.to_string()))
}

/// Error against wall time, log-log: a dot per run, cheapest runs ringed and joined.
fn plot_error_vs_time(rows: &[SweepRow]) -> std::result::Result<RgbImage, String> {
    let pts: Vec<(f64, f64, bool)> = rows
        .iter()
        .map(|r| (r.wall_seconds, r.error, r.pareto))
        .collect();
    crate::plot::loglog(
        &pts,
        (
            "what accuracy costs: error against wall time",
            "wall time (s)",
            "error (fraction)",
        ),
    )
}
