//! Run outputs: `metrics.csv` (one row per observation, flushed as it goes,
//! so a stopped run keeps every good row) and `summary.json` (written
//! atomically: temporary file, then rename). Also the progress display.

pub mod frames;
pub mod vtk;

use crate::error::{Error, Result};
use crate::run::suspension::SuspensionRow;
use crate::run::{Row, Summary};
use crate::state::dvec2;
use indicatif::{ProgressBar, ProgressStyle};
use std::fs::{self, File};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

fn io_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// Write `bytes` to `path` atomically (same-directory temporary file, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        f.write_all(bytes).map_err(|e| io_err(&tmp, e))?;
        f.sync_all().map_err(|e| io_err(&tmp, e))?;
    }
    fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

/// Check that `dir` can take a run's output: absent, empty, or `force`.
pub fn check_out_dir(dir: &Path, force: bool) -> Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            return Err(io_err(dir, "exists and is not a directory"));
        }
        let non_empty = fs::read_dir(dir)
            .map_err(|e| io_err(dir, e))?
            .next()
            .is_some();
        if non_empty && !force {
            return Err(io_err(
                dir,
                "output directory is not empty (use --force to write into it)",
            ));
        }
    }
    Ok(())
}

/// Writes one run's files.
pub struct RunWriter {
    dir: PathBuf,
    csv: csv::Writer<File>,
    header: bool,
    /// Whether the header has the density-error regions' columns (set by the
    /// first row; a run resumed from a checkpoint made before they existed
    /// keeps its header, and its later rows leave them out).
    regions: bool,
    /// Whether the rows carry the suspension's columns (fixed at the first row).
    suspension: bool,
    /// The scene's sections, whose columns follow (`section_<name>_*`).
    sections: Vec<String>,
}

impl RunWriter {
    /// Create the directory and `metrics.csv`.
    pub fn create(dir: &Path, force: bool, sections: Vec<String>) -> Result<RunWriter> {
        check_out_dir(dir, force)?;
        fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let path = dir.join("metrics.csv");
        let f = File::create(&path).map_err(|e| io_err(&path, e))?;
        Ok(RunWriter {
            dir: dir.to_path_buf(),
            csv: csv::Writer::from_writer(f),
            header: false,
            regions: false,
            suspension: false,
            sections,
        })
    }

    /// Reopen a run's directory to continue after `rows`: `metrics.csv` is
    /// rewritten (atomically) with exactly those rows, then appended to.
    pub fn reopen(dir: &Path, rows: &[Row], sections: Vec<String>) -> Result<RunWriter> {
        let path = dir.join("metrics.csv");
        let tmp = dir.join("metrics.csv.tmp");
        let f = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        let mut w = RunWriter {
            dir: dir.to_path_buf(),
            csv: csv::Writer::from_writer(f),
            header: false,
            regions: false,
            suspension: false,
            sections,
        };
        for r in rows {
            w.row(r)?;
        }
        w.flush()?;
        fs::rename(&tmp, &path).map_err(|e| io_err(&path, e))?;
        let f = fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| io_err(&path, e))?;
        Ok(RunWriter {
            dir: dir.to_path_buf(),
            csv: csv::Writer::from_writer(f),
            header: true,
            regions: w.regions,
            suspension: w.suspension,
            sections: w.sections,
        })
    }

    /// Append an observation.
    pub fn row(&mut self, r: &Row) -> Result<()> {
        let path = self.dir.join("metrics.csv");
        let err = |e: csv::Error| io_err(&path, e);
        if !self.header {
            self.regions = r.density_regions.is_some();
            self.suspension = r.suspension.is_some();
            self.csv
                .write_record(header(
                    r.cells.len(),
                    self.regions,
                    self.suspension,
                    &self.sections,
                ))
                .map_err(err)?;
            self.header = true;
        }
        self.csv
            .write_record(fields(r, self.regions, self.suspension))
            .map_err(err)?;
        self.flush()
    }

    /// Flush the CSV.
    pub fn flush(&mut self) -> Result<()> {
        let path = self.dir.join("metrics.csv");
        self.csv.flush().map_err(|e| io_err(&path, e))
    }

    /// Write `summary.json` atomically.
    pub fn summary(&mut self, s: &Summary) -> Result<()> {
        self.flush()?;
        let path = self.dir.join("summary.json");
        let text = serde_json::to_string_pretty(s).map_err(|e| io_err(&path, e))?;
        write_atomic(&path, text.as_bytes())
    }
}

