//! The run driver: seed a scene, pick a backend, step to each observation,
//! measure, detect blow-ups, and write `metrics.csv` and `summary.json`.

use crate::analysis::{self, CellTracker, FlowMetrics};
use crate::backend::Backend;
use crate::cpu::CpuBackend;
use crate::error::Result;
use crate::gpu::{GpuBackend, GpuContext};
use crate::output;
use crate::params::Params;
use crate::plan::Plan;
use crate::scene::{seed, Flow, Scene};
use crate::state::DVec2;
use crate::state::{Geometry, Ring, State};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

pub mod observers;
pub mod sections;
pub mod suspension;

/// Which backend to run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// The fastest available for this scene (docs/performance.md).
    Auto,
    /// WGSL compute shaders through wgpu.
    Gpu,
    /// The CPU reference path.
    Cpu,
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Overrides `run.until`.
    pub until: Option<f64>,
    /// Backend.
    pub backend: BackendChoice,
    /// Output directory; `None` keeps everything in memory.
    pub out: Option<PathBuf>,
    /// Allow a non-empty output directory.
    pub force: bool,
    /// Print the Plan and progress.
    pub verbose: bool,
    /// Write `checkpoint.json` at this simulated-time interval.
    pub checkpoint_every: Option<f64>,
    /// PNG frames over the run (0: none).
    pub frames: u32,
    /// Frame size in pixels.
    pub frame_size: (u32, u32),
    /// Frame colouring.
    pub color_by: output::frames::ColorBy,
    /// VTK files over the run (0: none).
    pub vtk: u32,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            until: None,
            backend: BackendChoice::Cpu,
            out: None,
            force: false,
            verbose: false,
            checkpoint_every: None,
            frames: 0,
            frame_size: (1200, 600),
            color_by: output::frames::ColorBy::Kind,
            vtk: 0,
        }
    }
}

/// One row of `metrics.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Row {
    /// Simulated time.
    pub time: f64,
    /// Steps so far.
    pub step: u64,
    /// Current Δt.
    pub dt: f64,
    /// Fluid measures.
    pub flow: FlowMetrics,
    /// One entry per cell.
    pub cells: Vec<analysis::CellShape>,
    /// Leakage over all cells.
    pub leakage: usize,
    /// The largest density error on the membrane, next to it and away from
    /// it (scenes with cells).
    #[serde(default)]
    pub density_regions: Option<analysis::DensityErrorRegions>,
    /// A membrane node inside another cell, if any (scenes with two cells
    /// or more).
    #[serde(default)]
    pub crossing: Option<analysis::Crossing>,
    /// The suspension's figures (scenes with `[suspension]`).
    #[serde(default)]
    pub suspension: Option<suspension::SuspensionRow>,
    /// Each `[[observe.section]]`'s figures.
    #[serde(default)]
    pub sections: Vec<sections::SectionRow>,
}

