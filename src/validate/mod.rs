//! `rbc-sph validate`: the validation cases against their exact solutions
//! (docs/physics.md §7), measured-vs-expected with pass/fail. The same checks
//! back the tests. Case files are embedded so the binary runs anywhere.

mod bound;
mod cell_studies;
mod cells;
mod hard;
pub mod suspension;

pub use bound::{glance_bounds, Bound, Spec, Unit, Value, GLANCE, SPECS};
pub use cells::{
    cells, CELL_CASES, CELL_GROUPS, SHEAR_PAPER_RESOLUTION, STEADY_UNTIL, SWEEP_UNTIL,
};
pub use hard::{hard, hard_case_name, HardRow, HARD};

use crate::error::Result;
use crate::run::{self, BackendChoice, Outcome, RunOptions};
use crate::scene::Scene;
use bound::spec_of;
use std::time::Instant;

/// The validation scenes, embedded.
pub const CASES: [(&str, &str); 4] = [
    (
        "cases/poiseuille.toml",
        include_str!("../../cases/poiseuille.toml"),
    ),
    (
        "cases/couette.toml",
        include_str!("../../cases/couette.toml"),
    ),
    (
        "cases/taylor-green.toml",
        include_str!("../../cases/taylor-green.toml"),
    ),
    ("cases/rest.toml", include_str!("../../cases/rest.toml")),
];

/// One line of the validation table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Check {
    /// Its spec's id in [`SPECS`].
    pub id: &'static str,
    /// What is checked.
    pub name: String,
    /// The measured figure.
    pub measured: String,
    /// The bound it must meet, as its [`Bound`] prints.
    pub expected: String,
    /// Whether it did.
    pub pass: bool,
    /// A known limit reported with its figure; not counted as a failure (docs/validation.md explains).
    pub info: bool,
    /// Wall seconds of the runs behind it.
    pub seconds: f64,
}

impl Check {
    /// The check of spec `id` on `value`, printed as `name` with `measured`.
    pub fn new(
        id: &'static str,
        name: impl Into<String>,
        measured: String,
        value: Value,
        seconds: f64,
    ) -> Check {
        let spec = spec_of(id);
        Check {
            id,
            name: name.into(),
            measured,
            expected: spec.bound.to_string(),
            pass: spec.bound.holds(&value),
            info: spec.known_limit,
            seconds,
        }
    }

    /// The table row, as `validate` prints it.
    pub fn row(&self) -> String {
        format!(
            "| {} | {} | {} | {} | {:.1} |",
            self.name,
            self.measured,
            self.expected,
            match (self.pass, self.info) {
                (true, _) => "pass",
                (false, true) => "not met (known limit)",
                (false, false) => "FAIL",
            },
            self.seconds
        )
    }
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

/// The resolutions of a convergence check: dx, the periodic length that
/// keeps the box at least 6h long at the coarsest level, particles across.
type Levels = &'static [(&'static str, &'static str, &'static str)];

const CHANNEL_LEVELS: [Levels; 2] = [
    &[
        ("0.1", "0.8", "10"),
        ("0.05", "0.4", "20"),
        ("0.025", "0.25", "40"),
    ],
    &[
        ("0.05", "0.4", "20"),
        ("0.025", "0.25", "40"),
        ("0.0125", "0.25", "80"),
    ],
];

/// Couette at h/dx = 2.0, where the walls' lattice-sum floor lies below
/// 0.05 % of the wall speed and the steady error is first order in dx from
/// 10 to 80 across (docs/validation.md).
const WIDE_KERNEL_LEVELS: [Levels; 2] = [
    &[
        ("0.1", "1.3", "10"),
        ("0.05", "0.65", "20"),
        ("0.025", "0.5", "40"),
    ],
    &[
        ("0.05", "0.65", "20"),
        ("0.025", "0.5", "40"),
        ("0.0125", "0.5", "80"),
    ],
];

/// A channel start-up flow (Poiseuille or Couette): steady error at 40
/// across, the start-up profiles, and convergence over three resolutions.
fn channel_checks(name: &str, quick: bool, backend: BackendChoice) -> Result<Vec<Check>> {
    let t0 = Instant::now();
    let main = run_case(name, &[], backend)?;
    let m = &main.summary.metrics;
    let steady = m.linf_error.unwrap_or(f64::NAN);
    let mut out = vec![Check::new(
        "flow.steady",
        format!("{name}: steady L∞ error, 40 across"),
        pct(steady),
        Value::Num(steady),
        t0.elapsed().as_secs_f64(),
    )];
    for &(t, e) in &m.profile_errors {
        out.push(Check::new(
            "flow.profile",
            format!("{name}: profile L∞ error at t = {t} L²/ν"),
            pct(e),
            Value::Num(e),
            0.0,
        ));
    }
    out.push(conservation(name, &main));
    let levels = CHANNEL_LEVELS[usize::from(!quick)];
    let id = if name == "couette" {
        "couette.converges"
    } else {
        "poiseuille.converges"
    };
    out.push(convergence(
        name,
        levels,
        &[],
        Some(steady),
        id,
        "error falls with resolution",
        backend,
    )?);
    if name == "couette" {
        let levels = WIDE_KERNEL_LEVELS[usize::from(!quick)];
        let wide = ["resolution.h_over_dx=2.0"];
        out.push(convergence(
            name,
            levels,
            &wide,
            None,
            "couette.wide_kernel",
            "the same at h/dx = 2.0",
            backend,
        )?);
    }
    Ok(out)
}

