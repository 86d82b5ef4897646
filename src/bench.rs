//! `rbc-sph bench`: particle-steps per second of each backend at several
//! sizes of the shear scene, and (`--plan`) what each paper scene's stages
//! cost.

use crate::backend::Backend;
use crate::cpu::CpuBackend;
use crate::error::Result;
use crate::gpu::{GpuBackend, GpuContext};
use crate::params::Params;
use crate::plan::Plan;
use crate::scene::{seed, Scene};
use serde::Serialize;
use std::time::Instant;

/// The shear scene, embedded (bench runs from any directory).
const SHEAR: &str = include_str!("../cases/shear.toml");

/// One measurement.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// `"cpu"` or `"gpu"`.
    pub backend: String,
    /// Adapter or CPU.
    pub adapter: String,
    /// Particles.
    pub particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Seconds for those steps (host wall time).
    pub seconds: f64,
    /// Device seconds for them, from timestamps round the batch (GPU
    /// adapters with timestamp queries).
    pub device_seconds: Option<f64>,
    /// The GPU adapter's driver and version.
    pub driver: Option<String>,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Microseconds per step.
    pub us_per_step: f64,
    /// `resolution.sort_every`: evaluations per sort of the neighbour grid.
    pub sort_every: u32,
    /// Calls of `advance` done again sorting before every evaluation (the
    /// grid's skin outrun), included in `seconds`.
    pub redone: u64,
    /// Dependent GPU operations (dispatches, clears, copies) a step over
    /// the timed steps, the sort that starts them included (GPU rows).
    pub gpu_operations_per_step: Option<f64>,
    /// The most neighbour candidates a particle had, and the depth of the
    /// GPU's lists (GPU rows).
    pub gpu_candidates: Option<(u32, u32)>,
    /// The `--set` overrides of the scene (`fluid.scheme=edac`, say).
    pub set: Vec<String>,
    /// The crate version and git commit of the build.
    pub build: crate::BuildInfo,
}

/// The shear scene at the paper's resolution (4a / 78, 96 nodes: 13,104
/// particles) scaled `s` times in each direction (one cell in the middle),
/// sorting every `sort_every` evaluations (`None`: each backend's default).
pub fn shear_scaled(s: u32, sort_every: Option<u32>) -> Result<Scene> {
    shear_scaled_with(s, sort_every, &[])
}

/// [`shear_scaled`] with the overrides `set` (`key=value`) after its own.
pub fn shear_scaled_with(s: u32, sort_every: Option<u32>, set: &[String]) -> Result<Scene> {
    let (l, h) = (8.0 * s as f64, 4.0 * s as f64);
    let mut ov = vec![
        crate::validate::SHEAR_PAPER_RESOLUTION[0].to_string(),
        crate::validate::SHEAR_PAPER_RESOLUTION[1].to_string(),
        format!("domain.length={l}"),
        format!("domain.height={h}"),
        format!("cell.0.center=[{}, {}]", l / 2.0, h / 2.0),
    ];
    ov.extend(sort_every.map(|k| format!("resolution.sort_every={k}")));
    ov.extend(set.iter().cloned());
    Scene::from_str(SHEAR, "cases/shear.toml", &ov)
}

/// Scale factors giving about 12k, 50k, 200k and 1M particles.
pub const SCALES: [u32; 4] = [1, 2, 4, 9];

/// How many steps a bench times.
#[derive(Debug, Clone, Copy)]
pub enum Steps {
    /// Exactly these (`bench --steps N`).
    Exactly(u64),
    /// At least these, rounded up to whole intervals between sorts, so that
    /// the timed steps carry the sorts a run's steps do, no more.
    WholeSorts(u64),
}

/// Time steps of a scene on a backend (after one warm-up interval between
/// sorts); each call of `advance` starts from a sort.
pub fn time_backend(scene: &Scene, gpu: bool, steps: Steps) -> Result<BenchRow> {
    crate::cpu::in_pool(|| time_backend_in_pool(scene, gpu, steps))
}