/// Per-cell results in `summary.json` (`metrics.cells[i]`).
#[derive(Debug, Clone, Serialize)]
pub struct CellSummary {
    /// `L/B`.
    pub aspect_ratio: f64,
    /// The final membrane nodes relative to the centroid (for shape overlays).
    pub shape: Vec<DVec2>,
    /// Taylor `D`.
    pub taylor_deformation: f64,
    /// `θ`, degrees.
    pub inclination_deg: f64,
    /// `ΔP/P0`.
    pub perimeter_change: f64,
    /// `ΔA/A0`.
    pub area_change: f64,
    /// `tank-treading`, `tumbling` or `steady`.
    pub motion: String,
    /// Tank-treading frequency (inverse period, turns per time) over the shear
    /// rate (shear scenes), else the frequency itself.
    pub tank_treading_f_over_k: f64,
    /// Tank-treading angular rate of the membrane's elliptic phase (the mean
    /// over its nodes) over the shear rate, `|φ̇|/k` = `2π f/k`: the quantity
    /// the paper calls `f/k` (docs/cell.md, "What the paper's f/k is").
    pub tank_treading_omega_over_k: f64,
    /// The same from the marker node alone (docs/physics.md §6's literal definition).
    pub marker_omega_over_k: f64,
    /// Full tumbling period times the shear rate, `kT`, once the axis has
    /// turned through π twice (Jeffery: `2π (a² + b²)/(a b)`).
    pub tumbling_period_k: Option<f64>,
    /// Inclination rate (rad per time) over the later half of the run.
    pub tumbling_rate: f64,
    /// Means of `θ` and `L/B` over the membrane's last half-turn (one period
    /// of a periodic treading; `null` until the membrane has gone that far).
    pub half_turn_mean: Option<analysis::HalfTurnMean>,
    /// The same over the half-turn before it: the two differ by how far the
    /// means are from settled (`null` until the membrane has gone a turn).
    pub previous_half_turn_mean: Option<analysis::HalfTurnMean>,
    /// Membrane angular velocity about the centroid (the mean over its nodes)
    /// over the shear rate, `|ω|/k` (later half; a rigid circular ring gives 0.5).
    pub rotation_over_k: f64,
    /// The same from the marker node alone.
    pub marker_rotation_over_k: f64,
    /// Wrong-side fluid particles at the end.
    pub leakage: usize,
    /// Largest leakage seen.
    pub max_leakage: usize,
    /// Parachute depth, `a`.
    pub parachute_depth: f64,
    /// Length along the flow through the centroid, `a` (the centre's thickness).
    pub axial_thickness: f64,
    /// Largest node curvature `|κ|`, `1/a` (how pointed the rim is).
    pub rim_curvature: f64,
    /// Centroid at the end.
    pub centroid: DVec2,
    /// Centroid velocity over the later half.
    pub velocity: DVec2,
    /// Largest `ΔP/P0` magnitude seen.
    pub max_perimeter_drift: f64,
    /// Largest `ΔA/A0` magnitude seen.
    pub max_area_drift: f64,
}

/// Final metrics in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Metrics {
    /// L∞ velocity error against the exact solution at the end, over the peak speed.
    pub linf_error: Option<f64>,
    /// `(t / (L²/ν), error)` at the start-up sample times.
    pub profile_errors: Vec<(f64, f64)>,
    /// Taylor-Green: error of the decay of the maximum speed at the end.
    pub decay_error: Option<f64>,
    /// Largest density error seen in the run.
    pub max_density_error: f64,
    /// The largest, over the run's observations, of the root mean square
    /// density error of the fluid and membrane particles.
    pub rms_density_error: f64,
    /// The same on the membrane nodes, in the fluid within `2h` of a node and
    /// in the fluid farther away, each the largest of the run (scenes with
    /// cells).
    pub max_density_error_by_region: Option<analysis::DensityErrorRegions>,
    /// The largest density error of the initial state, before any step (no
    /// observation sees it; after `resolution.relax_steps`, if any), and the
    /// same by region (scenes with cells).
    pub seeded_density_error: f64,
    /// See `seeded_density_error`.
    pub seeded_density_error_by_region: Option<analysis::DensityErrorRegions>,
    /// Largest speed at the end over the sound speed.
    pub max_speed_over_c: f64,
    /// Moving particles outside the fluid region at any observation.
    pub wall_crossings: usize,
    /// Total mass at the start and at the end (must be equal).
    pub mass: [f64; 2],
    /// Cells.
    pub cells: Vec<CellSummary>,
    /// Scenes with `[suspension]`: hematocrits, relative viscosity,
    /// cell-free layer and profile ([`suspension::SuspensionSummary`]).
    pub suspension: Option<suspension::SuspensionSummary>,
    /// Each `[[observe.section]]` over the later half.
    pub sections: Vec<sections::SectionSummary>,
    /// The two sections of `[observe] split`: their shares of the flow and
    /// of the cells.
    pub split: Option<sections::SplitSummary>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The crate version and the git commit of the build (`-dirty` when its
    /// tracked files differed from that commit).
    pub build: crate::BuildInfo,
    /// Scene name.
    pub scene: String,
    /// Scene file.
    pub source: String,
    /// The `--set` overrides the scene was loaded with, in order: with
    /// `source` and `build`, what reproduces the run.
    pub overrides: Vec<String>,
    /// Backend name.
    pub backend: String,
    /// Adapter or CPU description.
    pub adapter: String,
    /// Particles (all kinds).
    pub particles: usize,
    /// Membrane nodes.
    pub membrane_nodes: usize,
    /// Steps taken.
    pub steps: u64,
    /// Steps taken by this process, the ones `wall_seconds` timed (fewer
    /// than `steps` in a resumed run).
    pub steps_timed: u64,
    /// Simulated time.
    pub simulated_time: f64,
    /// Wall seconds of this process's stepping loop (observers included).
    pub wall_seconds: f64,
    /// `particles × steps_timed / wall_seconds`.
    pub particle_steps_per_second: f64,
    /// The Plan.
    pub plan: Plan,
    /// Seconds per stage.
    pub stage_seconds: Vec<(String, f64)>,
    /// Observation intervals done again with a sort before every evaluation
    /// because a particle outran the neighbour grid's skin
    /// (`resolution.sort_every > 1`; 0 otherwise).
    pub skin_redone: u64,
    /// Final metrics.
    pub metrics: Metrics,
    /// Resolved scene quantities.
    pub resolved: Resolved,
}

