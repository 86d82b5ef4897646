//! `rbc-sph validate`: the validation cases against their exact solutions
//! (docs/physics.md §7), measured-vs-expected with pass/fail. The same checks
//! back the tests. Case files are embedded so the binary runs anywhere.

use crate::analysis;
use crate::error::Result;
use crate::run::{self, BackendChoice, Outcome, RunOptions};
use crate::scene::{Scene, Shape};
use std::time::Instant;

/// The validation scenes, embedded.
pub const CASES: [(&str, &str); 4] = [
    (
        "cases/poiseuille.toml",
        include_str!("../cases/poiseuille.toml"),
    ),
    ("cases/couette.toml", include_str!("../cases/couette.toml")),
    (
        "cases/taylor-green.toml",
        include_str!("../cases/taylor-green.toml"),
    ),
    ("cases/rest.toml", include_str!("../cases/rest.toml")),
];

/// One line of the validation table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// The measured figure.
    pub measured: String,
    /// The bound it must meet.
    pub expected: String,
    /// Whether it did.
    pub pass: bool,
    /// A known limit reported with its figure; not counted as a failure (docs/validation.md explains).
    pub info: bool,
    /// Wall seconds of the runs behind it.
    pub seconds: f64,
}

/// Load an embedded case with overrides (`name` is the file stem, e.g. `"couette"`).
pub fn case(name: &str, overrides: &[&str]) -> Result<Scene> {
    let (path, text) = CASES
        .iter()
        .find(|(p, _)| *p == format!("cases/{name}.toml"))
        .copied()
        .ok_or_else(|| crate::error::Error::Io {
            path: format!("cases/{name}.toml"),
            reason: "not one of the embedded validation cases".into(),
        })?;
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::from_str(text, path, &ov)
}

/// Run an embedded case on a backend.
pub fn run_case(name: &str, overrides: &[&str], backend: BackendChoice) -> Result<Outcome> {
    let scene = case(name, overrides)?;
    run::run(
        &scene,
        &RunOptions {
            backend,
            ..RunOptions::default()
        },
    )
}

fn pct(x: f64) -> String {
    format!("{:.3} %", 100.0 * x)
}

/// A channel start-up flow (Poiseuille or Couette): steady error at 40
/// across, the start-up profiles, and convergence over three resolutions.
fn channel_checks(
    name: &str,
    quick: bool,
    backend: BackendChoice,
    out: &mut Vec<Check>,
) -> Result<()> {
    let t0 = Instant::now();
    let main = run_case(name, &[], backend)?;
    let m = &main.summary.metrics;
    let steady = m.linf_error.unwrap_or(f64::NAN);
    let secs = t0.elapsed().as_secs_f64();
    out.push(Check {
        name: format!("{name}: steady L∞ error, 40 across"),
        measured: pct(steady),
        expected: "≤ 1 % of peak".into(),
        pass: steady <= 0.01,
        seconds: secs,
        info: false,
    });
    for &(t, e) in &m.profile_errors {
        out.push(Check {
            name: format!("{name}: profile L∞ error at t = {t} L²/ν"),
            measured: pct(e),
            expected: "≤ 2 % of peak".into(),
            pass: e <= 0.02,
            seconds: 0.0,
            info: false,
        });
    }
    out.push(conservation(name, &main));
    let levels: &[(&str, &str)] = if quick {
        &[("0.1", "10"), ("0.05", "20"), ("0.025", "40")]
    } else {
        &[("0.05", "20"), ("0.025", "40"), ("0.0125", "80")]
    };
    let t0 = Instant::now();
    let mut errs = Vec::new();
    for (dx, _) in levels {
        errs.push(if *dx == "0.025" {
            steady
        } else {
            // Keep the periodic length ≥ 6h at the coarsest level.
            let len = match *dx {
                "0.1" => "0.8",
                "0.05" => "0.4",
                _ => "0.25",
            };
            steady_error(
                name,
                &[
                    &format!("resolution.dx={dx}"),
                    &format!("domain.length={len}"),
                ],
                backend,
            )?
        });
    }
    let (falls, _, measured) = convergence(&errs);
    out.push(Check {
        name: format!(
            "{name}: error falls with resolution ({} across)",
            levels.iter().map(|l| l.1).collect::<Vec<_>>().join(", ")
        ),
        measured,
        expected: "strictly decreasing".into(),
        pass: falls,
        seconds: t0.elapsed().as_secs_f64(),
        // Couette's linear profile is exact for the interior sums; its error is the
        // lattice-sum error at the walls, set by h/dx and not by dx (docs/validation.md).
        info: name == "couette",
    });
    if name == "couette" {
        out.push(couette_wide_kernel(quick, backend)?);
    }
    Ok(())
}

/// Couette's convergence in `dx` where the walls' lattice-sum floor is out
/// of the way: at h/dx = 2.0 the floor lies below 0.05 % of the wall speed
/// and the steady error is first order in dx from 10 to 80 across
/// (docs/validation.md). Lengths keep the periodic box at least 6h long.
fn couette_wide_kernel(quick: bool, backend: BackendChoice) -> Result<Check> {
    let levels: &[(&str, &str, &str)] = if quick {
        &[
            ("0.1", "1.3", "10"),
            ("0.05", "0.65", "20"),
            ("0.025", "0.5", "40"),
        ]
    } else {
        &[
            ("0.05", "0.65", "20"),
            ("0.025", "0.5", "40"),
            ("0.0125", "0.5", "80"),
        ]
    };
    let t0 = Instant::now();
    let mut errs = Vec::new();
    for (dx, len, _) in levels {
        errs.push(steady_error(
            "couette",
            &[
                &format!("resolution.dx={dx}"),
                &format!("domain.length={len}"),
                "resolution.h_over_dx=2.0",
            ],
            backend,
        )?);
    }
    let (falls, order, measured) = convergence(&errs);
    Ok(Check {
        name: format!(
            "couette: the same at h/dx = 2.0 ({} across)",
            levels.iter().map(|l| l.2).collect::<Vec<_>>().join(", ")
        ),
        measured,
        expected: "strictly decreasing, order ≥ 0.8".into(),
        pass: falls && order >= 0.8,
        seconds: t0.elapsed().as_secs_f64(),
        info: false,
    })
}

/// The steady L∞ error of an embedded case run with `overrides`.
fn steady_error(name: &str, overrides: &[&str], backend: BackendChoice) -> Result<f64> {
    let o = run_case(name, overrides, backend)?;
    Ok(o.summary.metrics.linf_error.unwrap_or(f64::NAN))
}

/// Errors at levels of halving dx: whether each is below the one before,
/// the mean order per halving, and the row's text.
fn convergence(errs: &[f64]) -> (bool, f64, String) {
    let falls = errs.windows(2).all(|w| w[1] < w[0]);
    let order = (errs[0] / errs[errs.len() - 1]).log2() / (errs.len() - 1) as f64;
    let text = format!(
        "{} (order {order:.2})",
        errs.iter().map(|e| pct(*e)).collect::<Vec<_>>().join(" → ")
    );
    (falls, order, text)
}