/// For the channel validation flows, append the velocity profile (mean `v_x`
/// of each lattice row against the exact solution) at the start-up sample
/// times and the end to `profiles.csv`.
pub fn write_profile(
    dir: &Path,
    scene: &crate::scene::Scene,
    s: &crate::state::State,
    dt: f64,
    until: f64,
) -> Result<()> {
    use crate::scene::Flow;
    if !matches!(
        scene.file.flow,
        Flow::Poiseuille { .. } | Flow::Couette { .. }
    ) {
        return Ok(());
    }
    let tv = crate::analysis::viscous_time(scene);
    let at_sample = crate::run::PROFILE_TIMES
        .iter()
        .any(|f| (s.time - f * tv).abs() < 0.5 * dt);
    let at_end = (s.time - until).abs() < 0.5 * dt;
    if !(at_sample || at_end) {
        return Ok(());
    }
    let dx = scene.dx();
    let rows = (scene.file.domain.height / dx).round() as usize;
    let mut sum = vec![(0.0, 0usize); rows];
    for i in 0..s.len() {
        if crate::state::Kind::from_u32(s.kind[i]).is_moving() {
            let r = ((s.pos[i][1] / dx).floor().max(0.0) as usize).min(rows - 1);
            sum[r].0 += s.vel[i][0];
            sum[r].1 += 1;
        }
    }
    let path = dir.join("profiles.csv");
    let new = !path.exists();
    let mut f = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| io_err(&path, e))?;
    let mut text = String::new();
    if new {
        text.push_str("time,y,vx,exact\n");
    }
    for (r, (v, n)) in sum.iter().enumerate() {
        if *n > 0 {
            let y = (r as f64 + 0.5) * dx;
            let ex = crate::analysis::exact_velocity(scene, dvec2(0.0, y), s.time)
                .map(|e| e.0[0])
                .unwrap_or(f64::NAN);
            text.push_str(&format!(
                "{:.8e},{y:.6e},{:.6e},{ex:.6e}\n",
                s.time,
                v / *n as f64
            ));
        }
    }
    f.write_all(text.as_bytes()).map_err(|e| io_err(&path, e))
}

/// How a `metrics.csv` field is written: in `e` notation to a number of
/// decimals, as an integer, or empty where the scene has no such figure.
pub enum Field {
    /// `{:.N e}`.
    Sci(f64, usize),
    /// An integer.
    Int(u64),
    /// A signed integer.
    Signed(i64),
    /// `{:.6e}`, or empty.
    Opt(Option<f64>),
}

impl Field {
    fn text(&self) -> String {
        match *self {
            Field::Sci(v, d) => format!("{v:.d$e}"),
            Field::Int(n) => n.to_string(),
            Field::Signed(n) => n.to_string(),
            Field::Opt(v) => v.map(|x| format!("{x:.6e}")).unwrap_or_default(),
        }
    }
}