/// Derived scene quantities, for the record.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    /// `h`.
    pub h: f64,
    /// `dx`.
    pub dx: f64,
    /// Sound speed.
    pub sound_speed: f64,
    /// Plasma viscosity.
    pub mu_plasma: f64,
    /// Cytoplasm viscosity.
    pub mu_cytoplasm: f64,
    /// Body force.
    pub body_force: [f64; 2],
    /// Membrane moduli.
    pub moduli: Option<crate::scene::Moduli>,
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The summary.
    pub summary: Summary,
    /// Every observation.
    pub rows: Vec<Row>,
    /// The final state.
    pub state: State,
}

/// Make the backend for a scene.
pub fn make_backend(
    choice: BackendChoice,
    scene: &Scene,
    geo: Geometry,
    plan: Plan,
    rings: Vec<Ring>,
    state: State,
) -> Result<Box<dyn Backend>> {
    let cpu = |geo, plan, rings, state| -> Result<Box<dyn Backend>> {
        Ok(Box::new(CpuBackend::new(
            geo,
            Params::new(scene),
            plan,
            rings,
            state,
        )))
    };
    let gpu = |ctx, geo, plan: Plan, rings: Vec<Ring>, state: State| -> Result<Box<dyn Backend>> {
        let prm = Params::new(scene);
        let plan = plan.for_gpu(scene);
        Ok(Box::new(GpuBackend::new(
            ctx, geo, prm, plan, &rings, &state,
        )?))
    };
    match choice {
        BackendChoice::Cpu => cpu(geo, plan, rings, state),
        BackendChoice::Gpu => gpu(GpuContext::new()?, geo, plan, rings, state),
        BackendChoice::Auto => match GpuContext::new() {
            // A hardware GPU is always faster; on the software adapter the CPU
            // path measured faster at every size here (docs/performance.md, "auto").
            Ok(ctx) if !ctx.software => gpu(ctx, geo, plan, rings, state),
            _ => cpu(geo, plan, rings, state),
        },
    }
}

/// Observation times: every `observe_every`, plus the start-up sample times of
/// the channel validation flows, plus the end.
fn schedule(scene: &Scene, until: f64) -> Vec<f64> {
    let every = scene.observe_every();
    let mut t: Vec<f64> = (1..)
        .map(|k| k as f64 * every)
        .take_while(|&x| x < until * (1.0 - 1e-9))
        .collect();
    if matches!(
        scene.file.flow,
        Flow::Poiseuille { .. } | Flow::Couette { .. }
    ) {
        let tv = analysis::viscous_time(scene);
        t.extend(PROFILE_TIMES.iter().map(|f| f * tv).filter(|&x| x < until));
    }
    t.push(until);
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    t
}

/// Start-up profile sample times in viscous times `L²/ν` (Morris et al. 1997, Fig. 2-3).
pub const PROFILE_TIMES: [f64; 3] = [0.0225, 0.045, 0.1125];