/// The steady error of a case at each of `levels` (the 40-across one given
/// as `at_40` where it was run already), checked by spec `id`.
fn convergence(
    name: &str,
    levels: Levels,
    extra: &[&str],
    at_40: Option<f64>,
    id: &'static str,
    what: &str,
    backend: BackendChoice,
) -> Result<Check> {
    let t0 = Instant::now();
    let mut errs = Vec::new();
    for (dx, len, across) in levels {
        errs.push(match at_40 {
            Some(e) if *across == "40" => e,
            _ => {
                let mut ov = vec![
                    format!("resolution.dx={dx}"),
                    format!("domain.length={len}"),
                ];
                ov.extend(extra.iter().map(|s| s.to_string()));
                let ov: Vec<&str> = ov.iter().map(String::as_str).collect();
                steady_error(name, &ov, backend)?
            }
        });
    }
    let across: Vec<&str> = levels.iter().map(|l| l.2).collect();
    let text = format!(
        "{} (order {:.2})",
        errs.iter().map(|e| pct(*e)).collect::<Vec<_>>().join(" → "),
        bound::order(&errs)
    );
    Ok(Check::new(
        id,
        format!("{name}: {what} ({} across)", across.join(", ")),
        text,
        Value::Series(errs),
        t0.elapsed().as_secs_f64(),
    ))
}

/// The steady L∞ error of an embedded case run with `overrides`.
fn steady_error(name: &str, overrides: &[&str], backend: BackendChoice) -> Result<f64> {
    let o = run_case(name, overrides, backend)?;
    Ok(o.summary.metrics.linf_error.unwrap_or(f64::NAN))
}

fn conservation(name: &str, o: &Outcome) -> Check {
    let m = &o.summary.metrics;
    Check::new(
        "flow.conserved",
        format!("{name}: mass conserved, no wall crossing"),
        format!(
            "mass {:.15} → {:.15}, {} crossings",
            m.mass[0], m.mass[1], m.wall_crossings
        ),
        Value::All(vec![
            Value::Holds(m.mass[0] == m.mass[1]),
            Value::Num(m.wall_crossings as f64),
        ]),
        0.0,
    )
}

/// All validation checks. `quick` uses coarser Taylor-Green and convergence levels.
pub fn validation(quick: bool, backend: BackendChoice) -> Result<Vec<Check>> {
    let mut out = channel_checks("poiseuille", quick, backend)?;
    out.extend(channel_checks("couette", quick, backend)?);
    out.extend(taylor_green(quick, backend)?);
    let t0 = Instant::now();
    let rest = run_case("rest", &[], backend)?;
    let m = &rest.summary.metrics;
    out.push(Check::new(
        "rest.speed",
        format!("rest: spurious speed after {} steps", rest.summary.steps),
        format!("{:.2e} c", m.max_speed_over_c),
        Value::Num(m.max_speed_over_c),
        t0.elapsed().as_secs_f64(),
    ));
    out.push(Check::new(
        "rest.density",
        "rest: max density error",
        format!(
            "{} (root mean square {})",
            pct(m.max_density_error),
            pct(m.rms_density_error)
        ),
        Value::Num(m.max_density_error),
        0.0,
    ));
    out.push(conservation("rest", &rest));
    Ok(out)
}

/// Taylor-Green at Re = 100: the max-speed decay against `e^(bt)` at t = 0.1
/// and at t = 1.
fn taylor_green(quick: bool, backend: BackendChoice) -> Result<Vec<Check>> {
    let t0 = Instant::now();
    let ov: &[&str] = if quick { &["resolution.dx=0.02"] } else { &[] };
    let tg = run_case("taylor-green", ov, backend)?;
    let side = if quick { 50 } else { 100 };
    let at = |t: f64| {
        tg.rows
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
            .and_then(|r| r.flow.decay_error)
            .unwrap_or(f64::NAN)
    };
    let name = |t: &str| {
        format!("taylor-green Re=100: max-speed decay vs e^(bt) at t = {t}, {side}×{side}")
    };
    let (e01, e1) = (at(0.1), tg.summary.metrics.decay_error.unwrap_or(f64::NAN));
    Ok(vec![
        Check::new(
            "taylor_green.early",
            name("0.1"),
            pct(e01),
            Value::Num(e01),
            t0.elapsed().as_secs_f64(),
        ),
        Check::new("taylor_green.late", name("1"), pct(e1), Value::Num(e1), 0.0),
    ])
}

/// Print the table; true when every check passed.
pub fn print_table(checks: &[Check]) -> bool {
    println!("| check | measured | expected | pass | s |");
    println!("|---|---|---|---|---|");
    for c in checks {
        println!("{}", c.row());
    }
    let failed = checks.iter().filter(|c| !c.pass && !c.info).count();
    let known = checks.iter().filter(|c| !c.pass && c.info).count();
    let passed = checks.len() - failed - known;
    println!("validation: {passed} passed, {failed} failed, {known} known limits not met");
    failed == 0
}