fn time_backend_in_pool(scene: &Scene, gpu: bool, steps: Steps) -> Result<BenchRow> {
    let geo = seed::geometry(scene);
    let (st, rings) = seed::seed(scene);
    let plan = Plan::new(scene, &rings, &st, &geo);
    let plan = if gpu { plan.for_gpu(scene) } else { plan };
    let sort_every = plan.sort_every;
    let steps = match steps {
        Steps::Exactly(n) => n,
        Steps::WholeSorts(n) => {
            let per_sort = u64::from(crate::plan::steps_per_sort(sort_every));
            n.div_ceil(per_sort) * per_sort
        }
    };
    let n = st.len();
    let mut driver = None;
    let mut b: Box<dyn Backend> = if gpu {
        let mut g = GpuBackend::new(
            GpuContext::new()?,
            geo,
            Params::new(scene),
            plan,
            &rings,
            &st,
        )?;
        // Throughput of plain steps: no timed step among them.
        g.disable_profiling();
        g.enable_device_clock();
        driver = Some(g.driver().to_string());
        Box::new(g)
    } else {
        Box::new(CpuBackend::new(geo, Params::new(scene), plan, rings, st))
    };
    // The seeded start pushes fluid about faster than the flow will (its
    // density error relaxing): one interval between sorts first, so that
    // the timed steps are the flow's, not a start done again.
    b.advance(u64::from(crate::plan::steps_per_sort(sort_every)))?;
    let redone0 = b.redone();
    let (device0, ops0) = (b.device_seconds(), b.dependent_operations());
    let t0 = Instant::now();
    b.advance(steps)?;
    let secs = t0.elapsed().as_secs_f64();
    let device_seconds = b.device_seconds().zip(device0).map(|(a, z)| a - z);
    let gpu_operations_per_step = b
        .dependent_operations()
        .zip(ops0)
        .map(|(a, z)| (a - z) as f64 / steps as f64);
    Ok(BenchRow {
        backend: b.name().into(),
        adapter: b.adapter(),
        particles: n,
        steps,
        seconds: secs,
        device_seconds,
        driver,
        particle_steps_per_second: n as f64 * steps as f64 / secs,
        us_per_step: 1e6 * secs / steps as f64,
        sort_every,
        redone: b.redone() - redone0,
        gpu_operations_per_step,
        gpu_candidates: b.candidate_room(),
        set: Vec::new(),
        build: crate::BuildInfo::this(),
    })
}

/// Steps to time at `n` particles: about 4e6 particle-steps, 3 to 200 steps
/// (before [`Steps::WholeSorts`] rounds them up).
pub fn steps_for(n: usize) -> u64 {
    (4e6 / n as f64).clamp(3.0, 200.0) as u64
}

/// The throughput table: each scale at each `resolution.sort_every` (none
/// given: each backend's default), the scene with the overrides `set`.
/// `steps`: steps timed at each size (`None`: [`steps_for`] the size, in
/// whole intervals between sorts).
pub fn throughput(
    scales: &[u32],
    sort_every: &[u32],
    (cpu, gpu): (bool, bool),
    set: &[String],
    steps: Option<u64>,
) -> Result<Vec<BenchRow>> {
    let mut rows = Vec::new();
    for &s in scales {
        let ks: Vec<Option<u32>> = if sort_every.is_empty() {
            vec![None]
        } else {
            sort_every.iter().map(|&k| Some(k)).collect()
        };
        for k in ks {
            let scene = shear_scaled_with(s, k, set)?;
            let n = seed::seed(&scene).0.len();
            let steps = steps.map_or(Steps::WholeSorts(steps_for(n)), Steps::Exactly);
            for on_gpu in [false, true] {
                if (on_gpu && !gpu) || (!on_gpu && !cpu) {
                    continue;
                }
                let mut row = time_backend(&scene, on_gpu, steps)?;
                row.set = set.to_vec();
                print_row(&row);
                rows.push(row);
            }
        }
    }
    Ok(rows)
}