/// Everything needed to continue a run exactly: the scene as given, the
/// state, the time step and every observation so far (all the summary's
/// figures derive from those rows).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Scene file name.
    pub source: String,
    /// Scene file text.
    pub text: String,
    /// `--set` overrides.
    pub overrides: Vec<String>,
    /// End time.
    pub until: f64,
    /// Backend.
    pub backend: BackendChoice,
    /// Checkpoint interval.
    pub checkpoint_every: Option<f64>,
    /// Frames, size, colouring and VTK files asked for.
    pub frames: (u32, (u32, u32), output::frames::ColorBy, u32),
    /// The state at the checkpoint.
    pub state: State,
    /// The time step in force.
    pub dt: f64,
    /// Observations so far.
    pub rows: Vec<Row>,
}

/// Run a scene.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Outcome> {
    run_from(scene, opts, None)
}

/// Continue the run checkpointed in `dir`, to its own end or to `until`.
/// A new end changes nothing before the checkpoint and, where the scene fixes
/// `run.observe_every`, gives the rows and summary of an uninterrupted run
/// to that end (frames are spaced over the new length).
pub fn resume(dir: &std::path::Path, until: Option<f64>, verbose: bool) -> Result<Outcome> {
    let path = dir.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).map_err(|e| crate::error::Error::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    let ck: Checkpoint = serde_json::from_str(&text).map_err(|e| crate::error::Error::Io {
        path: path.display().to_string(),
        reason: format!("not a checkpoint: {e}"),
    })?;
    let scene = Scene::from_str(&ck.text, &ck.source, &ck.overrides)?;
    if let Some(t) = until {
        if !(t.is_finite() && t > ck.state.time) {
            return Err(crate::error::Error::Io {
                path: path.display().to_string(),
                reason: format!(
                    "--until {t} must be later than the checkpoint's t = {}",
                    ck.state.time
                ),
            });
        }
    }
    let opts = RunOptions {
        until: Some(until.unwrap_or(ck.until)),
        backend: ck.backend,
        out: Some(dir.to_path_buf()),
        force: true,
        verbose,
        checkpoint_every: ck.checkpoint_every,
        frames: ck.frames.0,
        frame_size: ck.frames.1,
        color_by: ck.frames.2,
        vtk: ck.frames.3,
    };
    run_from(&scene, &opts, Some(ck))
}

/// The run on one of the CPU path's worker threads ([`crate::cpu::in_pool`]).
fn run_from(scene: &Scene, opts: &RunOptions, from: Option<Checkpoint>) -> Result<Outcome> {
    crate::cpu::in_pool(|| run_in_pool(scene, opts, from))
}

