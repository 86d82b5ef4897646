//! `rbc-sph validate --hard`: the hard cases (`cases/hard/`) run to their
//! ends, each reported with how it ended and its worst figures.

use crate::error::Result;
use crate::run::{self, BackendChoice, RunOptions};
use crate::scene::Scene;
use std::time::Instant;

/// The hard cases (`cases/hard/`), embedded.
pub const HARD: [(&str, &str); 12] = [
    (
        "cases/hard/bending-tumbling.toml",
        include_str!("../../cases/hard/bending-tumbling.toml"),
    ),
    (
        "cases/hard/large-strain.toml",
        include_str!("../../cases/hard/large-strain.toml"),
    ),
    (
        "cases/hard/membrane-coarse.toml",
        include_str!("../../cases/hard/membrane-coarse.toml"),
    ),
    (
        "cases/hard/membrane-fine.toml",
        include_str!("../../cases/hard/membrane-fine.toml"),
    ),
    (
        "cases/hard/dilatation-1e6.toml",
        include_str!("../../cases/hard/dilatation-1e6.toml"),
    ),
    (
        "cases/hard/contrast-5.toml",
        include_str!("../../cases/hard/contrast-5.toml"),
    ),
    (
        "cases/hard/contrast-10.toml",
        include_str!("../../cases/hard/contrast-10.toml"),
    ),
    (
        "cases/hard/contraction-gap.toml",
        include_str!("../../cases/hard/contraction-gap.toml"),
    ),
    (
        "cases/hard/rest-long.toml",
        include_str!("../../cases/hard/rest-long.toml"),
    ),
    (
        "cases/hard/near-wall.toml",
        include_str!("../../cases/hard/near-wall.toml"),
    ),
    (
        "cases/hard/collision.toml",
        include_str!("../../cases/hard/collision.toml"),
    ),
    (
        "cases/hard/dt-0.9.toml",
        include_str!("../../cases/hard/dt-0.9.toml"),
    ),
];

/// One line of the hard-case table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct HardRow {
    /// Case file.
    pub case: String,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached.
    pub time: f64,
    /// `completed (motion)` or the blow-up message.
    pub end: String,
    /// Largest density error seen.
    pub max_density_error: f64,
    /// Largest leakage seen.
    pub max_leakage: usize,
    /// Largest perimeter drift `|ΔP/P0|` seen over all cells.
    pub max_perimeter_drift: f64,
    /// Wall seconds.
    pub seconds: f64,
}

/// A hard case's name: its file stem in `cases/hard`.
pub fn hard_case_name(path: &str) -> &str {
    path.trim_start_matches("cases/hard/")
        .trim_end_matches(".toml")
}

/// Run each hard case (those named in `only`, by [`hard_case_name`]; all when
/// empty) to `until` (its own end when `None`) on a backend, with the
/// overrides `set` (`key=value`) in every case.
pub fn hard(
    backend: BackendChoice,
    until: Option<f64>,
    only: &[String],
    set: &[String],
) -> Result<Vec<HardRow>> {
    let mut out = Vec::new();
    for (path, text) in HARD {
        if !only.is_empty() && !only.iter().any(|c| c == hard_case_name(path)) {
            continue;
        }
        let scene = Scene::from_str(text, path, set)?;
        let t0 = Instant::now();
        let opts = RunOptions {
            backend,
            until,
            ..RunOptions::default()
        };
        let row = match run::run(&scene, &opts) {
            Ok(o) => {
                let m = &o.summary.metrics;
                let motions: Vec<&str> = m.cells.iter().map(|c| c.motion.as_str()).collect();
                HardRow {
                    case: path.to_string(),
                    steps: o.summary.steps,
                    time: o.summary.simulated_time,
                    end: format!("completed ({})", motions.join(", ")),
                    max_density_error: m.max_density_error,
                    max_leakage: m.cells.iter().map(|c| c.max_leakage).max().unwrap_or(0),
                    max_perimeter_drift: m
                        .cells
                        .iter()
                        .map(|c| c.max_perimeter_drift)
                        .fold(0.0, f64::max),
                    seconds: t0.elapsed().as_secs_f64(),
                }
            }
            Err(e @ crate::error::Error::BlowUp { .. }) => HardRow {
                case: path.to_string(),
                steps: 0,
                time: 0.0,
                end: e.to_string(),
                max_density_error: f64::NAN,
                max_leakage: 0,
                max_perimeter_drift: f64::NAN,
                seconds: t0.elapsed().as_secs_f64(),
            },
            Err(e) => return Err(e),
        };
        println!(
            "| {} | {} | {:.3} | {} | {:.2} % | {} | {:.2} % | {:.0} |",
            row.case,
            row.steps,
            row.time,
            row.end,
            100.0 * row.max_density_error,
            row.max_leakage,
            100.0 * row.max_perimeter_drift,
            row.seconds
        );
        out.push(row);
    }
    Ok(out)
}
