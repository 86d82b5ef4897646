//! `rbc-sph validate --cells`: the paper-resolution cell checks of
//! issue-level targets (docs/physics.md §7, docs/cell.md), one group at a
//! time. The groups that read one run are tables of (case, overrides,
//! metric, spec) in [`GROUPS`]; those that compare runs are functions of
//! their own ([`super::cell_studies`]). Every bound is a spec in
//! [`super::SPECS`].

use super::cell_studies;
use super::{pct, Check, Value};
use crate::analysis;
use crate::error::Result;
use crate::run::{self, BackendChoice, Outcome, RunOptions};
use crate::scene::{Scene, Shape};
use std::collections::HashMap;
use std::rc::Rc;
use std::time::Instant;

/// Overrides that put `cases/shear.toml` (and its variants) at the paper's
/// resolution, Fig. 3: 4a / 78, 96 nodes. The scenes' default is coarser
/// (docs/accuracy.md).
pub const SHEAR_PAPER_RESOLUTION: [&str; 2] =
    ["resolution.dx=0.05128205128205128", "cell.0.nodes=96"];

/// The paper-resolution cell scenes behind `validate --cells`, embedded.
pub const CELL_CASES: [(&str, &str); 16] = [
    (
        "cases/suspension/study.toml",
        include_str!("../../cases/suspension/study.toml"),
    ),
    (
        "cases/suspension/margination.toml",
        include_str!("../../cases/suspension/margination.toml"),
    ),
    (
        "cases/cell-rest.toml",
        include_str!("../../cases/cell-rest.toml"),
    ),
    ("cases/shear.toml", include_str!("../../cases/shear.toml")),
    (
        "cases/shear-tumbling.toml",
        include_str!("../../cases/shear-tumbling.toml"),
    ),
    (
        "cases/shear-g-low.toml",
        include_str!("../../cases/shear-g-low.toml"),
    ),
    (
        "cases/shear-g-high.toml",
        include_str!("../../cases/shear-g-high.toml"),
    ),
    (
        "cases/channel.toml",
        include_str!("../../cases/channel.toml"),
    ),
    (
        "cases/channel-g-high.toml",
        include_str!("../../cases/channel-g-high.toml"),
    ),
    (
        "cases/channel-bending-low.toml",
        include_str!("../../cases/channel-bending-low.toml"),
    ),
    (
        "cases/contraction.toml",
        include_str!("../../cases/contraction.toml"),
    ),
    (
        "cases/shear-coarse.toml",
        include_str!("../../cases/shear-coarse.toml"),
    ),
    (
        "cases/channel-coarse.toml",
        include_str!("../../cases/channel-coarse.toml"),
    ),
    (
        "cases/contraction-coarse.toml",
        include_str!("../../cases/contraction-coarse.toml"),
    ),
    (
        "cases/ring-circle.toml",
        include_str!("../../cases/ring-circle.toml"),
    ),
    (
        "cases/ellipse-stiff.toml",
        include_str!("../../cases/ellipse-stiff.toml"),
    ),
];

/// End time of the `steady` group's knob runs (kt): long enough for the
/// membrane of the default shear cell to go more than half a turn.
pub const STEADY_UNTIL: f64 = 40.0;

/// End time of the `steady` group's G sweep (kt): long enough for every
/// cell of the sweep to go two half-turns after its start-up, so that the
/// last two half-turn means say how far the means still move.
pub const SWEEP_UNTIL: f64 = 80.0;

/// One run of a cell case: its outcome, its scene and its wall seconds.
pub(super) struct Run {
    pub o: Outcome,
    pub scene: Scene,
    pub secs: f64,
}

/// A `validate --cells` call: the backend, each run once however many
/// groups read it, and the checks so far (each printed as it is made).
pub(super) struct Ctx {
    pub backend: BackendChoice,
    runs: HashMap<String, Rc<Run>>,
    out: Vec<Check>,
}

impl Ctx {
    /// Run embedded cell case `stem` into `runs/validate-cells/<out>` with
    /// `overrides` on the call's backend (or once before: the same run).
    pub fn run(&mut self, stem: &str, out: &str, overrides: &[&str]) -> Result<Rc<Run>> {
        self.run_on(stem, out, overrides, self.backend)
    }

    /// [`Ctx::run`] on a given backend.
    pub fn run_on(
        &mut self,
        stem: &str,
        out: &str,
        overrides: &[&str],
        backend: BackendChoice,
    ) -> Result<Rc<Run>> {
        let key = format!("{out} {overrides:?} {backend:?}");
        if let Some(r) = self.runs.get(&key) {
            return Ok(r.clone());
        }
        let r = Rc::new(run_cell_case(stem, out, overrides, backend)?);
        self.runs.insert(key, r.clone());
        Ok(r)
    }