fn run_in_pool(scene: &Scene, opts: &RunOptions, from: Option<Checkpoint>) -> Result<Outcome> {
    let until = opts.until.unwrap_or(scene.file.run.until);
    if !(until.is_finite() && until > 0.0) {
        return Err(scene.error("run.until", format!("{until} must be a positive number")));
    }
    let geo = seed::geometry(scene);
    let (initial, rings) = seed::seed(scene);
    let mass0 = scene.total_mass(&initial);
    let seeded = seeded_density_error(scene, &geo, &initial);
    let plan = Plan::new(scene, &rings, &initial, &geo);
    let (start, mut rows, mut dt) = match from {
        Some(ck) => (ck.state, ck.rows, ck.dt),
        None => (initial, Vec::new(), plan.dt),
    };
    // Refused before anything is written: no step would be taken.
    if rows.is_empty() && until <= start.time + 0.5 * dt {
        return Err(scene.error(
            "run.until",
            format!("{until} is shorter than half a time step (Δt = {dt:.4e}): nothing to run"),
        ));
    }
    let mut backend = make_backend(opts.backend, scene, geo, plan, rings.clone(), start.clone())?;
    backend.set_dt(dt);
    let plan = backend.plan().clone();
    let all_times = schedule(scene, until);
    let ctx = observers::RunContext {
        scene,
        geo,
        rings: &rings,
        until,
        observations: all_times.len(),
    };
    let gpu = backend.name() == "gpu";
    // The output files first: a directory that cannot take them is an
    // error before anything is printed or written.
    let mut watch = observers::observers(&ctx, opts, &rows, &start, gpu)?;
    if opts.verbose {
        announce(scene, backend.as_ref(), &plan, &start, seeded);
    }
    if rows.is_empty() {
        for w in &mut watch {
            w.start(&start)?;
        }
    }
    let times: Vec<f64> = all_times
        .into_iter()
        .filter(|&t| t > start.time + 0.5 * dt)
        .collect();
    let t0 = Instant::now();
    let start_step = start.step;
    let mut last = start;
    for &target in &times {
        let steps = ((target - last.time) / dt).round().max(0.0) as u64;
        backend.advance(steps)?;
        last = backend.state();
        let row = measure(&ctx, &last, dt, rows.last());
        // Stop before recording a bad observation: the files keep the good ones.
        crate::stability::check(scene, &plan, &rings, &row)?;
        rows.push(row);
        if scene.file.run.dt.is_none() {
            dt = Plan::new(scene, &rings, &last, &geo).dt;
            backend.set_dt(dt);
        }
        let o = observers::Observation {
            index: rows.len(),
            state: &last,
            rows: &rows,
            dt,
        };
        for w in &mut watch {
            w.observe(&o)?;
        }
    }
    let mut stage_seconds = backend.stage_seconds();
    let pictures = watch.iter().map(|w| w.picture_seconds()).sum();
    stage_seconds.push(("frames_and_vtk".into(), pictures));
    let parts = SummaryParts {
        backend: backend.name().into(),
        adapter: backend.adapter(),
        membrane_nodes: rings.iter().map(|r| r.len()).sum(),
        steps_timed: last.step - start_step,
        wall_seconds: t0.elapsed().as_secs_f64(),
        plan,
        stage_seconds,
        skin_redone: backend.redone(),
        mass0,
        seeded,
    };
    let summary = summarize(scene, &geo, &rings, &rows, &last, parts);
    for w in &mut watch {
        w.finish(&summary)?;
    }
    if opts.verbose {
        output::print_stage_table(&summary);
    }
    Ok(Outcome {
        summary,
        rows,
        state: last,
    })
}

/// The run's first lines: scene, backend, the Plan, the seeded density
/// error, any Δt limit the scene's own Δt exceeds, where a resumed run
/// starts.
fn announce(scene: &Scene, backend: &dyn Backend, plan: &Plan, start: &State, seeded: Seeded) {
    eprintln!(
        "rbc-sph: {} on {} [{}], {} particles",
        scene.file.name,
        backend.name(),
        backend.adapter(),
        start.len()
    );
    eprintln!("{plan}");
    if start.step == 0 {
        let mut line = format!(
            "initial state (t = 0): largest density error {:.2} %",
            100.0 * seeded.0
        );
        if let Some(d) = seeded.1 {
            line.push_str(&format!(" ({})", d.describe(2)));
        }
        eprintln!("{line}");
    }
    for l in plan.violated() {
        eprintln!(
            "warning: Δt = {:.4e} exceeds the {} limit {:.4e}",
            plan.dt, l.name, l.dt
        );
    }
    if start.step > 0 {
        eprintln!("resuming at step {}, t = {:.6}", start.step, start.time);
    }
}

/// One observation's row: the flow's figures, each cell's shape, the
/// leakage and the density error by region.
fn measure(ctx: &observers::RunContext, s: &State, dt: f64, prev: Option<&Row>) -> Row {
    let (scene, geo, rings) = (ctx.scene, &ctx.geo, ctx.rings);
    let flow = analysis::flow_metrics(scene, geo, s);
    let slots = s.slots();
    let polys: Vec<Vec<DVec2>> = rings
        .iter()
        .map(|r| analysis::ring_polygon(geo, r, &slots, s))
        .collect();
    let cells: Vec<_> = rings
        .iter()
        .zip(&polys)
        .map(|(r, p)| analysis::cell_shape(r, p))
        .collect();
    let leakage = if rings.is_empty() {
        0
    } else {
        analysis::leakage(geo, &polys, s)
    };
    let suspension = scene
        .file
        .suspension
        .as_ref()
        .map(|_| suspension::measure(ctx, &polys, &cells, s));
    let centroids: Vec<DVec2> = cells.iter().map(|c| c.centroid).collect();
    let sections = sections::measure(scene, geo, s, (&centroids, prev));
    Row {
        time: s.time,
        step: s.step,
        dt,
        flow,
        cells,
        leakage,
        density_regions: analysis::density_error_regions(scene, geo, s),
        crossing: analysis::membrane_crossing(geo, &polys),
        suspension,
        sections,
    }
}

