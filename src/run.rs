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
use crate::state::{Geometry, Ring, State};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Which backend to run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// The fastest available for this scene (see README).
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
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { until: None, backend: BackendChoice::Cpu, out: None, force: false, verbose: false }
    }
}

/// One row of `metrics.csv`.
#[derive(Debug, Clone, Serialize)]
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
}

/// Per-cell results in `summary.json` (`metrics.cells[i]`).
#[derive(Debug, Clone, Serialize)]
pub struct CellSummary {
    /// `L/B`.
    pub aspect_ratio: f64,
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
    /// Marker frequency over the shear rate (shear scenes), else frequency.
    pub tank_treading_f_over_k: f64,
    /// Inclination rate (rad per time) over the later half of the run.
    pub tumbling_rate: f64,
    /// Wrong-side fluid particles at the end.
    pub leakage: usize,
    /// Largest leakage seen.
    pub max_leakage: usize,
    /// Parachute depth, `a`.
    pub parachute_depth: f64,
    /// Centroid at the end.
    pub centroid: [f64; 2],
    /// Centroid velocity over the later half.
    pub velocity: [f64; 2],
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
    /// Largest speed at the end over the sound speed.
    pub max_speed_over_c: f64,
    /// Moving particles outside the fluid region at any observation.
    pub wall_crossings: usize,
    /// Total mass at the start and at the end (must be equal).
    pub mass: [f64; 2],
    /// Cells.
    pub cells: Vec<CellSummary>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// Scene file.
    pub source: String,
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
    /// Simulated time.
    pub simulated_time: f64,
    /// Wall seconds of the stepping loop (observers included).
    pub wall_seconds: f64,
    /// `particles × steps / wall_seconds`.
    pub particle_steps_per_second: f64,
    /// The Plan.
    pub plan: Plan,
    /// Seconds per stage.
    pub stage_seconds: Vec<(String, f64)>,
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
pub fn make_backend(choice: BackendChoice, scene: &Scene, geo: Geometry, plan: Plan, rings: Vec<Ring>, state: State) -> Result<Box<dyn Backend>> {
    let cpu = |geo, plan, rings, state| -> Result<Box<dyn Backend>> {
        Ok(Box::new(CpuBackend::new(geo, Params::new(scene), plan, rings, state)))
    };
    match choice {
        BackendChoice::Cpu => cpu(geo, plan, rings, state),
        BackendChoice::Gpu => {
            let ctx = GpuContext::new()?;
            Ok(Box::new(GpuBackend::new(ctx, geo, Params::new(scene), plan, &rings, &state)?))
        }
        BackendChoice::Auto => match GpuContext::new() {
            // A hardware GPU is always faster; on the software adapter the CPU
            // path measured faster at every size here (README, "auto").
            Ok(ctx) if !ctx.software => Ok(Box::new(GpuBackend::new(ctx, geo, Params::new(scene), plan, &rings, &state)?)),
            _ => cpu(geo, plan, rings, state),
        },
    }
}

/// Observation times: every `observe_every`, plus the start-up sample times of
/// the channel validation flows, plus the end.
fn schedule(scene: &Scene, until: f64) -> Vec<f64> {
    let every = scene.observe_every();
    let mut t: Vec<f64> = (1..).map(|k| k as f64 * every).take_while(|&x| x < until * (1.0 - 1e-9)).collect();
    if matches!(scene.file.flow, Flow::Poiseuille { .. } | Flow::Couette { .. }) {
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

/// Run a scene.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Outcome> {
    let until = opts.until.unwrap_or(scene.file.run.until);
    if !(until.is_finite() && until > 0.0) {
        return Err(scene.error("run.until", format!("{until} must be a positive number")));
    }
    let geo = seed::geometry(scene);
    let (state, rings) = seed::seed(scene);
    let plan = Plan::new(scene, &rings, &state, &geo);
    let membrane_nodes: usize = rings.iter().map(|r| r.len()).sum();
    let mut backend = make_backend(opts.backend, scene, geo, plan.clone(), rings.clone(), state.clone())?;
    let mut writer = match &opts.out {
        Some(dir) => Some(output::RunWriter::create(dir, opts.force)?),
        None => None,
    };
    if opts.verbose {
        eprintln!("rbc-sph: {} on {} [{}], {} particles", scene.file.name, backend.name(), backend.adapter(), state.len());
        eprintln!("{plan}");
        for l in plan.violated() {
            eprintln!("warning: Δt = {:.4e} exceeds the {} limit {:.4e}", plan.dt, l.name, l.dt);
        }
    }
    let mass0 = state.len() as f64 * scene.mass;
    let times = schedule(scene, until);
    let mut rows: Vec<Row> = Vec::new();
    let mut trackers = vec![CellTracker::default(); rings.len()];
    let mut dt = plan.dt;
    let mut profile_errors = Vec::new();
    let mut max_density_error: f64 = 0.0;
    let mut wall_crossings = 0;
    let mut max_leak = vec![0usize; rings.len()];
    let mut max_pdrift = vec![0f64; rings.len()];
    let mut max_adrift = vec![0f64; rings.len()];
    let progress = output::Progress::new(opts.verbose, until);
    let t0 = Instant::now();
    let mut last = state;
    let observe = |s: &State, dt: f64| -> Row {
        let flow = analysis::flow_metrics(scene, &geo, s);
        let slots = s.slots();
        let polys: Vec<Vec<[f64; 2]>> = rings.iter().map(|r| analysis::ring_polygon(&geo, r, &slots, s)).collect();
        let cells = rings.iter().zip(&polys).map(|(r, p)| analysis::cell_shape(r, p)).collect();
        let leakage = if rings.is_empty() { 0 } else { analysis::leakage(&geo, &polys, s) };
        Row { time: s.time, step: s.step, dt, flow, cells, leakage }
    };
    for &target in &times {
        let steps = ((target - last.time) / dt).round().max(0.0) as u64;
        backend.advance(steps)?;
        last = backend.state();
        let row = observe(&last, dt);
        if let Some(w) = writer.as_mut() {
            w.row(&row)?;
        }
        if let Err(e) = crate::stability::check(scene, &plan, &row, &last) {
            if let Some(w) = writer.as_mut() {
                w.flush()?;
            }
            return Err(e);
        }
        max_density_error = max_density_error.max(row.flow.max_density_error);
        wall_crossings = wall_crossings.max(row.flow.wall_crossings);
        for (i, c) in row.cells.iter().enumerate() {
            trackers[i].observe(row.time, c, &geo);
            max_pdrift[i] = max_pdrift[i].max(c.perimeter_change.abs());
            max_adrift[i] = max_adrift[i].max(c.area_change.abs());
        }
        if !rings.is_empty() {
            for m in max_leak.iter_mut() {
                *m = (*m).max(row.leakage);
            }
        }
        if matches!(scene.file.flow, Flow::Poiseuille { .. } | Flow::Couette { .. }) {
            let tv = analysis::viscous_time(scene);
            for f in PROFILE_TIMES {
                if (row.time - f * tv).abs() < 0.5 * dt {
                    profile_errors.push((f, row.flow.linf_error.unwrap_or(f64::NAN)));
                }
            }
        }
        progress.update(row.time);
        rows.push(row);
        if scene.file.run.dt.is_none() {
            let p = Plan::new(scene, &rings, &last, &geo);
            dt = p.dt;
            backend.set_dt(dt);
        }
    }
    progress.finish();
    let wall_seconds = t0.elapsed().as_secs_f64();
    let end = rows.last().expect("schedule always ends with `until`");
    let shear_rate = match scene.file.flow {
        Flow::Shear { shear_rate } => shear_rate,
        _ => 1.0,
    };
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
                tumbling_rate: tr.tumbling_rate(),
                leakage: end.leakage,
                max_leakage: max_leak[i],
                parachute_depth: c.parachute_depth,
                centroid: c.centroid,
                velocity: tr.velocity(),
                max_perimeter_drift: max_pdrift[i],
                max_area_drift: max_adrift[i],
            }
        })
        .collect();
    let metrics = Metrics {
        linf_error: end.flow.linf_error,
        profile_errors,
        decay_error: end.flow.decay_error,
        max_density_error,
        max_speed_over_c: end.flow.max_speed / scene.sound_speed,
        wall_crossings,
        mass: [mass0, last.len() as f64 * scene.mass],
        cells,
    };
    let summary = Summary {
        scene: scene.file.name.clone(),
        source: scene.source.clone(),
        backend: backend.name().into(),
        adapter: backend.adapter(),
        particles: last.len(),
        membrane_nodes,
        steps: last.step,
        simulated_time: last.time,
        wall_seconds,
        particle_steps_per_second: last.len() as f64 * last.step as f64 / wall_seconds.max(1e-12),
        plan,
        stage_seconds: backend.stage_seconds(),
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
    };
    if let Some(w) = writer.as_mut() {
        w.summary(&summary)?;
    }
    if opts.verbose {
        output::print_stage_table(&summary);
    }
    Ok(Outcome { summary, rows, state: last })
}