    /// Print a check's row and keep it.
    pub fn emit(&mut self, c: Check) {
        println!("{}", c.row());
        self.out.push(c);
    }
}

/// Run an embedded cell case into `runs/validate-cells/<out>`.
fn run_cell_case(stem: &str, out: &str, overrides: &[&str], backend: BackendChoice) -> Result<Run> {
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
    Ok(Run {
        o,
        scene,
        secs: t0.elapsed().as_secs_f64(),
    })
}

/// Cell 0's summary.
fn cell0(r: &Run) -> &run::CellSummary {
    &r.o.summary.metrics.cells[0]
}

/// One check read from one run: its spec, its name after the run's prefix,
/// and what it measures (the printed figure and the value for the bound).
pub(super) struct Row {
    id: &'static str,
    name: &'static str,
    metric: fn(&Run) -> (String, Value),
}

/// A run of a cell case and the checks read from it.
pub(super) struct Single {
    pub(super) case: &'static str,
    out: &'static str,
    overrides: &'static [&'static str],
    prefix: &'static str,
    rows: &'static [Row],
}

/// A group: runs with their checks, or a study that compares runs.
pub(super) enum Group {
    Table(&'static [Single]),
    Study(fn(&mut Ctx) -> Result<()>),
}

const LEAKAGE: Row = Row {
    id: "leakage",
    name: "leakage (largest seen)",
    metric: |r| {
        let l = cell0(r).max_leakage;
        (l.to_string(), Value::Num(l as f64))
    },
};

/// The largest `|f|` of cell 0 over every observation (not the last one:
/// the seeded lattice relaxes first).
fn largest(r: &Run, f: fn(&analysis::CellShape) -> f64) -> f64 {
    r.o.rows
        .iter()
        .map(|row| f(&row.cells[0]).abs())
        .fold(0.0, f64::max)
}

/// A cell at rest in still fluid at the paper's resolution keeps its shape
/// for 1e5 steps.
const REST: &[Single] = &[Single {
    case: "cell-rest",
    out: "cell-rest",
    overrides: &[],
    prefix: "cell at rest: ",
    rows: &[
        Row {
            id: "cell_rest.steps",
            name: "steps",
            metric: |r| {
                (
                    r.o.summary.steps.to_string(),
                    Value::Num(r.o.summary.steps as f64),
                )
            },
        },
        Row {
            id: "cell_rest.perimeter",
            name: "largest perimeter change, either sign",
            metric: |r| {
                let d = largest(r, |c| c.perimeter_change);
                (pct(d), Value::Num(d))
            },
        },
        Row {
            id: "cell_rest.area",
            name: "largest area change, either sign",
            metric: |r| {
                let d = largest(r, |c| c.area_change);
                (pct(d), Value::Num(d))
            },
        },
        LEAKAGE,
    ],
}];

/// The paper's resolution (Fig. 3: 96 nodes, 4a / 78), at the default Re.
const SHEAR: &[Single] = &[Single {
    case: "shear",
    out: "shear-paper",
    overrides: &SHEAR_PAPER_RESOLUTION,
    prefix: "shear (Fig. 3): ",
    rows: &[
        Row {
            id: "shear.aspect",
            name: "L/B",
            metric: |r| {
                (
                    format!("{:.3}", cell0(r).aspect_ratio),
                    Value::Num(cell0(r).aspect_ratio),
                )
            },
        },
        Row {
            id: "shear.inclination",
            name: "inclination θ",
            metric: |r| {
                let t = cell0(r).inclination_deg;
                (format!("{t:.2}°"), Value::Num(t))
            },
        },
        Row {
            id: "shear.motion",
            name: "motion",
            metric: |r| {
                (
                    cell0(r).motion.clone(),
                    Value::Text(cell0(r).motion.clone()),
                )
            },
        },
        Row {
            id: "shear.omega",
            name: "tank-treading rate ω/k (the paper's f/k)",
            metric: |r| {
                let c = cell0(r);
                let text = format!(
                    "{:.3} (f/k in turns {:.4})",
                    c.tank_treading_omega_over_k, c.tank_treading_f_over_k
                );
                (text, Value::Num(c.tank_treading_omega_over_k))
            },
        },
        Row {
            id: "shear.perimeter",
            name: "perimeter change",
            metric: |r| {
                (
                    pct(cell0(r).perimeter_change),
                    Value::Num(cell0(r).perimeter_change),
                )
            },
        },
        LEAKAGE,
        Row {
            id: "shear.density",
            name: "max density error",
            metric: |r| {
                let m = &r.o.summary.metrics;
                let text = match m.max_density_error_by_region {
                    Some(d) => format!(
                        "{} ({}; root mean square {})",
                        pct(m.max_density_error),
                        d.describe(3),
                        pct(m.rms_density_error)
                    ),
                    None => pct(m.max_density_error),
                };
                (text, Value::Num(m.max_density_error))
            },
        },
    ],
}];

/// A cell of L/B ≈ 3 flips half a turn in about T/2 = π (r + 1/r)/k ≈
/// 10.6/k (Jeffery), so both runs go to kt = 14; the extensional quadrant
/// stretches the membrane by ~10 %, and at every observation no fluid
/// particle may be on the wrong side of it.
const TUMBLING_ROWS: &[Row] = &[
    Row {
        id: "tumbling.motion",
        name: "motion",
        metric: |r| {
            (
                cell0(r).motion.clone(),
                Value::Text(cell0(r).motion.clone()),
            )
        },
    },
    LEAKAGE,
];

/// `tumbling` at the coarse twin's resolution (48 nodes, minutes here).
const TUMBLING: &[Single] = &[Single {
    case: "shear-tumbling",
    out: "shear-tumbling",
    overrides: &[
        "resolution.dx=0.10256410256410256",
        "cell.0.nodes=48",
        "run.until=14",
    ],
    prefix: "shear, Ê_B = 0.262 (48 nodes, kt = 14): ",
    rows: TUMBLING_ROWS,
}];

/// `tumbling-paper` at the paper's (96 nodes, 4a / 78), where the bending
/// limit holds Δt to 9.9e-6 at Ê_B = 0.262: 1.4 million steps, hours here
/// (docs/cell.md "Tumbling").
const TUMBLING_PAPER: &[Single] = &[Single {
    case: "shear-tumbling",
    out: "shear-tumbling-paper",
    overrides: &[
        SHEAR_PAPER_RESOLUTION[0],
        SHEAR_PAPER_RESOLUTION[1],
        "run.until=14",
    ],
    prefix: "shear, Ê_B = 0.262 (paper resolution, 96 nodes, kt = 14): ",
    rows: TUMBLING_ROWS,
}];

/// The spread `(max - min)/|max|` of a cell-0 figure over the last time
/// unit (a/U_m) of a run.
fn late_spread(r: &Run, f: fn(&analysis::CellShape) -> f64) -> f64 {
    let end = r.o.rows.last().map_or(0.0, |row| row.time);
    let (lo, hi) =
        r.o.rows
            .iter()
            .filter(|row| row.time >= end - 1.0)
            .map(|row| f(&row.cells[0]))
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    (hi - lo) / hi.abs().max(1e-12)
}

/// The channel at the paper's resolution (Fig. 6), steady by U_m t/a ≈ 9.
pub(super) const CHANNEL: Single = Single {
    case: "channel",
    out: "channel",
    overrides: &[],
    prefix: "channel (Fig. 6): ",
    rows: &[
        Row {
            id: "channel.depth",
            name: "parachute depth (> 0: the axis leads the rim)",
            metric: |r| {
                let d = cell0(r).parachute_depth;
                (format!("{d:+.3} a"), Value::Num(d))
            },
        },
        Row {
            id: "channel.off_axis",
            name: "centroid off the axis, |Δy|",
            metric: |r| {
                let off = cell0(r).centroid[1] - 0.5 * r.scene.file.domain.height;
                (format!("{off:+.4} a"), Value::Num(off.abs()))
            },
        },
        Row {
            id: "channel.perimeter",
            name: "perimeter change, either sign",
            metric: |r| {
                let p = cell0(r).perimeter_change;
                (pct(p), Value::Num(p.abs()))
            },
        },
        LEAKAGE,
        Row {
            id: "channel.steady",
            name: "steady over the last a/U_m (spread of L/B, of parachute depth)",
            metric: |r| {
                let (a, d) = (
                    late_spread(r, |c| c.aspect_ratio),
                    late_spread(r, |c| c.parachute_depth),
                );
                (format!("{}, {}", pct(a), pct(d)), Value::Num(a.max(d)))
            },
        },
    ],
};

const CONTRACTION: &[Single] = &[Single {
    case: "contraction",
    out: "contraction",
    overrides: &[],
    prefix: "contraction (Fig. 9): ",
    rows: &[LEAKAGE],
}];

/// The ring's rotation rate, against k/2 (and the box's own answer).
const RING_ROWS: &[Row] = &[Row {
    id: "rings.omega",
    name: "|ω|/k",
    metric: |r| {
        let w = cell0(r).rotation_over_k;
        let beside = against_box(&r.scene, w, "a rigid circle in this box at Re = 0.1");
        (format!("{w:.4}{beside}"), Value::Num(w))
    },
}];

/// The ring as the scene has it, then with particle shifting (not the
/// paper's scheme): what the shear-built particle disorder costs the rate
/// (docs/cell.md, "The exact answers"); and the stiff ellipse's period.
const RINGS: &[Single] = &[
    Single {
        case: "ring-circle",
        out: "ring-circle",
        overrides: &[],
        prefix: "circular ring: ",
        rows: RING_ROWS,
    },
    Single {
        case: "ring-circle",
        out: "ring-circle-shifted",
        overrides: &["fluid.shifting=5"],
        prefix: "circular ring, particle shifting A = 5 (not the paper's scheme): ",
        rows: RING_ROWS,
    },
    Single {
        case: "ellipse-stiff",
        out: "ellipse-stiff",
        overrides: &[],
        prefix: "stiff ellipse: ",
        rows: &[Row {
            id: "rings.jeffery",
            name: "tumbling period kT",
            metric: |r| {
                let b = r.scene.file.cell[0].aspect;
                let jeffery = 2.0 * std::f64::consts::PI * (1.0 + b * b) / b;
                let kt = cell0(r).tumbling_period_k.unwrap_or(f64::NAN);
                let beside = against_box(&r.scene, kt, "creeping flow in this box");
                (
                    format!("{kt:.3} (Jeffery {jeffery:.3}{beside})"),
                    Value::Against(kt, jeffery),
                )
            },
        }],
    },
];

/// The groups of `validate --cells`, in the order they run.
pub(super) const GROUPS: [(&str, Group); 13] = [
    ("rest", Group::Table(REST)),
    ("shear", Group::Table(SHEAR)),
    ("knobs", Group::Study(cell_studies::knobs)),
    ("steady", Group::Study(cell_studies::steady)),
    ("backends", Group::Study(cell_studies::backends)),
    ("tumbling", Group::Table(TUMBLING)),
    ("tumbling-paper", Group::Table(TUMBLING_PAPER)),
    ("g-sweep", Group::Study(cell_studies::g_sweep)),
    ("channel", Group::Table(&[CHANNEL])),
    (
        "channel-variants",
        Group::Study(cell_studies::channel_variants),
    ),
    ("contraction", Group::Table(CONTRACTION)),
    ("rings", Group::Table(RINGS)),
    ("suspension", Group::Study(super::suspension::suspension)),
];

/// Groups that run only when named (`--group`): the suspension study takes
/// about an hour on two cores.
const ON_REQUEST: [&str; 1] = ["suspension"];

/// The groups' names, for `--group`.
pub const CELL_GROUPS: [&str; 13] = {
    let mut names = [""; 13];
    let mut k = 0;
    while k < 13 {
        names[k] = GROUPS[k].0;
        k += 1;
    }
    names
};

/// The cell checks of `groups` (names from [`CELL_GROUPS`]; empty: all).
/// Each check prints as soon as its runs end.
pub fn cells(groups: &[String], backend: BackendChoice) -> Result<Vec<Check>> {
    let mut ctx = Ctx {
        backend,
        runs: HashMap::new(),
        out: Vec::new(),
    };
    for (name, group) in &GROUPS {
        let asked = groups.iter().any(|g| g == name);
        if !asked && (!groups.is_empty() || ON_REQUEST.contains(name)) {
            continue;
        }
        match group {
            Group::Table(runs) => {
                for s in *runs {
                    let r = ctx.run(s.case, s.out, s.overrides)?;
                    for (k, row) in s.rows.iter().enumerate() {
                        let (measured, value) = (row.metric)(&r);
                        let secs = if k == 0 { r.secs } else { 0.0 };
                        let name = format!("{}{}", s.prefix, row.name);
                        ctx.emit(Check::new(row.id, name, measured, value, secs));
                    }
                }
            }
            Group::Study(f) => f(&mut ctx)?,
        }
    }
    Ok(ctx.out)
}

/// Every id the tables name, for the test that they are all specs.
#[cfg(test)]
pub(super) fn table_ids() -> Vec<&'static str> {
    let mut ids = Vec::new();
    for (_, g) in &GROUPS {
        if let Group::Table(runs) = g {
            ids.extend(runs.iter().flat_map(|s| s.rows.iter().map(|r| r.id)));
        }
    }
    ids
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

#[cfg(test)]
mod tests {
    use super::*;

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

    /// The group names are the table's, in its order.
    #[test]
    fn group_names_follow_the_table() {
        assert_eq!(CELL_GROUPS[0], "rest");
        assert_eq!(CELL_GROUPS[11], "rings");
        assert_eq!(CELL_GROUPS.len(), GROUPS.len());
    }
}