/// The initial state's densities by summation (stage `density` on the CPU
/// twin, before any step): how far from `ρ0` the lattice seeded round the
/// contours starts (after `resolution.relax_steps`, if any), which no
/// observation sees (the first is at `run.observe_every`, after the scheme
/// has begun to relax it).
fn seeded_density_error(scene: &Scene, geo: &Geometry, initial: &State) -> Seeded {
    use crate::cpu::{density::density, grid};
    let prm = Params::new(scene);
    let g = grid::Grid::new(geo, 2.0 * prm.h);
    let mut s = initial.clone();
    let ranges = grid::sort_state(&g, &mut s);
    let nb = grid::Neighbors::build(&g, &ranges, &s.pos, prm.h);
    density(&nb, &s.pos, &s.kind, &prm, &mut s.rho);
    let all = analysis::flow_metrics(scene, geo, &s).max_density_error;
    (all, analysis::density_error_regions(scene, geo, &s))
}

/// What the summary takes besides the rows.
struct SummaryParts {
    backend: String,
    adapter: String,
    membrane_nodes: usize,
    steps_timed: u64,
    wall_seconds: f64,
    plan: Plan,
    stage_seconds: Vec<(String, f64)>,
    skin_redone: u64,
    mass0: f64,
    seeded: Seeded,
}

/// The seeded state's largest density error, and by region (scenes with cells).
type Seeded = (f64, Option<analysis::DensityErrorRegions>);

/// One tracker per cell fed with `rows`: what a summary's cell figures
/// derive from, so `rows[..=k]` give the figures of a run that ended at row `k`.
pub fn track_cells(geo: &Geometry, cells: usize, rows: &[Row]) -> Vec<CellTracker> {
    let mut trackers = vec![CellTracker::default(); cells];
    for row in rows {
        for (tr, c) in trackers.iter_mut().zip(&row.cells) {
            tr.observe(row.time, c, geo);
        }
    }
    trackers
}

/// The rate the cell figures are made dimensionless by: the shear rate `k`
/// in shear scenes, else 1.
pub fn shear_rate(scene: &Scene) -> f64 {
    match scene.file.flow {
        Flow::Shear { shear_rate, .. } => shear_rate,
        _ => 1.0,
    }
}