fn print_row(r: &BenchRow) {
    let sorting = if r.sort_every > 1 {
        format!(
            "  (sorted every {} evaluations, {} redone)",
            r.sort_every, r.redone
        )
    } else {
        String::new()
    };
    let set = if r.set.is_empty() {
        String::new()
    } else {
        format!("  [{}]", r.set.join(" "))
    };
    let device = r
        .device_seconds
        .map(|d| format!(" (device {:.0} µs/step)", 1e6 * d / r.steps as f64))
        .unwrap_or_default();
    let ops = r
        .gpu_operations_per_step
        .map(|o| format!("  {o:.1} dependent GPU operations/step"))
        .unwrap_or_default();
    let cand = r
        .gpu_candidates
        .map(|(most, depth)| format!(", at most {most} neighbour candidates of {depth}"))
        .unwrap_or_default();
    println!(
        "{:>4} {:>9} particles {:>5} steps {:>9.0} µs/step{device} {:>10.3e} particle-steps/s  {}{sorting}{ops}{cand}{set}",
        r.backend, r.particles, r.steps, r.us_per_step, r.particle_steps_per_second, r.adapter
    );
}

/// One paper scene's Plan and where its time goes.
#[derive(Debug, Clone, Serialize)]
pub struct PlanCost {
    /// Scene.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Stages in the Plan.
    pub stages: Vec<String>,
    /// Dependent GPU operations a step (dispatches, buffer clears, buffer
    /// copies), counted as encoded over 64 steps (or two sorts' worth).
    pub gpu_operations_per_step: Option<[f64; 3]>,
    /// CPU particle-steps per second.
    pub cpu_particle_steps_per_second: f64,
    /// Share of CPU time per stage.
    pub cpu_stage_share: Vec<(String, f64)>,
    /// The GPU adapter, if one was found.
    pub gpu_adapter: Option<String>,
    /// Share of GPU device time per stage (timestamp queries), if the adapter has them.
    pub gpu_stage_share: Vec<(String, f64)>,
}

/// The cost of each effect, per paper scene (CPU timing per stage).
/// Each scene sorts every `sort_every` evaluations (`None`: each backend's default).
pub fn plan_costs(
    scenes: &[(&str, &str)],
    steps: u64,
    sort_every: Option<u32>,
) -> Result<Vec<PlanCost>> {
    let mut out = Vec::new();
    let set: Vec<String> = sort_every
        .map(|k| format!("resolution.sort_every={k}"))
        .into_iter()
        .collect();
    for (name, text) in scenes {
        let scene = Scene::from_str(text, name, &set)?;
        let geo = seed::geometry(&scene);
        let (st, rings) = seed::seed(&scene);
        let plan = Plan::new(&scene, &rings, &st, &geo);
        let n = st.len();
        let (mut ops, mut gpu_adapter, mut gpu_stage_share) = (None, None, Vec::new());
        if let Ok(ctx) = GpuContext::new() {
            let gplan = plan.clone().for_gpu(&scene);
            let mut gpu = GpuBackend::new(ctx, geo, Params::new(&scene), gplan, &rings, &st)?;
            // Over one submission's worth of steps (or two sorts' worth,
            // if more): what a run's steps cost, the first sort of each
            // `advance` spread over them, once the start is behind.
            let steps_per_sort = u64::from(crate::plan::steps_per_sort(gpu.plan().sort_every));
            let window = (2 * steps_per_sort).max(64);
            // After a first window, which a seeded start that outruns the
            // skin has done again sorting before every evaluation.
            gpu.advance(window)?;
            ops = Some(gpu.operations_per_step(window)?);
            gpu_adapter = Some(gpu.adapter());
            // One timed step per `advance`: sample a few.
            for _ in 0..5 {
                gpu.advance(1)?;
            }
            if let Some(p) = gpu.stage_profile() {
                let total: f64 = p.iter().map(|e| e.1).sum();
                gpu_stage_share = p
                    .into_iter()
                    .map(|(s, t)| (s.to_string(), t / total.max(1e-30)))
                    .collect();
            }
        }
        let stages = plan.stages.iter().map(|s| s.name().to_string()).collect();
        let mut cpu = CpuBackend::new(geo, Params::new(&scene), plan, rings, st);
        let secs = crate::cpu::in_pool(|| {
            let t0 = Instant::now();
            cpu.advance(steps).map(|_| t0.elapsed().as_secs_f64())
        })?;
        let per = cpu.stage_seconds();
        let total: f64 = per.iter().map(|p| p.1).sum();
        out.push(PlanCost {
            scene: scene.file.name.clone(),
            particles: n,
            stages,
            gpu_operations_per_step: ops,
            cpu_particle_steps_per_second: n as f64 * steps as f64 / secs,
            cpu_stage_share: per
                .into_iter()
                .map(|(s, t)| (s, t / total.max(1e-12)))
                .collect(),
            gpu_adapter,
            gpu_stage_share,
        });
        let p = out.last().unwrap_or_else(|| unreachable!());
        let gpu_ops = p
            .gpu_operations_per_step
            .map_or(String::new(), |[d, c, k]| {
                format!(
                    ", {:.1} dependent GPU operations/step ({d:.2} dispatches, {c:.2} clears, {k:.2} copies)",
                    d + c + k
                )
            });
        println!(
            "{}: {} particles{gpu_ops}, CPU {:.3e} particle-steps/s",
            p.scene, p.particles, p.cpu_particle_steps_per_second
        );
        for (s, f) in &p.cpu_stage_share {
            println!("    cpu {s:<14} {:>5.1} %", 100.0 * f);
        }
        if let Some(a) = &p.gpu_adapter {
            println!("    GPU device-time shares (timestamp queries) on {a}:");
            for (s, f) in &p.gpu_stage_share {
                println!("    gpu {s:<14} {:>5.1} %", 100.0 * f);
            }
        }
    }
    Ok(out)
}