fn conservation(name: &str, o: &Outcome) -> Check {
    let m = &o.summary.metrics;
    Check {
        name: format!("{name}: mass conserved, no wall crossing"),
        measured: format!(
            "mass {:.15} → {:.15}, {} crossings",
            m.mass[0], m.mass[1], m.wall_crossings
        ),
        expected: "equal, 0".into(),
        pass: m.mass[0] == m.mass[1] && m.wall_crossings == 0,
        seconds: 0.0,
        info: false,
    }
}

/// All validation checks. `quick` uses coarser Taylor-Green and convergence levels.
pub fn validation(quick: bool, backend: BackendChoice) -> Result<Vec<Check>> {
    let mut out = Vec::new();
    channel_checks("poiseuille", quick, backend, &mut out)?;
    channel_checks("couette", quick, backend, &mut out)?;

    let t0 = Instant::now();
    let tg = if quick {
        run_case("taylor-green", &["resolution.dx=0.02"], backend)?
    } else {
        run_case("taylor-green", &[], backend)?
    };
    let side = if quick { 50 } else { 100 };
    let at = |t: f64| {
        tg.rows
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
            .and_then(|r| r.flow.decay_error)
            .unwrap_or(f64::NAN)
    };
    let e01 = at(0.1);
    out.push(Check {
        name: format!("taylor-green Re=100: max-speed decay vs e^(bt) at t = 0.1, {side}×{side}"),
        measured: pct(e01),
        expected: "≤ 5 %".into(),
        pass: e01 <= 0.05,
        seconds: t0.elapsed().as_secs_f64(),
        info: false,
    });
    let e1 = tg.summary.metrics.decay_error.unwrap_or(f64::NAN);
    out.push(Check {
        name: format!("taylor-green Re=100: max-speed decay vs e^(bt) at t = 1, {side}×{side}"),
        measured: pct(e1),
        expected: "≤ 5 %".into(),
        pass: e1 <= 0.05,
        seconds: 0.0,
        // The plain scheme loses the lattice at the stagnation points from t ≈ 0.12 (docs/validation.md).
        info: true,
    });

    let t0 = Instant::now();
    let rest = run_case("rest", &[], backend)?;
    let m = &rest.summary.metrics;
    out.push(Check {
        name: format!("rest: spurious speed after {} steps", rest.summary.steps),
        measured: format!("{:.2e} c", m.max_speed_over_c),
        expected: "< 1e-3 c".into(),
        pass: m.max_speed_over_c < 1e-3,
        seconds: t0.elapsed().as_secs_f64(),
        info: false,
    });
    out.push(Check {
        name: "rest: max density error".into(),
        measured: format!(
            "{} (root mean square {})",
            pct(m.max_density_error),
            pct(m.rms_density_error)
        ),
        expected: "< 1 %".into(),
        pass: m.max_density_error < 0.01,
        seconds: 0.0,
        info: false,
    });
    out.push(conservation("rest", &rest));
    Ok(out)
}

/// Print the table; true when every check passed.
pub fn print_table(checks: &[Check]) -> bool {
    println!("| check | measured | expected | pass | s |");
    println!("|---|---|---|---|---|");
    for c in checks {
        println!(
            "| {} | {} | {} | {} | {:.1} |",
            c.name,
            c.measured,
            c.expected,
            match (c.pass, c.info) {
                (true, _) => "pass",
                (false, true) => "not met (known limit)",
                (false, false) => "FAIL",
            },
            c.seconds
        );
    }
    let failed = checks.iter().filter(|c| !c.pass && !c.info).count();
    let known = checks.iter().filter(|c| !c.pass && c.info).count();
    let passed = checks.len() - failed - known;
    println!("validation: {passed} passed, {failed} failed, {known} known limits not met");
    failed == 0
}