/// The summary: every figure derives from the rows (so a resumed run gives the same).
fn summarize(
    scene: &Scene,
    geo: &Geometry,
    rings: &[Ring],
    rows: &[Row],
    last: &State,
    p: SummaryParts,
) -> Summary {
    let trackers = track_cells(geo, rings.len(), rows);
    let mut max_leak = 0usize;
    let mut max_pdrift = vec![0f64; rings.len()];
    let mut max_adrift = vec![0f64; rings.len()];
    let mut profile_errors = Vec::new();
    let mut max_density_error: f64 = 0.0;
    let mut rms_density_error: f64 = 0.0;
    let mut by_region: Option<analysis::DensityErrorRegions> = None;
    let mut wall_crossings = 0;
    let tv = analysis::viscous_time(scene);
    let channel = matches!(
        scene.file.flow,
        Flow::Poiseuille { .. } | Flow::Couette { .. }
    );
    for row in rows {
        max_density_error = max_density_error.max(row.flow.max_density_error);
        rms_density_error = rms_density_error.max(row.flow.rms_density_error);
        if let Some(r) = row.density_regions {
            by_region = Some(by_region.map_or(r, |b| b.max(r)));
        }
        wall_crossings = wall_crossings.max(row.flow.wall_crossings);
        max_leak = max_leak.max(row.leakage);
        for (i, c) in row.cells.iter().enumerate() {
            max_pdrift[i] = max_pdrift[i].max(c.perimeter_change.abs());
            max_adrift[i] = max_adrift[i].max(c.area_change.abs());
        }
        if channel {
            for f in PROFILE_TIMES {
                if (row.time - f * tv).abs() < 0.5 * row.dt {
                    profile_errors.push((f, row.flow.linf_error.unwrap_or(f64::NAN)));
                }
            }
        }
    }
    let end = rows.last().expect("schedule always ends with `until`");
    let shear_rate = shear_rate(scene);
    let cells = trackers
        .iter()
        .enumerate()
        .map(|(i, tr)| {
            let c = &end.cells[i];
            CellSummary {
                aspect_ratio: c.aspect_ratio,
                taylor_deformation: c.taylor_deformation,
                inclination_deg: c.inclination_deg,
                perimeter_change: c.perimeter_change,
                area_change: c.area_change,
                motion: tr.motion().into(),
                tank_treading_f_over_k: tr.frequency() / shear_rate,
                tank_treading_omega_over_k: tr.tank_treading_rate() / shear_rate,
                marker_omega_over_k: tr.marker_tank_treading_rate() / shear_rate,
                tumbling_period_k: tr.tumbling_period().map(|t| t * shear_rate),
                tumbling_rate: tr.tumbling_rate(),
                half_turn_mean: tr.half_turn_mean(),
                previous_half_turn_mean: tr.previous_half_turn_mean(),
                rotation_over_k: tr.rotation_rate().abs() / shear_rate,
                marker_rotation_over_k: tr.marker_rotation_rate().abs() / shear_rate,
                leakage: end.leakage,
                max_leakage: max_leak,
                parachute_depth: c.parachute_depth,
                axial_thickness: c.axial_thickness,
                rim_curvature: c.rim_curvature,
                centroid: c.centroid,
                velocity: tr.velocity(),
                max_perimeter_drift: max_pdrift[i],
                max_area_drift: max_adrift[i],
                shape: {
                    let slots = last.slots();
                    analysis::ring_polygon(geo, &rings[i], &slots, last)
                        .iter()
                        .map(|p| *p - c.centroid)
                        .collect()
                },
            }
        })
        .collect();
    let metrics = Metrics {
        linf_error: end.flow.linf_error,
        profile_errors,
        decay_error: end.flow.decay_error,
        max_density_error,
        rms_density_error,
        max_density_error_by_region: by_region,
        seeded_density_error: p.seeded.0,
        seeded_density_error_by_region: p.seeded.1,
        max_speed_over_c: end.flow.max_speed / scene.sound_speed,
        wall_crossings,
        mass: [p.mass0, scene.total_mass(last)],
        cells,
        suspension: scene
            .file
            .suspension
            .as_ref()
            .map(|_| suspension::summarize(rows, &scene.file)),
        sections: sections::summarize(scene, rows),
        split: sections::split(scene, rows),
    };
    Summary {
        build: crate::BuildInfo::this(),
        scene: scene.file.name.clone(),
        source: scene.source.clone(),
        overrides: scene.overrides.clone(),
        backend: p.backend,
        adapter: p.adapter,
        particles: last.len(),
        membrane_nodes: p.membrane_nodes,
        steps: last.step,
        simulated_time: last.time,
        wall_seconds: p.wall_seconds,
        steps_timed: p.steps_timed,
        particle_steps_per_second: last.len() as f64 * p.steps_timed as f64
            / p.wall_seconds.max(1e-12),
        plan: p.plan,
        stage_seconds: p.stage_seconds,
        skin_redone: p.skin_redone,
        metrics,
        resolved: Resolved {
            h: scene.h,
            dx: scene.dx(),
            sound_speed: scene.sound_speed,
            mu_plasma: scene.mu_plasma,
            mu_cytoplasm: scene.mu_cytoplasm,
            body_force: scene.body_force,
            moduli: scene.moduli,
        },
    }
}