/// The paper scenes `bench --plan` reports, embedded.
pub const PLAN_SCENES: [(&str, &str); 5] = [
    ("cases/shear.toml", include_str!("../cases/shear.toml")),
    ("cases/channel.toml", include_str!("../cases/channel.toml")),
    (
        "cases/contraction.toml",
        include_str!("../cases/contraction.toml"),
    ),
    (
        "cases/poiseuille.toml",
        include_str!("../cases/poiseuille.toml"),
    ),
    (
        "cases/taylor-green.toml",
        include_str!("../cases/taylor-green.toml"),
    ),
];

/// What one dependent, empty GPU dispatch costs on the adapter: the floor
/// under each of a step's dispatches (`rbc-sph bench --dispatch-gap`).
#[derive(Debug, Clone, Serialize)]
pub struct DispatchGap {
    /// The GPU adapter.
    pub adapter: String,
    /// Its driver and version.
    pub driver: String,
    /// Dispatches in the chain.
    pub dispatches: u32,
    /// Host microseconds per dispatch (submission to completion).
    pub host_us_each: f64,
    /// Device microseconds per dispatch, where the adapter has timestamps.
    pub device_us_each: Option<f64>,
    /// The crate version and git commit of the build.
    pub build: crate::BuildInfo,
}

/// Time a chain of `count` dependent, empty dispatches; an error if the
/// counter they add to does not end at `count`.
pub fn dispatch_gap(count: u32) -> Result<DispatchGap> {
    let ctx = GpuContext::new()?;
    let (host, device, value) = crate::gpu::clock::dispatch_gap(&ctx, count);
    if value != count {
        return Err(crate::error::Error::Backend(format!(
            "{count} dependent dispatches left the counter at {value}"
        )));
    }
    let each = |s: f64| 1e6 * s / count as f64;
    let gap = DispatchGap {
        adapter: ctx.adapter.clone(),
        driver: ctx.driver.clone(),
        dispatches: count,
        host_us_each: each(host),
        device_us_each: device.map(each),
        build: crate::BuildInfo::this(),
    };
    let device = gap
        .device_us_each
        .map(|d| format!(", device {d:.2} µs"))
        .unwrap_or_default();
    println!(
        "{count} dependent empty dispatches: host {:.2} µs each{device}  {}",
        gap.host_us_each, gap.adapter
    );
    Ok(gap)
}