/// The hard cases (`cases/hard/`), embedded.
pub const HARD: [(&str, &str); 12] = [
    (
        "cases/hard/bending-tumbling.toml",
        include_str!("../cases/hard/bending-tumbling.toml"),
    ),
    (
        "cases/hard/large-strain.toml",
        include_str!("../cases/hard/large-strain.toml"),
    ),
    (
        "cases/hard/membrane-coarse.toml",
        include_str!("../cases/hard/membrane-coarse.toml"),
    ),
    (
        "cases/hard/membrane-fine.toml",
        include_str!("../cases/hard/membrane-fine.toml"),
    ),
    (
        "cases/hard/dilatation-1e6.toml",
        include_str!("../cases/hard/dilatation-1e6.toml"),
    ),
    (
        "cases/hard/contrast-5.toml",
        include_str!("../cases/hard/contrast-5.toml"),
    ),
    (
        "cases/hard/contrast-10.toml",
        include_str!("../cases/hard/contrast-10.toml"),
    ),
    (
        "cases/hard/contraction-gap.toml",
        include_str!("../cases/hard/contraction-gap.toml"),
    ),
    (
        "cases/hard/rest-long.toml",
        include_str!("../cases/hard/rest-long.toml"),
    ),
    (
        "cases/hard/near-wall.toml",
        include_str!("../cases/hard/near-wall.toml"),
    ),
    (
        "cases/hard/collision.toml",
        include_str!("../cases/hard/collision.toml"),
    ),
    (
        "cases/hard/dt-0.9.toml",
        include_str!("../cases/hard/dt-0.9.toml"),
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
/// empty) to `until` (its own end when `None`) on a backend.
pub fn hard(backend: BackendChoice, until: Option<f64>, only: &[String]) -> Result<Vec<HardRow>> {
    let mut out = Vec::new();
    for (path, text) in HARD {
        if !only.is_empty() && !only.iter().any(|c| c == hard_case_name(path)) {
            continue;
        }
        let scene = Scene::from_str(text, path, &[])?;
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

/// Overrides that put `cases/shear.toml` (and its variants) at the paper's
/// resolution, Fig. 3: 4a / 78, 96 nodes. The scenes' default is coarser
/// (docs/accuracy.md).
pub const SHEAR_PAPER_RESOLUTION: [&str; 2] =
    ["resolution.dx=0.05128205128205128", "cell.0.nodes=96"];

/// A shear scene's Re and the override that halves it.
fn halved_re(f: &crate::scene::SceneFile) -> (f64, String) {
    let re = f.fluid.reynolds.unwrap_or(0.5);
    (re, format!("fluid.reynolds={}", re / 2.0))
}

/// The overrides that shrink a scene's dx by about √2: rows rounded so the box
/// stays a whole number of rows, nodes scaled alike so that `l0 ≈ dx`. Returns
/// the rows before and after, the node count and the two `--set`s.
fn finer_by_sqrt2(f: &crate::scene::SceneFile) -> (f64, f64, u32, [String; 2]) {
    let rows = (f.domain.height / f.resolution.dx).round();
    let rows2 = (rows * std::f64::consts::SQRT_2).round();
    let nodes2 = (f64::from(f.cell[0].nodes) * rows2 / rows).round() as u32;
    (
        rows,
        rows2,
        nodes2,
        [
            format!("resolution.dx={}", f.domain.height / rows2),
            format!("cell.0.nodes={nodes2}"),
        ],
    )
}

/// The shear metrics the knobs are read on.
const KNOB_METRICS: [&str; 4] = ["L/B", "θ", "ω/k", "1 + ΔP/P0"];

/// Relative changes between two runs' cell metrics, by name: `L/B`, `θ`,
/// `ω/k`, `1 + ΔP/P0`, `1 + ΔA/A0`, `parachute depth`. Returns the largest and
/// a printable list.
fn metric_changes(a: &run::CellSummary, b: &run::CellSummary, names: &[&str]) -> (f64, String) {
    let value = |c: &run::CellSummary, name: &str| match name {
        "L/B" => c.aspect_ratio,
        "θ" => c.inclination_deg,
        "ω/k" => c.tank_treading_omega_over_k,
        "1 + ΔP/P0" => 1.0 + c.perimeter_change,
        "1 + ΔA/A0" => 1.0 + c.area_change,
        "parachute depth" => c.parachute_depth,
        _ => unreachable!("unknown metric {name}"),
    };
    let pairs: Vec<(&str, f64, f64)> = names
        .iter()
        .map(|&n| (n, value(a, n), value(b, n)))
        .collect();
    relative_changes(&pairs)
}

/// The mean of a metric of cell 0 over the later half of a run's
/// observations (time ≥ half the last row's).
fn later_half(rows: &[run::Row]) -> impl Fn(fn(&analysis::CellShape) -> f64) -> f64 + '_ {
    let end = rows.last().map_or(0.0, |r| r.time);
    let late: Vec<&analysis::CellShape> = rows
        .iter()
        .filter(|r| r.time >= 0.5 * end)
        .filter_map(|r| r.cells.first())
        .collect();
    move |f| late.iter().map(|c| f(c)).sum::<f64>() / late.len().max(1) as f64
}

/// The channel metrics of cell 0 averaged over the later half of a run's
/// observations (time ≥ half the last row's): on a steady cell the particle
/// noise swings the instants by about 1 % (L/B on the channel's coarse twin),
/// so two runs that part by round-off can still be compared on their means.
fn later_half_means(rows: &[run::Row]) -> [(&'static str, f64); 4] {
    let mean = later_half(rows);
    [
        ("L/B", mean(|c| c.aspect_ratio)),
        ("1 + ΔP/P0", mean(|c| 1.0 + c.perimeter_change)),
        ("1 + ΔA/A0", mean(|c| 1.0 + c.area_change)),
        ("parachute depth", mean(|c| c.parachute_depth)),
    ]
}

/// Cell 0's parachute depth, centre thickness and rim curvature averaged
/// over the later half of a run's observations, as [`later_half_means`].
struct HalfShape {
    depth: f64,
    thickness: f64,
    rim: f64,
}

fn later_half_shape(rows: &[run::Row]) -> HalfShape {
    let mean = later_half(rows);
    HalfShape {
        depth: mean(|c| c.parachute_depth),
        thickness: mean(|c| c.axial_thickness),
        rim: mean(|c| c.rim_curvature),
    }
}

/// [`relative_changes`] between two runs' [`later_half_means`].
fn later_half_changes(a: &[run::Row], b: &[run::Row]) -> (f64, String) {
    let (ma, mb) = (later_half_means(a), later_half_means(b));
    let pairs: Vec<(&str, f64, f64)> = ma.iter().zip(&mb).map(|(x, y)| (x.0, x.1, y.1)).collect();
    relative_changes(&pairs)
}

/// `|b/a - 1|` for each named pair `(name, a, b)`: the largest, and a
/// printable list.
fn relative_changes(pairs: &[(&str, f64, f64)]) -> (f64, String) {
    let changes: Vec<(&str, f64)> = pairs
        .iter()
        .map(|&(n, a, b)| (n, (b / a - 1.0).abs()))
        .collect();
    let worst = changes.iter().map(|c| c.1).fold(0.0, f64::max);
    let text: Vec<String> = changes
        .iter()
        .map(|(n, v)| format!("{n} {}", pct(*v)))
        .collect();
    (worst, text.join(", "))
}

/// A check that three values, the G sweep's low end, middle and high end,
/// strictly rise (`rising`) or strictly fall; printed to `digits` places with
/// `unit` after each.
fn ordered_check(
    name: &str,
    v: [f64; 3],
    rising: bool,
    (digits, unit): (usize, &str),
    seconds: f64,
) -> Check {
    let ordered = if rising {
        v[0] < v[1] && v[1] < v[2]
    } else {
        v[0] > v[1] && v[1] > v[2]
    };
    check(
        name,
        format!(
            "{:.digits$}{unit} → {:.digits$}{unit} → {:.digits$}{unit}",
            v[0], v[1], v[2]
        ),
        if rising { "increasing" } else { "decreasing" },
        ordered,
        seconds,
    )
}

/// A check that each step between neighbours of the G sweep (low end to
/// middle, middle to high end) is larger than how far the half-turn means at
/// its two ends still move together (`drift`: the last half-turn's mean less
/// the one before it; the step must exceed the sum of the two drifts' sizes,
/// so that it has the same sign in the half-turn before too). A step smaller
/// than that is not settled: a longer run could shrink it or turn it round.
fn settled_steps_check(
    name: &str,
    v: [f64; 3],
    drift: [f64; 3],
    (digits, unit): (usize, &str),
    seconds: f64,
) -> Check {
    let steps = [v[1] - v[0], v[2] - v[1]];
    let settled = (0..2).all(|k| steps[k].abs() > drift[k].abs() + drift[k + 1].abs());
    check(
        name,
        format!(
            "steps {:+.digits$}{unit}, {:+.digits$}{unit}; drifts {:+.digits$}{unit}, {:+.digits$}{unit}, {:+.digits$}{unit}",
            steps[0], steps[1], drift[0], drift[1], drift[2]
        ),
        "each step larger than the drifts at its ends together",
        settled,
        seconds,
    )
}

/// The paper-resolution cell scenes behind `validate --cells`, embedded.
pub const CELL_CASES: [(&str, &str); 14] = [
    (
        "cases/cell-rest.toml",
        include_str!("../cases/cell-rest.toml"),
    ),
    ("cases/shear.toml", include_str!("../cases/shear.toml")),
    (
        "cases/shear-tumbling.toml",
        include_str!("../cases/shear-tumbling.toml"),
    ),
    (
        "cases/shear-g-low.toml",
        include_str!("../cases/shear-g-low.toml"),
    ),
    (
        "cases/shear-g-high.toml",
        include_str!("../cases/shear-g-high.toml"),
    ),
    ("cases/channel.toml", include_str!("../cases/channel.toml")),
    (
        "cases/channel-g-high.toml",
        include_str!("../cases/channel-g-high.toml"),
    ),
    (
        "cases/channel-bending-low.toml",
        include_str!("../cases/channel-bending-low.toml"),
    ),
    (
        "cases/contraction.toml",
        include_str!("../cases/contraction.toml"),
    ),
    (
        "cases/shear-coarse.toml",
        include_str!("../cases/shear-coarse.toml"),
    ),
    (
        "cases/channel-coarse.toml",
        include_str!("../cases/channel-coarse.toml"),
    ),
    (
        "cases/contraction-coarse.toml",
        include_str!("../cases/contraction-coarse.toml"),
    ),
    (
        "cases/ring-circle.toml",
        include_str!("../cases/ring-circle.toml"),
    ),
    (
        "cases/ellipse-stiff.toml",
        include_str!("../cases/ellipse-stiff.toml"),
    ),
];

/// End time of the `steady` group's knob runs (kt): long enough for the
/// membrane of the default shear cell to go more than half a turn.
pub const STEADY_UNTIL: f64 = 40.0;

/// End time of the `steady` group's G sweep (kt): long enough for every
/// cell of the sweep to go two half-turns after its start-up, so that the
/// last two half-turn means say how far the means still move.
pub const SWEEP_UNTIL: f64 = 80.0;

/// The groups of `validate --cells`, each a set of cell scenes and its checks.
pub const CELL_GROUPS: [&str; 12] = [
    "rest",
    "shear",
    "knobs",
    "steady",
    "backends",
    "tumbling",
    "tumbling-paper",
    "g-sweep",
    "channel",
    "channel-variants",
    "contraction",
    "rings",
];

fn run_cell_case(stem: &str, backend: BackendChoice) -> Result<(Outcome, Scene, f64)> {
    run_cell_case_in(stem, stem, &[], backend)
}

/// Run an embedded cell case into `runs/validate-cells/<out>`.
fn run_cell_case_in(
    stem: &str,
    out: &str,
    overrides: &[&str],
    backend: BackendChoice,
) -> Result<(Outcome, Scene, f64)> {
    let (path, text) = CELL_CASES
        .iter()
        .find(|(p, _)| *p == format!("cases/{stem}.toml"))
        .copied()
        .expect("embedded cell case");
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_str(text, path, &ov)?;
    let t0 = Instant::now();
    let o = run::run(
        &scene,
        &RunOptions {
            backend,
            // Each run's files stay for inspection (metrics.csv, summary.json, frames).
            out: Some(std::path::PathBuf::from(format!(
                "runs/validate-cells/{out}"
            ))),
            force: true,
            frames: 50,
            frame_size: crate::output::frames::auto_size(
                &crate::scene::seed::geometry(&scene),
                RunOptions::default().color_by,
            ),
            ..RunOptions::default()
        },
    )?;
    Ok((o, scene, t0.elapsed().as_secs_f64()))
}

fn check(name: &str, measured: String, expected: &str, pass: bool, seconds: f64) -> Check {
    Check {
        name: name.into(),
        measured,
        expected: expected.into(),
        pass,
        info: false,
        seconds,
    }
}

/// What a rigid body does in the exact-answer scenes' own box, 8a × 8a,
/// periodic in x between moving walls, with the body at its centre: a
/// circle of radius a turns at 0.4853 k in steady flow at the scene's Re =
/// 0.1 (`python3 docs/scripts/stokes_box.py circle --reynolds 0.1`); a b/a =
/// 0.5 ellipse tumbles with kT = 16.26 in creeping flow (`... ellipse
/// --angles 12`; docs/cell.md "The box's own answer"). The bounds stay against k/2
/// and Jeffery's period; this is printed beside them, and only for the
/// geometry it was computed for.
fn box_answer(scene: &Scene) -> Option<f64> {
    let (d, c) = (&scene.file.domain, scene.file.cell.first()?);
    if d.length != 8.0 || d.height != 8.0 || c.center != [4.0, 4.0] || c.radius != 1.0 {
        return None;
    }
    match c.shape {
        Shape::Circle if scene.file.fluid.reynolds == Some(0.1) => Some(0.4853),
        Shape::Ellipse if c.aspect == 0.5 => Some(16.26),
        _ => None,
    }
}

/// `"; WHAT: ANSWER, ±x %"`, the measured figure against the box's answer,
/// or nothing where [`box_answer`] has none.
fn against_box(scene: &Scene, measured: f64, what: &str) -> String {
    box_answer(scene).map_or(String::new(), |x| {
        format!("; {what}: {x}, {:+.1} %", 100.0 * (measured / x - 1.0))
    })
}

/// The paper-resolution cell checks of issue-level targets (docs/physics.md §7,
/// docs/cell.md), one group at a time: `groups` picks from
/// [`CELL_GROUPS`] (empty: all). Each check prints as soon as its runs end.
pub fn cells(groups: &[String], backend: BackendChoice) -> Result<Vec<Check>> {
    let want = |g: &str| groups.is_empty() || groups.iter().any(|x| x == g);
    let mut out: Vec<Check> = Vec::new();
    let emit = |c: Check, out: &mut Vec<Check>| {
        println!(
            "| {} | {} | {} | {} | {:.1} |",
            c.name,
            c.measured,
            c.expected,
            if c.pass { "pass" } else { "FAIL" },
            c.seconds
        );
        out.push(c);
    };
    if want("rest") {
        // A cell at rest in still fluid at the paper's resolution keeps its
        // shape for 1e5 steps: the largest drift over every observation, not
        // the last one, since the seeded lattice relaxes first.
        let (o, _, s) = run_cell_case("cell-rest", backend)?;
        let largest = |f: &dyn Fn(&analysis::CellShape) -> f64| {
            o.rows
                .iter()
                .map(|r| f(&r.cells[0]).abs())
                .fold(0.0, f64::max)
        };
        let steps = o.summary.steps;
        emit(
            check(
                "cell at rest: steps",
                steps.to_string(),
                "≥ 100000",
                steps >= 100_000,
                s,
            ),
            &mut out,
        );
        let dp = largest(&|c| c.perimeter_change);
        emit(
            check(
                "cell at rest: largest perimeter change, either sign",
                pct(dp),
                "≤ 0.1 %",
                dp <= 1e-3,
                0.0,
            ),
            &mut out,
        );
        let da = largest(&|c| c.area_change);
        emit(
            check(
                "cell at rest: largest area change, either sign",
                pct(da),
                "≤ 0.5 %",
                da <= 5e-3,
                0.0,
            ),
            &mut out,
        );
        let leak = o.summary.metrics.cells[0].max_leakage;
        emit(
            check(
                "cell at rest: leakage (largest seen)",
                leak.to_string(),
                "0",
                leak == 0,
                0.0,
            ),
            &mut out,
        );
    }
    if want("shear") {
        // The paper's resolution (Fig. 3: 96 nodes, 4a / 78), at the default Re.
        let (o, _, s) = run_cell_case_in("shear", "shear-paper", &SHEAR_PAPER_RESOLUTION, backend)?;
        let c = &o.summary.metrics.cells[0];
        let m = &o.summary.metrics;
        emit(
            check(
                "shear (Fig. 3): L/B",
                format!("{:.3}", c.aspect_ratio),
                "6.22 ± 15 %",
                (c.aspect_ratio / 6.22 - 1.0).abs() <= 0.15,
                s,
            ),
            &mut out,
        );
        emit(
            check(
                "shear: inclination θ",
                format!("{:.2}°", c.inclination_deg),
                "13° ± 4°",
                (c.inclination_deg - 13.0).abs() <= 4.0,
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "shear: motion",
                c.motion.clone(),
                "tank-treading",
                c.motion == "tank-treading",
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "shear: tank-treading rate ω/k (the paper's f/k)",
                format!(
                    "{:.3} (f/k in turns {:.4})",
                    c.tank_treading_omega_over_k, c.tank_treading_f_over_k
                ),
                "0.163 ± 25 %",
                (c.tank_treading_omega_over_k / 0.163 - 1.0).abs() <= 0.25,
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "shear: perimeter change",
                pct(c.perimeter_change),
                "+2 % to +5 %",
                (0.02..=0.05).contains(&c.perimeter_change),
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "shear: leakage (largest seen)",
                c.max_leakage.to_string(),
                "0",
                c.max_leakage == 0,
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "shear: max density error",
                match m.max_density_error_by_region {
                    Some(d) => format!(
                        "{} ({}; root mean square {})",
                        pct(m.max_density_error),
                        d.describe(3),
                        pct(m.rms_density_error)
                    ),
                    None => pct(m.max_density_error),
                },
                "< 1 %",
                m.max_density_error < 0.01,
                0.0,
            ),
            &mut out,
        );
    }
    // The default shear scene, shared by the G sweep and the knobs.
    let default_shear = if want("g-sweep") || want("knobs") {
        Some(run_cell_case("shear", backend)?)
    } else {
        None
    };
    if let (true, Some((o, _, s0))) = (want("g-sweep"), &default_shear) {
        // Fig. 5 at the shear scene's default resolution and Re.
        let c = &o.summary.metrics.cells[0];
        let (lo, _, s1) = run_cell_case("shear-g-low", backend)?;
        let (hi, _, s2) = run_cell_case("shear-g-high", backend)?;
        let (a, b) = (&lo.summary.metrics.cells[0], &hi.summary.metrics.cells[0]);
        emit(
            ordered_check(
                "G sweep (Fig. 5, ×25): L/B rises with G",
                [a.aspect_ratio, c.aspect_ratio, b.aspect_ratio],
                true,
                (3, ""),
                s0 + s1 + s2,
            ),
            &mut out,
        );
        emit(
            ordered_check(
                "G sweep: θ falls with G",
                [a.inclination_deg, c.inclination_deg, b.inclination_deg],
                false,
                (2, "°"),
                0.0,
            ),
            &mut out,
        );
    }
    if let (true, Some((base, sc, s0))) = (want("knobs"), &default_shear) {
        // Re and dx are numerical knobs (docs/physics.md §1): the default shear scene's
        // metrics must hold when Re is halved (≤ 3 %) and when dx shrinks by √2
        // (≤ 5 %; rows rounded so the box stays a whole number of rows, nodes
        // scaled alike so that l0 ≈ dx).
        let f = &sc.file;
        let (re, re_set) = halved_re(f);
        let (rows, rows2, nodes2, [dx_set, nodes_set]) = finer_by_sqrt2(f);
        // Each into its own folder, beside the default's.
        let (half_re, _, s1) = run_cell_case_in("shear", "shear-re-half", &[&re_set], backend)?;
        let (fine, _, s2) =
            run_cell_case_in("shear", "shear-dx-fine", &[&dx_set, &nodes_set], backend)?;
        let a = &base.summary.metrics.cells[0];
        for (label, o, bound, secs) in [
            (format!("Re {re} → {}", re / 2.0), &half_re, 0.03, s0 + s1),
            (
                format!(
                    "dx ÷ {:.3} ({rows} → {rows2} rows, {nodes2} nodes)",
                    rows2 / rows
                ),
                &fine,
                0.05,
                s2,
            ),
        ] {
            let b = &o.summary.metrics.cells[0];
            let (worst, text) = metric_changes(a, b, &KNOB_METRICS);
            emit(
                check(
                    &format!("shear metrics hold, {label}"),
                    text,
                    &format!("each ≤ {:.0} %", 100.0 * bound),
                    worst <= bound,
                    secs,
                ),
                &mut out,
            );
        }
        // How far the seeding alone moves these instants: the cell moved by
        // 1e-7 a changes which lattice points at the seeding's thresholds are
        // kept (the default centre is a lattice point; docs/accuracy.md, "How far the
        // seeding alone moves the kt = 10 instants"). The instants can show
        // the knobs to their bounds only where this scatter stays below them.
        let [x, y] = f.cell[0].center;
        let moved = format!("cell.0.center=[{x},{}]", y + 1e-7);
        let (m, _, s3) = run_cell_case_in("shear", "shear-seeding", &[&moved], backend)?;
        let (worst, text) = metric_changes(a, &m.summary.metrics.cells[0], &KNOB_METRICS);
        emit(
            check(
                "shear metrics, the cell moved 1e-7 a (seeding control)",
                text,
                "each ≤ 3 %, the smaller knob bound, so that the instants resolve the knobs",
                worst <= 0.03,
                s3,
            ),
            &mut out,
        );
    }
    if want("steady") {
        // The knobs and the G sweep once more on steady figures: where the
        // membrane treads periodically (θ swings by up to ±5°), a kt = 10 instant
        // is one phase of the swing. Half a membrane revolution takes about 18
        // time units at ω/k ≈ 0.18. The knobs are read at kt = STEADY_UNTIL by
        // the means over the last half-turn (θ, L/B, 1 + ΔP/P0) and the
        // all-node treading rate (a late-half fit); the sweep goes on to
        // kt = SWEEP_UNTIL, so that each G gives two half-turn means and how
        // far they still move.
        let run = |stem: &str, out: &str, until: f64, extra: &[&str]| {
            let until = format!("run.until={until}");
            let mut ov = vec![until.as_str()];
            ov.extend_from_slice(extra);
            run_cell_case_in(stem, out, &ov, backend)
        };
        let (mid, sc, s0) = run("shear", "steady-shear", SWEEP_UNTIL, &[])?;
        let f = &sc.file;
        let (re, re_set) = halved_re(f);
        let (rows, rows2, _, [dx_set, nodes_set]) = finer_by_sqrt2(f);
        let (half_re, _, s1) = run("shear", "steady-shear-re", STEADY_UNTIL, &[&re_set])?;
        let (fine, _, s2) = run(
            "shear",
            "steady-shear-dx",
            STEADY_UNTIL,
            &[&dx_set, &nodes_set],
        )?;
        let (lo, _, s3) = run("shear-g-low", "steady-shear-g-low", SWEEP_UNTIL, &[])?;
        let (hi, _, s4) = run("shear-g-high", "steady-shear-g-high", SWEEP_UNTIL, &[])?;
        // The default cell as it read at kt = STEADY_UNTIL: its observations
        // to then, replayed (the figures of a run that ended there).
        let k = run::shear_rate(&sc);
        let at_knobs = |o: &Outcome| {
            let upto = o
                .rows
                .iter()
                .take_while(|r| r.time <= STEADY_UNTIL + r.dt)
                .count();
            let geo = crate::scene::seed::geometry(&sc);
            let tr = &run::track_cells(&geo, 1, &o.rows[..upto])[0];
            (tr.half_turn_mean(), tr.tank_treading_rate() / k)
        };
        let at_end = |o: &Outcome| {
            let c = &o.summary.metrics.cells[0];
            (c.half_turn_mean, c.tank_treading_omega_over_k)
        };
        let knob_cells = [at_knobs(&mid), at_end(&half_re), at_end(&fine)];
        let knobs = [
            (format!("Re {re} → {}", re / 2.0), 1, 0.03, s0 + s1),
            (
                format!("dx ÷ {:.3} ({rows} → {rows2} rows)", rows2 / rows),
                2,
                0.05,
                s2,
            ),
        ];
        for (label, i, bound, secs) in knobs {
            let name =
                format!("shear metrics hold, {label}, half-turn means at kt = {STEADY_UNTIL}");
            let c = match (knob_cells[0], knob_cells[i]) {
                ((Some(a), wa), (Some(b), wb)) => {
                    let (worst, text) = relative_changes(&[
                        ("θ", a.inclination_deg, b.inclination_deg),
                        ("L/B", a.aspect_ratio, b.aspect_ratio),
                        ("ω/k", wa, wb),
                        (
                            "1 + ΔP/P0",
                            1.0 + a.perimeter_change,
                            1.0 + b.perimeter_change,
                        ),
                    ]);
                    check(
                        &name,
                        text,
                        &format!("each ≤ {:.0} %", 100.0 * bound),
                        worst <= bound,
                        secs,
                    )
                }
                _ => check(
                    &name,
                    "a membrane has not gone half a turn".into(),
                    "both runs",
                    false,
                    secs,
                ),
            };
            emit(c, &mut out);
        }
        // The sweep's ends and its middle, at kt = SWEEP_UNTIL: the orders of
        // the last half-turn means, and whether each step is larger than how
        // far the means at its ends still move together (the sizes of the
        // last half-turn's mean less the one before it, summed).
        let sweep = [&lo, &mid, &hi].map(|o| &o.summary.metrics.cells[0]);
        match sweep
            .iter()
            .map(|c| Some((c.half_turn_mean?, c.previous_half_turn_mean?)))
            .collect::<Option<Vec<_>>>()
        {
            Some(pairs) => {
                let col = |f: fn(&analysis::HalfTurnMean) -> f64| {
                    let v = [0, 1, 2].map(|k| f(&pairs[k].0));
                    let d = [0, 1, 2].map(|k| f(&pairs[k].0) - f(&pairs[k].1));
                    (v, d)
                };
                let at = format!("half-turn means at kt = {SWEEP_UNTIL}");
                let (v, d) = col(|m| m.aspect_ratio);
                emit(
                    ordered_check(
                        &format!("G sweep: L/B rises with G, {at}"),
                        v,
                        true,
                        (3, ""),
                        s0 + s3 + s4,
                    ),
                    &mut out,
                );
                emit(
                    settled_steps_check("G sweep: L/B steps settled", v, d, (3, ""), 0.0),
                    &mut out,
                );
                let (v, d) = col(|m| m.inclination_deg);
                emit(
                    ordered_check(
                        &format!("G sweep: θ falls with G, {at}"),
                        v,
                        false,
                        (2, "°"),
                        0.0,
                    ),
                    &mut out,
                );
                emit(
                    settled_steps_check("G sweep: θ steps settled", v, d, (2, "°"), 0.0),
                    &mut out,
                );
            }
            None => emit(
                check(
                    "G sweep: half-turn means",
                    "a membrane has not gone a whole turn".into(),
                    "two half-turn means at each G",
                    false,
                    s0 + s3 + s4,
                ),
                &mut out,
            ),
        }
    }
    if want("backends") {
        // The paper scenes on both backends: each coarse twin to the paper's end
        // time (lavapipe runs these in minutes; the paper resolutions take hours
        // there), compared with the whole-run parity tolerances of tests/gpu_parity.rs.
        for (stem, until) in [
            ("shear-coarse", "run.until=10"),
            ("channel-coarse", "run.until=9"),
            ("contraction-coarse", "run.until=4"),
        ] {
            let (c, sc, s1) =
                run_cell_case_in(stem, &format!("{stem}-cpu"), &[until], BackendChoice::Cpu)?;
            let (g, _, s2) =
                run_cell_case_in(stem, &format!("{stem}-gpu"), &[until], BackendChoice::Gpu)?;
            let (a, b) = (&c.summary.metrics.cells[0], &g.summary.metrics.cells[0]);
            let names: &[&str] = if stem.starts_with("shear") {
                &["L/B", "1 + ΔP/P0", "1 + ΔA/A0", "θ", "ω/k"]
            } else {
                &["L/B", "1 + ΔP/P0", "1 + ΔA/A0", "parachute depth"]
            };
            let (gpu_worst, text) = metric_changes(a, b, names);
            let same_motion = a.motion == b.motion && a.max_leakage == b.max_leakage;
            emit(
                check(
                    &format!("{stem} ({until}): gpu against cpu, cell metrics"),
                    format!(
                        "{}; motion {} / {}, leakage {} / {}",
                        text, a.motion, b.motion, a.max_leakage, b.max_leakage
                    ),
                    "each ≤ 0.5 %, same motion and leakage",
                    gpu_worst <= 5e-3 && same_motion,
                    s1 + s2,
                ),
                &mut out,
            );
            // The same on the means over the later half: where the instants
            // part by the particle noise, whether the two cells are the same
            // cell on average (reported beside the instants, which stay the
            // check the issue asks for). Not for the shear cell: it meets the
            // tolerance at the instant, and it has no parachute depth to average.
            let late_gap = if stem.starts_with("shear") {
                None
            } else {
                let (worst, text) = later_half_changes(&c.rows, &g.rows);
                emit(
                    check(
                        &format!("{stem}: gpu against cpu, means over the later half"),
                        text,
                        "each ≤ 0.5 %",
                        worst <= 5e-3,
                        0.0,
                    ),
                    &mut out,
                );
                Some(worst)
            };
            // Final positions by particle id (informative over a long run: f32
            // against f64 drifts apart like any two roundings of a flow).
            let (pc, pg) = (c.state.by_id(), g.state.by_id());
            let geo = crate::scene::seed::geometry(&sc);
            let mut d: Vec<f64> = (0..pc.len())
                .map(|i| {
                    let e = geo.delta(pg.pos[i], pc.pos[i]);
                    (e[0] * e[0] + e[1] * e[1]).sqrt() / sc.dx()
                })
                .collect();
            d.sort_by(f64::total_cmp);
            let worst = d.last().copied().unwrap_or(0.0);
            emit(
                check(
                    &format!("{stem}: gpu against cpu, final positions"),
                    format!("largest {worst:.2e} dx, median {:.2e} dx", d[d.len() / 2]),
                    "largest ≤ 1e-3 dx",
                    worst <= 1e-3,
                    0.0,
                ),
                &mut out,
            );
            // Where the backends part by more than the tolerance, the control:
            // the CPU path against itself with the cell moved by 1e-7 a (about
            // the f32 rounding of its coordinates). If that parts the metrics
            // by more than 0.5 % too, the scene itself amplifies round-off past
            // the tolerance, and no f32 backend can meet it.
            if gpu_worst > 5e-3 {
                let [x, y] = sc.file.cell[0].center;
                let moved = format!("cell.0.center=[{x},{}]", y + 1e-7);
                let (m, _, s3) = run_cell_case_in(
                    stem,
                    &format!("{stem}-cpu-moved"),
                    &[until, &moved],
                    BackendChoice::Cpu,
                )?;
                let (worst, text) = metric_changes(a, &m.summary.metrics.cells[0], names);
                emit(
                    check(
                        &format!("{stem}: cpu against cpu with the cell moved 1e-7 a (control)"),
                        text,
                        "> 0.5 % (the scene amplifies round-off past the tolerance)",
                        worst > 5e-3,
                        s3,
                    ),
                    &mut out,
                );
                // The control's means: how far round-off alone parts them. The
                // backends are the same cell if their means part by no more
                // than that (or than the tolerance).
                if let Some(gap) = late_gap {
                    let (worst, text) = later_half_changes(&c.rows, &m.rows);
                    emit(
                        check(
                            &format!("{stem}: the control's means over the later half"),
                            format!("{text}; the backends' largest {}", pct(gap)),
                            "backends' ≤ the control's largest or 0.5 %",
                            gap <= worst.max(5e-3),
                            0.0,
                        ),
                        &mut out,
                    );
                }
            }
        }
    }
    // A cell of L/B ≈ 3 flips half a turn in about T/2 = π (r + 1/r)/k ≈ 10.6/k
    // (Jeffery), so both runs go to kt = 14. `tumbling` runs the coarse twin's
    // resolution (48 nodes, minutes here); `tumbling-paper` the paper's (96
    // nodes, 4a / 78), where the bending limit holds Δt to 9.9e-6 at Ê_B =
    // 0.262: 1.4 million steps, hours here (docs/cell.md "Tumbling").
    let tumbling_runs = [
        (
            "tumbling",
            "shear-tumbling",
            ["resolution.dx=0.10256410256410256", "cell.0.nodes=48"],
            "48 nodes",
        ),
        (
            "tumbling-paper",
            "shear-tumbling-paper",
            SHEAR_PAPER_RESOLUTION,
            "paper resolution, 96 nodes",
        ),
    ];
    for (group, dir, [dx, nodes], label) in tumbling_runs {
        if !want(group) {
            continue;
        }
        let (o, _, s) =
            run_cell_case_in("shear-tumbling", dir, &[dx, nodes, "run.until=14"], backend)?;
        let c = &o.summary.metrics.cells[0];
        emit(
            check(
                &format!("shear, Ê_B = 0.262 ({label}, kt = 14): motion"),
                c.motion.clone(),
                "tumbling",
                c.motion == "tumbling",
                s,
            ),
            &mut out,
        );
        // The extensional quadrant stretches the membrane by ~10 %; at every
        // observation no fluid particle may be on the wrong side of it.
        emit(
            check(
                &format!("shear, Ê_B = 0.262 ({label}): largest leakage"),
                c.max_leakage.to_string(),
                "0",
                c.max_leakage == 0,
                0.0,
            ),
            &mut out,
        );
    }
    // The channel at the paper's resolution, run once for both groups that
    // read it (`channel`, and `channel-variants` as its default).
    let channel = if want("channel") || want("channel-variants") {
        Some(run_cell_case("channel", backend)?)
    } else {
        None
    };
    if let (true, Some((o, sc, s))) = (want("channel"), &channel) {
        let (s, c) = (*s, &o.summary.metrics.cells[0]);
        let axis = 0.5 * sc.file.domain.height;
        let off = c.centroid[1] - axis;
        emit(
            check(
                "channel (Fig. 6): parachute depth",
                format!("{:+.3} a", c.parachute_depth),
                "> 0 (the axis leads the rim)",
                c.parachute_depth > 0.0,
                s,
            ),
            &mut out,
        );
        emit(
            check(
                "channel: centroid off the axis",
                format!("{off:+.4} a"),
                "|Δy| ≤ 0.05 a",
                off.abs() <= 0.05,
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "channel: perimeter change",
                pct(c.perimeter_change),
                "< 3 %",
                c.perimeter_change.abs() < 0.03,
                0.0,
            ),
            &mut out,
        );
        emit(
            check(
                "channel: leakage (largest seen)",
                c.max_leakage.to_string(),
                "0",
                c.max_leakage == 0,
                0.0,
            ),
            &mut out,
        );
        // Steady by U_m t/a ≈ 9: the shape over the last time unit (a/U_m).
        let end = o.rows.last().map_or(0.0, |r| r.time);
        let late: Vec<&analysis::CellShape> = o
            .rows
            .iter()
            .filter(|r| r.time >= end - 1.0)
            .map(|r| &r.cells[0])
            .collect();
        let spread = |f: &dyn Fn(&analysis::CellShape) -> f64| {
            let v: Vec<f64> = late.iter().map(|c| f(c)).collect();
            let (lo, hi) = v
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            (hi - lo) / hi.abs().max(1e-12)
        };
        let (d_ar, d_depth) = (spread(&|c| c.aspect_ratio), spread(&|c| c.parachute_depth));
        emit(
            check(
                "channel: steady over the last a/U_m (spread of L/B, of parachute depth)",
                format!("{}, {}", pct(d_ar), pct(d_depth)),
                "each ≤ 2 %",
                d_ar <= 0.02 && d_depth <= 0.02,
                0.0,
            ),
            &mut out,
        );
    }
    if let (true, Some((base, _, s0))) = (want("channel-variants"), &channel) {
        // Fig. 8: the channel with G × 4 (a deeper parachute) and with Ê_B / 4
        // (a more pointed rim and a thicker centre), each against the default,
        // on the means over the later half (the instants swing with the
        // particle noise; a 1e-7 a start moves the coarse channel's depth mean
        // by 0.075 %, "The GPU against its CPU twin"). The default is the
        // `channel` group's run.
        let s0 = *s0;
        let (g4, _, s1) = run_cell_case("channel-g-high", backend)?;
        let (eb, _, s2) = run_cell_case("channel-bending-low", backend)?;
        let means = |o: &Outcome| later_half_shape(&o.rows);
        let (mb, mg, me) = (means(base), means(&g4), means(&eb));
        let rise = |a: f64, b: f64| b / a - 1.0;
        let d_g = rise(mb.depth, mg.depth);
        emit(
            check(
                "channel, G × 4 (Fig. 8a): parachute depth, later-half mean",
                format!(
                    "{:.4} a against {:.4} a ({:+.1} %)",
                    mg.depth,
                    mb.depth,
                    100.0 * d_g
                ),
                "deeper by > 1 %",
                d_g > 0.01,
                s0 + s1,
            ),
            &mut out,
        );
        let (d_k, d_t) = (rise(mb.rim, me.rim), rise(mb.thickness, me.thickness));
        emit(
            check(
                "channel, Ê_B / 4 (Fig. 8b): rim curvature, centre thickness, later-half means",
                format!(
                    "{:.2} /a against {:.2} ({:+.1} %), {:.4} a against {:.4} ({:+.1} %)",
                    me.rim,
                    mb.rim,
                    100.0 * d_k,
                    me.thickness,
                    mb.thickness,
                    100.0 * d_t
                ),
                "each larger by > 1 %",
                d_k > 0.01 && d_t > 0.01,
                s2,
            ),
            &mut out,
        );
        let leaks = [base, &g4, &eb].map(|o| o.summary.metrics.cells[0].max_leakage);
        emit(
            check(
                "channel variants: leakage (largest seen: default, G × 4, Ê_B / 4)",
                format!("{}, {}, {}", leaks[0], leaks[1], leaks[2]),
                "0",
                leaks == [0, 0, 0],
                0.0,
            ),
            &mut out,
        );
    }
    if want("contraction") {
        let (o, _, s) = run_cell_case("contraction", backend)?;
        let c = &o.summary.metrics.cells[0];
        emit(
            check(
                "contraction (Fig. 9): leakage (largest seen)",
                c.max_leakage.to_string(),
                "0",
                c.max_leakage == 0,
                s,
            ),
            &mut out,
        );
    }
    if want("rings") {
        // The ring as the scene has it, then with particle shifting (not the
        // paper's scheme): what the shear-built particle disorder costs the
        // rate (docs/cell.md, "The exact answers").
        for (out_dir, overrides, name) in [
            ("ring-circle", &[][..], "circular ring: |ω|/k"),
            (
                "ring-circle-shifted",
                &["fluid.shifting=5"][..],
                "circular ring, particle shifting A = 5 (not the paper's scheme): |ω|/k",
            ),
        ] {
            let (o, sc, s) = run_cell_case_in("ring-circle", out_dir, overrides, backend)?;
            let w = o.summary.metrics.cells[0].rotation_over_k;
            let beside = against_box(&sc, w, "a rigid circle in this box at Re = 0.1");
            emit(
                check(
                    name,
                    format!("{w:.4}{beside}"),
                    "0.5 ± 5 %",
                    (w / 0.5 - 1.0).abs() <= 0.05,
                    s,
                ),
                &mut out,
            );
        }
        let (o, sc, s) = run_cell_case("ellipse-stiff", backend)?;
        let c = &o.summary.metrics.cells[0];
        let b = sc.file.cell[0].aspect;
        let jeffery = 2.0 * std::f64::consts::PI * (1.0 + b * b) / b;
        let measured = c.tumbling_period_k.unwrap_or(f64::NAN);
        let beside = against_box(&sc, measured, "creeping flow in this box");
        emit(
            check(
                "stiff ellipse: tumbling period kT",
                format!("{measured:.3} (Jeffery {jeffery:.3}{beside})"),
                "Jeffery ± 10 %",
                (measured / jeffery - 1.0).abs() <= 0.10,
                s,
            ),
            &mut out,
        );
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The G sweep's order checks: strict in both directions, printed as the
    /// groups print them.
    #[test]
    fn ordered_check_is_strict_and_prints_each_value() {
        let up = ordered_check("up", [4.62, 5.80, 8.09], true, (3, ""), 0.0);
        assert!(up.pass);
        assert_eq!(up.measured, "4.620 → 5.800 → 8.090");
        let down = ordered_check("down", [11.92, 11.63, 11.63], false, (2, "°"), 0.0);
        assert!(!down.pass, "a tie is not a fall");
        assert_eq!(down.measured, "11.92° → 11.63° → 11.63°");
        assert!(!ordered_check("x", [8.49, 11.03, 8.33], false, (2, "°"), 0.0).pass);
    }

    /// Settled steps: each larger than the drifts at its two ends together.
    /// The kt = 40 θ means of the sweep (11.92°, 11.63°, 8.48°) with the low
    /// end's mean still moving 0.51° are not; nor is a step that exceeds
    /// each drift alone but not their sum (the order then reverses in the
    /// half-turn before: 11.76° < 11.96° there for 12.06° > 11.56° here).
    #[test]
    fn settled_steps_need_steps_larger_than_the_drift() {
        let v = [11.92, 11.63, 8.48];
        let unsettled = settled_steps_check("θ", v, [0.51, 0.25, -0.24], (2, "°"), 0.0);
        assert!(!unsettled.pass, "0.29° step under a 0.51° drift");
        assert_eq!(
            unsettled.measured,
            "steps -0.29°, -3.15°; drifts +0.51°, +0.25°, -0.24°"
        );
        assert!(settled_steps_check("θ", v, [0.1, -0.1, 0.24], (2, "°"), 0.0).pass);
        assert!(!settled_steps_check("θ", v, [0.1, 0.1, 3.2], (2, "°"), 0.0).pass);
        let opposed = [12.06, 11.56, 8.0];
        assert!(!settled_steps_check("θ", opposed, [0.30, -0.40, 0.0], (2, "°"), 0.0).pass);
    }

    /// The box's creeping-flow answers are printed only for the geometry
    /// they were computed for: the two scenes as they are, not a larger box,
    /// a moved cell or another aspect.
    #[test]
    fn box_answer_only_for_its_own_geometry() {
        let scene = |stem: &str, ov: &[&str]| {
            let (path, text) = CELL_CASES
                .iter()
                .find(|(p, _)| *p == format!("cases/{stem}.toml"))
                .copied()
                .unwrap();
            let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
            Scene::from_str(text, path, &ov).unwrap()
        };
        assert_eq!(box_answer(&scene("ring-circle", &[])), Some(0.4853));
        assert_eq!(box_answer(&scene("ellipse-stiff", &[])), Some(16.26));
        for ov in [
            "domain.length=16",
            "domain.height=16",
            "cell.0.center=[4,3]",
            "cell.0.radius=0.8",
            "fluid.reynolds=0.05",
        ] {
            assert_eq!(box_answer(&scene("ring-circle", &[ov])), None, "{ov}");
        }
        let other_aspect = scene("ellipse-stiff", &["cell.0.aspect=0.4"]);
        assert_eq!(box_answer(&other_aspect), None);
        // Printed as the measured figure against that answer, signed.
        let ring = scene("ring-circle", &[]);
        assert_eq!(
            against_box(&ring, 0.9 * 0.4853, "x"),
            "; x: 0.4853, -10.0 %"
        );
        assert_eq!(against_box(&other_aspect, 17.0, "x"), "");
    }

    /// The later-half means average the rows from half the last time on:
    /// rows at t = 1, 2, 3, 4 with L/B = 9, 9, 1, 3 give (9 + 1 + 3) / 3.
    #[test]
    fn later_half_means_average_the_rows_from_half_the_end() {
        let row = |t: f64, lb: f64| run::Row {
            time: t,
            step: 0,
            dt: 0.0,
            flow: Default::default(),
            cells: vec![analysis::CellShape {
                aspect_ratio: lb,
                ..Default::default()
            }],
            leakage: 0,
            density_regions: None,
        };
        let rows = [row(1.0, 9.0), row(2.0, 9.0), row(3.0, 1.0), row(4.0, 3.0)];
        let m = later_half_means(&rows);
        assert_eq!(m[0], ("L/B", 13.0 / 3.0), "t = 2, 3, 4 are the later half");
        assert_eq!(m[1], ("1 + ΔP/P0", 1.0));
        let mut other = rows.clone();
        other[3] = row(4.0, 3.13);
        let (worst, _) = later_half_changes(&rows, &other);
        assert!((worst - 0.01).abs() < 1e-12, "{worst}");
    }

    /// Relative changes: `|b/a - 1|` per pair, the largest returned.
    #[test]
    fn relative_changes_reports_the_largest() {
        let (worst, text) = relative_changes(&[("θ", 11.63, 11.54), ("ω/k", 0.1846, 0.1787)]);
        assert!((worst - (1.0 - 0.1787 / 0.1846)).abs() < 1e-12);
        assert!(text.starts_with("θ ") && text.contains(", ω/k "), "{text}");
    }
}