/// A column: its name and how a record gives its field.
pub type Column<T, F> = (&'static str, fn(&T) -> F);

/// The flow columns of `metrics.csv`, in order: each column's name and how
/// a row gives its field. The header, the values and every reader of the
/// file (`rbc-sph figure`, the tests) go by these names.
pub const FLOW_COLUMNS: [Column<Row, Field>; 11] = [
    ("time", |r| Field::Sci(r.time, 8)),
    ("step", |r| Field::Int(r.step)),
    ("dt", |r| Field::Sci(r.dt, 6)),
    ("max_density_error", |r| {
        Field::Sci(r.flow.max_density_error, 6)
    }),
    ("max_speed", |r| Field::Sci(r.flow.max_speed, 6)),
    ("kinetic_energy", |r| Field::Sci(r.flow.kinetic_energy, 6)),
    ("linf_error", |r| Field::Opt(r.flow.linf_error)),
    ("decay_error", |r| Field::Opt(r.flow.decay_error)),
    ("wall_crossings", |r| {
        Field::Int(r.flow.wall_crossings as u64)
    }),
    ("leakage", |r| Field::Int(r.leakage as u64)),
    ("rms_density_error", |r| {
        Field::Sci(r.flow.rms_density_error, 6)
    }),
];

/// The columns of each cell `i`, named `cell{i}_{name}`, in order, each
/// written `{:.6e}`.
pub const CELL_COLUMNS: [Column<crate::analysis::CellShape, f64>; 11] = [
    ("area_change", |c| c.area_change),
    ("perimeter_change", |c| c.perimeter_change),
    ("aspect_ratio", |c| c.aspect_ratio),
    ("taylor_deformation", |c| c.taylor_deformation),
    ("inclination_deg", |c| c.inclination_deg),
    ("centroid_x", |c| c.centroid[0]),
    ("centroid_y", |c| c.centroid[1]),
    ("parachute_depth", |c| c.parachute_depth),
    ("max_stretch", |c| c.max_stretch),
    ("axial_thickness", |c| c.axial_thickness),
    ("rim_curvature", |c| c.rim_curvature),
];

/// The density-error regions' columns (scenes with cells), each `{:.6e}`;
/// empty in a row without them.
pub const REGION_COLUMNS: [Column<crate::analysis::DensityErrorRegions, f64>; 3] = [
    ("density_error_membrane", |d| d.membrane),
    ("density_error_near_membrane", |d| d.near_membrane),
    ("density_error_away", |d| d.away),
];

/// The suspension's columns (scenes with `[suspension]`), each `{:.6e}`
/// (`relative_viscosity` and a group's wall distance empty where the scene
/// has none); the hematocrit
/// profile goes to `summary.json` only.
pub const SUSPENSION_COLUMNS: [Column<SuspensionRow, Option<f64>>; 9] = [
    ("tube_hematocrit", |s| Some(s.tube_hematocrit)),
    ("discharge_hematocrit", |s| Some(s.discharge_hematocrit)),
    ("flow_rate", |s| Some(s.flow_rate)),
    ("relative_viscosity", |s| s.relative_viscosity),
    ("cell_velocity_ratio", |s| Some(s.cell_velocity_ratio)),
    ("cell_free_layer_bottom", |s| Some(s.cell_free_layer[0])),
    ("cell_free_layer_top", |s| Some(s.cell_free_layer[1])),
    ("wall_distance_normal", |s| s.wall_distance[0]),
    ("wall_distance_stiff", |s| s.wall_distance[1]),
];

/// Each section's columns, named `section_<name>_<column>`, in order.
pub const SECTION_COLUMNS: [Column<crate::run::sections::SectionRow, Field>; 3] = [
    ("flux", |s| Field::Sci(s.flux, 6)),
    ("cell_flux", |s| Field::Sci(s.cell_flux, 6)),
    ("cells_crossed", |s| Field::Signed(s.cells_crossed)),
];

/// The header of `metrics.csv` for `cells` cells, with the regions' and
/// the suspension's columns or without, and the columns of the sections
/// named.
pub fn header(cells: usize, regions: bool, suspension: bool, sections: &[String]) -> Vec<String> {
    let flow = FLOW_COLUMNS.iter().map(|c| c.0.to_string());
    let cell =
        (0..cells).flat_map(|i| CELL_COLUMNS.iter().map(move |c| format!("cell{i}_{}", c.0)));
    let region = REGION_COLUMNS
        .iter()
        .filter(|_| regions)
        .map(|c| c.0.to_string());
    let susp = SUSPENSION_COLUMNS
        .iter()
        .filter(|_| suspension)
        .map(|c| c.0.to_string());
    let sect = sections.iter().flat_map(|name| {
        SECTION_COLUMNS
            .iter()
            .map(move |c| format!("section_{name}_{}", c.0))
    });
    flow.chain(cell)
        .chain(region)
        .chain(susp)
        .chain(sect)
        .collect()
}

/// One row's fields, in [`header`]'s order.
fn fields(r: &Row, regions: bool, suspension: bool) -> Vec<String> {
    let mut out: Vec<String> = FLOW_COLUMNS.iter().map(|c| c.1(r).text()).collect();
    for c in &r.cells {
        out.extend(CELL_COLUMNS.iter().map(|k| format!("{:.6e}", k.1(c))));
    }
    if regions {
        out.extend(REGION_COLUMNS.iter().map(|k| {
            r.density_regions
                .map(|d| format!("{:.6e}", k.1(&d)))
                .unwrap_or_default()
        }));
    }
    if suspension {
        out.extend(SUSPENSION_COLUMNS.iter().map(|k| {
            r.suspension
                .as_ref()
                .and_then(k.1)
                .map(|v| format!("{v:.6e}"))
                .unwrap_or_default()
        }));
    }
    for sec in &r.sections {
        out.extend(SECTION_COLUMNS.iter().map(|k| k.1(sec).text()));
    }
    out
}

/// A progress bar with ETA on a terminal, plain lines at every tenth otherwise.
pub struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    until: f64,
    next: std::cell::Cell<f64>,
}

impl Progress {
    /// A progress display for a run to `until`.
    pub fn new(enabled: bool, until: f64) -> Progress {
        let term = enabled && std::io::stderr().is_terminal();
        let bar = term.then(|| {
            let b = ProgressBar::new(1000);
            if let Ok(st) = ProgressStyle::with_template(
                "{bar:40} {percent:>3}% t={msg} elapsed {elapsed} ETA {eta}",
            ) {
                b.set_style(st);
            }
            b
        });
        Progress {
            bar,
            plain: enabled && !term,
            until,
            next: std::cell::Cell::new(0.1),
        }
    }

    /// Report simulated time `t`.
    pub fn update(&self, t: f64) {
        let frac = (t / self.until).clamp(0.0, 1.0);
        if let Some(b) = &self.bar {
            b.set_position((frac * 1000.0) as u64);
            b.set_message(format!("{t:.4}"));
        } else if self.plain && frac + 1e-9 >= self.next.get() {
            eprintln!("  t = {t:.4} ({:.0}%)", frac * 100.0);
            self.next.set(self.next.get() + 0.1);
        }
    }

    /// Done.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Print the stage timings of a run.
pub fn print_stage_table(s: &Summary) {
    let total: f64 = s.stage_seconds.iter().map(|(_, t)| t).sum();
    eprintln!(
        "{} particles × {} steps in {:.2} s = {:.3e} particle-steps/s ({})",
        s.particles, s.steps_timed, s.wall_seconds, s.particle_steps_per_second, s.adapter
    );
    for (name, t) in &s.stage_seconds {
        eprintln!(
            "  {name:<14} {t:>9.3} s  {:>5.1}%",
            100.0 * t / total.max(1e-12)
        );
    }
}
