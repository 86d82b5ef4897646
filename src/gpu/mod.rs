//! The GPU path: the WGSL stages of `shaders/` run through wgpu on a
//! radix-sorted uniform grid. [`GpuBackend::encode_step`] reads like the
//! algorithm; only the stages in the scene's Plan get a pipeline.

pub mod clock;
pub mod compose;
pub mod layout;
pub mod reflect;
pub mod render;

use crate::backend::Backend;
use crate::cpu::grid::Grid;
use crate::error::{Error, Result};
use crate::params::Params;
use crate::plan::{Plan, Stage};
use crate::skin::Spread;
use crate::state::{dvec2, DVec2};
use crate::state::{Geometry, Ring, State};
use layout::{GpuParams, MemNode, SortParams};
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::time::Instant;
use wgpu::util::DeviceExt;

const WG: u32 = 64;
/// Keys per radix-sort block (`BLOCK` in radix_sort.wgsl, `SORT_BLOCK` in shaders/lib/params.wgsl).
pub const SORT_BLOCK: u32 = 1024;
/// Digit counts per tile of the sort's scan (`TILE` in radix_sort.wgsl):
/// above one tile the scan takes one workgroup a tile.
pub const SORT_TILE: u32 = 2048;

/// The radix sort's entry points, in the order of `sort_pipelines`, and
/// their indices there.
const SCAN: usize = 0;
const SCATTER: usize = 1;
const REDUCE: usize = 2;
const SCAN_TILES: usize = 3;
const SORT_ENTRIES: [&str; 4] = [
    "sort_scan",
    "sort_scatter",
    "sort_reduce",
    "sort_scan_tiles",
];

/// Tiles of the sort's scan for `num_blocks` blocks of keys.
pub fn sort_tiles(num_blocks: u32) -> u32 {
    (16 * num_blocks).div_ceil(SORT_TILE).max(1)
}
/// Steps encoded into one command submission.
const STEPS_PER_SUBMIT: u64 = 64;
/// Timestamped passes one profiled step may hold: one a dispatch of the
/// parts apart (40 in the EDAC scheme with walls and a cell: 5 a sort,
/// 15 an evaluation).
const MAX_TIMED_PASSES: u32 = 64;

/// A device and queue on the best adapter there is.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter name and backend, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)`.
    pub adapter: String,
    /// The driver and its version, as the adapter reports them.
    pub driver: String,
    /// Whether the adapter is a software rasteriser.
    pub software: bool,
    /// Whether the device was opened with timestamp queries.
    pub timestamps: bool,
    /// Storage buffers a pipeline may bind on this device.
    pub max_storage: u32,
    /// The device's largest storage buffer binding, in bytes.
    pub max_binding: u64,
    /// Whether the device was opened with subgroup operations, which the
    /// radix sort's scans then take.
    pub subgroups: bool,
}

impl GpuContext {
    /// Take the best hardware adapter, else the software one (Vulkan
    /// preferred), opened with at most `RBC_SPH_GPU_STORAGE_BUFFERS` storage
    /// buffers per stage where that is set (as `WGPU_BACKEND` picks the
    /// backend): `=8` runs as a WebGPU-class device would. Subgroup
    /// operations are taken where the adapter has them, unless
    /// `RBC_SPH_GPU_SUBGROUPS=0`.
    pub fn new() -> Result<GpuContext> {
        const SG: &str = "RBC_SPH_GPU_SUBGROUPS";
        let subgroups = match std::env::var(SG).as_deref().map(str::trim) {
            Err(_) | Ok("1") => true,
            Ok("0") => false,
            Ok(v) => {
                return Err(Error::Backend(format!(
                    "{SG}={v}: expected 0 (no subgroup operations) or 1"
                )))
            }
        };
        const VAR: &str = "RBC_SPH_GPU_STORAGE_BUFFERS";
        let limit = match std::env::var(VAR) {
            Ok(v) => match v.trim().parse::<u32>() {
                Ok(n) if n > 0 => Some(n),
                _ => {
                    return Err(Error::Backend(format!(
                        "{VAR}={v}: expected a whole number of storage buffers above 0"
                    )))
                }
            },
            Err(_) => None,
        };
        GpuContext::with_options(limit, subgroups)
    }

    /// As [`GpuContext::new`], with the device opened for at most `limit`
    /// storage buffers per stage where given (what a WebGPU-class device
    /// offers: `wgpu::Limits::default()` has 8): the split stages then run
    /// as their parts, and a stage above the limit is an error when the
    /// backend is made.
    pub fn with_storage_limit(limit: Option<u32>) -> Result<GpuContext> {
        GpuContext::with_options(limit, true)
    }

    /// As [`GpuContext::with_storage_limit`]; `subgroups`: take subgroup
    /// operations where the adapter has them (subgroups of 4 to 128 lanes),
    /// else the portable scans everywhere.
    pub fn with_options(limit: Option<u32>, subgroups: bool) -> Result<GpuContext> {
        // Mesa's Vulkan drivers probe for a Wayland display and complain on
        // stderr when XDG_RUNTIME_DIR is unset (headless machines, CI).
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
        }
        // Every backend wgpu has (Vulkan, Metal, DX12, GL): each stage binds
        // only the buffers its shader uses, at most `need` storage buffers.
        let (need, most) = layout::storage_needs()?;
        let (need, most) = match limit {
            Some(l) => (need.min(l), most.min(l)),
            None => (need, most),
        };
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let score = |a: &wgpu::Adapter| {
            let i = a.get_info();
            let t = match i.device_type {
                wgpu::DeviceType::DiscreteGpu => 40,
                wgpu::DeviceType::IntegratedGpu => 30,
                wgpu::DeviceType::VirtualGpu => 20,
                wgpu::DeviceType::Cpu => 10,
                wgpu::DeviceType::Other => 0,
            };
            let b = match i.backend {
                wgpu::Backend::Vulkan => 2,
                wgpu::Backend::Gl => 0,
                _ => 1,
            };
            let l = a.limits();
            let ok = l.max_storage_buffers_per_shader_stage >= need
                && l.max_buffers_and_acceleration_structures_per_shader_stage > need;
            if ok {
                t + b
            } else {
                -1
            }
        };
        let adapter = adapters
            .into_iter()
            .filter(|a| score(a) >= 0)
            .max_by_key(score)
            .ok_or_else(|| {
                Error::Backend(format!(
                    "no GPU adapter with {need} storage buffers per stage was found (install mesa-vulkan-drivers or Mesa's GL driver for a software adapter, or use --backend cpu)"
                ))
            })?;
        let info = adapter.get_info();
        let lim = adapter.limits();
        // As many as the fused dispatches could use, where the adapter has
        // them; a fused dispatch above the device's limit runs as its parts.
        let storage = most.min(lim.max_storage_buffers_per_shader_stage);
        let limits = wgpu::Limits {
            max_storage_buffers_per_shader_stage: storage,
            // The storage buffers and the uniform.
            max_buffers_and_acceleration_structures_per_shader_stage: (storage + 1)
                .min(lim.max_buffers_and_acceleration_structures_per_shader_stage),
            ..lim
        };
        // Timestamp queries time each stage's pass on the device (cost per effect).
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut features = wgpu::Features::empty();
        if timestamps {
            features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        let subgroups = subgroups
            && adapter.features().contains(wgpu::Features::SUBGROUP)
            && info.subgroup_min_size >= 4
            && info.subgroup_max_size <= 128;
        if subgroups {
            features |= wgpu::Features::SUBGROUP;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("rbc.device"),
            required_features: features,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| Error::Backend(format!("could not open the device on {}: {e}", info.name)))?;
        Ok(GpuContext {
            device,
            queue,
            max_storage: storage,
            max_binding: lim.max_storage_buffer_binding_size,
            adapter: format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
            software: info.device_type == wgpu::DeviceType::Cpu,
            timestamps,
            subgroups,
        })
    }
}

/// The particle arrays on the device, in the order of `shaders/lib/buffers.wgsl`'s bindings.
struct Buffers {
    params: wgpu::Buffer,
    /// Bindings 1.., in order: [`layout::STORAGE`].
    storage: Vec<wgpu::Buffer>,
    keys_tmp: wgpu::Buffer,
    order_tmp: wgpu::Buffer,
    /// The odd radix passes' digit counts; the even passes' are
    /// `storage[B_COUNTS]`, which the cell keys fill for the first pass.
    hist_odd: wgpu::Buffer,
    /// Each tile's total of the sort's scan, above one tile.
    tile_sums: wgpu::Buffer,
    /// Copies of the [`CARRIED`] arrays, for an `advance` done again
    /// (only when sorting less than every evaluation).
    saved: Vec<wgpu::Buffer>,
}

/// The arrays one step hands the next: what an `advance` done again starts from.
const CARRIED: [usize; 7] = [B_POS, B_VEL, B_RHO, B_PRS, B_KIND, B_PID, B_HOME];

// Indices into `Buffers::storage` (binding - 1), by the shader's names.
const B_POS: usize = layout::storage_index("pos");
const B_VEL: usize = layout::storage_index("vel");
const B_RHO: usize = layout::storage_index("rho");
const B_PRS: usize = layout::storage_index("prs");
const B_KIND: usize = layout::storage_index("kind");
const B_PID: usize = layout::storage_index("pid");
const B_GHOST: usize = layout::storage_index("ghost");
const B_KEYS: usize = layout::storage_index("keys");
const B_ORDER: usize = layout::storage_index("order");
const B_ACC: usize = layout::storage_index("acc");
const B_HOME: usize = layout::storage_index("home");
const B_HOME_SORTED: usize = layout::storage_index("home_s");
/// The first radix pass's digit counts (and every even pass's), which
/// `sort_keys` fills as it writes the keys.
const B_COUNTS: usize = layout::storage_index("first_counts");
/// The skin guard (`resolution.sort_every > 1`).
const B_SKIN_GUARD: usize = layout::storage_index("skin_guard");
/// The EDAC scheme's `ṗ` and neighbourhood mean pressure (stage `edac`).
const B_EDAC_P: usize = layout::storage_index("edac_p");
/// The largest count of neighbour candidates (stage `cell_ranges`'s `candidates`).
const B_CAND_MAX: usize = layout::storage_index("cand_max");

/// The stage groups of a step: after each sort, and the two evaluations.
/// The evaluations end with the next sort's cell keys (`…Keys`) when a sort
/// follows them, else without (`resolution.sort_every > 1`).
#[derive(Clone, Copy)]
enum Group {
    Ranges = 0,
    PredictorKeys = 1,
    CorrectorKeys = 2,
    Predictor = 3,
    Corrector = 4,
    Candidates = 5,
}

/// Each [`Group`]'s dispatches as `(stage, items)`: `apart`, one per stage
/// (or part of a split stage) that runs; `fused`, the same with each
/// composite's parts merged where it was built.
#[derive(Default)]
struct Schedule {
    apart: [Vec<(&'static str, u32)>; 6],
    fused: [Vec<(&'static str, u32)>; 6],
}

/// The Plan's stages of each evaluation, by shader name (with the
/// dispatches a scheme puts before one, `layout::dispatches_of`): up to and
/// with `predict`, and after it (the sorts and cell ranges are encoded apart).
fn evaluations(plan: &Plan) -> [Vec<&'static str>; 2] {
    let k = plan
        .stages
        .iter()
        .position(|s| *s == Stage::Predict)
        .map_or(plan.stages.len(), |k| k + 1);
    let transports = plan.transport;
    let names = |st: &[Stage]| -> Vec<&'static str> {
        st.iter()
            .filter(|s| !matches!(s, Stage::Sort | Stage::CellRanges))
            .flat_map(|s| layout::dispatches_of(s.name(), transports))
            .collect()
    };
    [names(&plan.stages[..k]), names(&plan.stages[k..])]
}

/// The arrays `gather` reorders, each with its gather target. The stages see
/// them through one of two bind groups, the second with each pair swapped, and
/// each sort switches to the other, so the sorted arrays are never copied back.
const GATHERED: [(usize, usize); 9] = [
    (B_POS, layout::storage_index("pos_s")),
    (B_VEL, layout::storage_index("vel_s")),
    (B_RHO, layout::storage_index("rho_s")),
    (B_PRS, layout::storage_index("prs_s")),
    (B_KIND, layout::storage_index("kind_s")),
    (B_PID, layout::storage_index("pid_s")),
    (
        layout::storage_index("pos_t"),
        layout::storage_index("pos_t_s"),
    ),
    (
        layout::storage_index("vel_t"),
        layout::storage_index("vel_t_s"),
    ),
    (B_HOME, B_HOME_SORTED),
];

/// The buffer bound at binding `k + 1` when the gathered pairs are swapped.
fn swapped(k: usize) -> usize {
    GATHERED
        .iter()
        .find_map(|&(a, b)| (k == a).then_some(b).or((k == b).then_some(a)))
        .unwrap_or(k)
}

/// Timestamp queries around each stage's pass. One step per observer
/// interval is encoded with a pass per stage and timed; the others run as
/// usual, so the profile costs one readback per interval and changes no result
/// (splitting a pass only adds barriers the dispatches already imply).
struct Timer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    /// Nanoseconds per tick.
    period_ns: f64,
    /// Stage of each timed pass of the step being encoded.
    labels: RefCell<Vec<&'static str>>,
    /// Device nanoseconds per stage over the sampled steps, in first-seen order.
    ns: Vec<(&'static str, f64)>,
    /// Steps sampled.
    sampled: u64,
}

/// Accelerations, ghost velocities, densities and pressures, in slot order.
pub type Fields = (Vec<[f32; 2]>, Vec<[f32; 2]>, Vec<f32>, Vec<f32>);

/// The GPU backend.
pub struct GpuBackend {
    ctx: GpuContext,
    plan: Plan,
    prm: GpuParams,
    n: u32,
    bufs: Buffers,
    /// Each stage pipeline's bind groups: as laid out, and with the gathered
    /// pairs swapped.
    stage_bgs: HashMap<&'static str, [wgpu::BindGroup; 2]>,
    /// Which of `stage_bgs` holds the current particle arrays (the last
    /// sort's output).
    swapped: Cell<bool>,
    pipelines: HashMap<&'static str, wgpu::ComputePipeline>,
    /// `sort_scan`, `sort_scatter`, `sort_reduce`, `sort_scan_tiles`.
    sort_pipelines: [wgpu::ComputePipeline; 4],
    sort_bgs: Vec<wgpu::BindGroup>,
    time: f64,
    step: u64,
    seconds: f64,
    /// Steps advanced by this backend (the profile is scaled to them).
    steps_run: u64,
    timer: Option<Timer>,
    /// Device time round each batch of steps, when asked for (`bench`).
    clock: Option<clock::Clock>,
    /// Run each composite ([`layout::composites`]) as one dispatch (on by default).
    fusion: bool,
    /// Each stage group's dispatches, worked out once.
    schedule: Schedule,
    /// Whether `keys`/`order` already hold the current positions' cell keys
    /// and the identity (written with the positions by the last step).
    keys_fresh: Cell<bool>,
    /// Evaluations per sort in this `advance`: the Plan's, or 1 when it is
    /// done again after the grid outran its skin.
    sort_every: Cell<u32>,
    /// Steps left on the last sort; 0: sort next.
    steps_left: Cell<u32>,
    /// Calls of `advance` done again with a sort before every evaluation.
    redone: u64,
    /// `swapped` when the carried arrays were saved.
    saved_swapped: Cell<bool>,
    /// How far a particle may move between sorts (half the cells' room beyond 2h).
    allowed_move: f64,
    /// The most neighbour candidates a slot had in a call ([`GpuBackend::candidate_room`]).
    most_candidates: Cell<u32>,
    /// Dependent GPU operations encoded so far: dispatches, buffer clears,
    /// buffer copies ([`GpuBackend::operations_per_step`]).
    ops: Cell<Ops>,
}

/// Counts of the dependent GPU operations a run has encoded.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Ops {
    /// Compute dispatches.
    pub dispatches: u64,
    /// Buffer clears.
    pub clears: u64,
    /// Buffer-to-buffer copies.
    pub copies: u64,
}

impl Ops {
    /// Their sum: the operations a step waits on one after another.
    pub fn total(&self) -> u64 {
        self.dispatches + self.clears + self.copies
    }
}

impl GpuBackend {
    /// Upload a scene's initial state and build the pipelines of its Plan:
    /// the parameters (`gpu_params`), the buffers (`Buffers::new`), the
    /// pipelines with their bind groups, and the timer where the adapter
    /// has timestamps.
    pub fn new(
        ctx: GpuContext,
        geo: Geometry,
        prm: Params,
        plan: Plan,
        rings: &[Ring],
        state: &State,
    ) -> Result<GpuBackend> {
        let n = state.len() as u32;
        let grid = Grid::new(&geo, 2.0 * prm.h + plan.skin);
        let n_cells = grid.n[0] * grid.n[1];
        let mem = mem_nodes(rings, prm.es);
        let mut gp = gpu_params(&geo, &prm, &plan, &grid, n, mem.len() as u32);
        (gp.cand_depth, gp.cand_rows) = candidate_depth(&gp, &geo, ctx.max_binding)?;
        let num_blocks = n.div_ceil(SORT_BLOCK);
        let bufs = Buffers::new(&ctx.device, state, &plan, &mem, (&gp, n_cells, num_blocks));
        let (pipelines, bind_groups) = stage_pipelines(&ctx, &bufs, &plan, (&mem, n_cells))?;
        let (sort_pipelines, sort_bgs) =
            sort_pipelines(&ctx.device, ctx.subgroups, &bufs, n, n_cells, num_blocks)?;
        let timer = ctx.timestamps.then(|| Timer::new(&ctx));
        let mut backend = GpuBackend {
            clock: None,
            ctx,
            plan,
            prm: gp,
            n,
            bufs,
            stage_bgs: bind_groups,
            swapped: Cell::new(false),
            pipelines,
            sort_pipelines,
            sort_bgs,
            time: state.time,
            step: state.step,
            seconds: 0.0,
            steps_run: 0,
            timer,
            fusion: true,
            schedule: Schedule::default(),
            keys_fresh: Cell::new(false),
            sort_every: Cell::new(1),
            steps_left: Cell::new(0),
            redone: 0,
            saved_swapped: Cell::new(false),
            allowed_move: grid.allowed_move(prm.h),
            ops: Cell::new(Ops::default()),
            most_candidates: Cell::new(0),
        };
        backend.schedule = backend.make_schedule()?;
        backend.run_stages(&["wall_clock"]);
        Ok(backend)
    }

    /// The buffer bound at binding `k + 1` now.
    fn buffer(&self, k: usize) -> &wgpu::Buffer {
        let k = if self.swapped.get() { swapped(k) } else { k };
        &self.bufs.storage[k]
    }

    /// Items a stage's dispatch covers: membrane nodes for the ring stages,
    /// else every particle.
    fn items(&self, stage: &str) -> u32 {
        match stage {
            "skalak" | "bending" | "membrane_forces" => self.prm.n_membrane,
            // Only membrane nodes have bonds (the others' are never read).
            "pressure_bonds" if self.prm.n_membrane == 0 => 0,
            _ => self.n,
        }
    }

    fn groups(&self, count: u32, per: u32) -> u32 {
        count.div_ceil(per).max(1)
    }

    /// Dispatch a stage that was built. Every caller asks for a stage of
    /// the Plan's schedule, so a missing one is a bug, not a skipped stage.
    fn dispatch(&self, pass: &mut wgpu::ComputePass<'_>, stage: &str, count: u32) {
        let (Some(p), Some(bgs)) = (self.pipelines.get(stage), self.stage_bgs.get(stage)) else {
            panic!("no pipeline for stage {stage}: the GPU schedule and the Plan disagree");
        };
        pass.set_pipeline(p);
        pass.set_bind_group(0, &bgs[self.swapped.get() as usize], &[]);
        pass.dispatch_workgroups(self.groups(count, WG), 1, 1);
        self.count(|o| o.dispatches += 1);
    }

    fn count(&self, f: impl FnOnce(&mut Ops)) {
        let mut o = self.ops.get();
        f(&mut o);
        self.ops.set(o);
    }

    /// Clear a buffer, counted.
    fn clear(&self, enc: &mut wgpu::CommandEncoder, b: &wgpu::Buffer) {
        enc.clear_buffer(b, 0, None);
        self.count(|o| o.clears += 1);
    }

    /// Copy a buffer (its first `bytes`, or all), counted.
    fn copy(
        &self,
        enc: &mut wgpu::CommandEncoder,
        from: &wgpu::Buffer,
        to: &wgpu::Buffer,
        bytes: Option<u64>,
    ) {
        enc.copy_buffer_to_buffer(from, 0, to, 0, bytes);
        self.count(|o| o.copies += 1);
    }

    /// The dependent operations (dispatches, clears, copies) encoded a step,
    /// on average over `steps` steps run from now: counted as they are
    /// encoded, sorts included (what `bench --plan` prints).
    pub fn operations_per_step(&mut self, steps: u64) -> Result<[f64; 3]> {
        // Untimed, as a run steps between its profiled steps.
        let timer = self.timer.take();
        let before = self.ops.get();
        let stepped = self.advance(steps);
        let after = self.ops.get();
        self.timer = timer;
        stepped?;
        let per = |a: u64, b: u64| (a - b) as f64 / steps.max(1) as f64;
        Ok([
            per(after.dispatches, before.dispatches),
            per(after.clears, before.clears),
            per(after.copies, before.copies),
        ])
    }

    /// A compute pass; when `timed`, with timestamps at its start and end
    /// recorded under `stage`.
    fn pass<'e>(
        &self,
        enc: &'e mut wgpu::CommandEncoder,
        stage: &'static str,
        timed: bool,
    ) -> wgpu::ComputePass<'e> {
        let writes = match (&self.timer, timed) {
            (Some(t), true) => {
                let mut labels = t.labels.borrow_mut();
                let k = labels.len() as u32;
                assert!(k < MAX_TIMED_PASSES, "more timed passes than queries");
                labels.push(stage);
                Some(wgpu::ComputePassTimestampWrites {
                    query_set: &t.set,
                    beginning_of_pass_write_index: Some(2 * k),
                    end_of_pass_write_index: Some(2 * k + 1),
                })
            }
            _ => None,
        };
        enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(stage),
            timestamp_writes: writes,
        })
    }

    /// Dispatch a group of stages: one pass for the group, or one timed pass
    /// per stage when profiling.
    fn group(&self, enc: &mut wgpu::CommandEncoder, label: &'static str, g: Group, timed: bool) {
        if timed && self.timer.is_some() {
            let mut prev = "";
            for &(st, count) in &self.schedule.apart[g as usize] {
                // A part several stages end with counts as the one it ends.
                let label = match st {
                    "sort_keys" => "sort",
                    _ if layout::ends_several(st) => prev,
                    _ => layout::plan_stage_of(st),
                };
                prev = label;
                let mut pass = self.pass(enc, label, true);
                self.dispatch(&mut pass, st, count);
            }
        } else {
            let mut pass = self.pass(enc, label, false);
            for &(st, count) in self.dispatches(g) {
                self.dispatch(&mut pass, st, count);
            }
        }
    }

    /// The dispatches a group runs: fused unless fusion is off.
    fn dispatches(&self, g: Group) -> &[(&'static str, u32)] {
        let s = &self.schedule;
        if self.fusion {
            &s.fused[g as usize]
        } else {
            &s.apart[g as usize]
        }
    }

    /// Each group's stages that run (those with items: no membrane stage
    /// without nodes), then the same with the fused pairs merged; an error
    /// if one has no pipeline.
    fn make_schedule(&self) -> Result<Schedule> {
        // The two halves of the gather and the cell ranges are independent;
        // the ranges go before the second half, with which they fuse.
        let ranges = vec![
            ("gather", self.n),
            ("cell_ranges", self.n),
            ("gather_rest", self.n),
        ];
        let plain = |stages: &[&'static str]| -> Vec<(&'static str, u32)> {
            stages.iter().map(|&s| (s, self.items(s))).collect()
        };
        // A split stage runs as its parts, put back together by `fuse`.
        let leaves = |g: Vec<(&'static str, u32)>| -> Vec<(&'static str, u32)> {
            g.into_iter()
                .flat_map(|(s, count)| layout::fused_stages(s).into_iter().map(move |p| (p, count)))
                .collect()
        };
        let [predictor, corrector] = evaluations(&self.plan);
        let groups = [
            ranges,
            self.with_keys(&predictor),
            self.with_keys(&corrector),
            plain(&predictor),
            plain(&corrector),
            vec![("candidates", self.n)],
        ]
        .map(leaves);
        // Every stage the Plan or the sort names has its pipeline (a missing
        // one is an error, never a dispatch left out); one with no items
        // (the node stages of a scene without nodes) does not run.
        if let Some((stage, _)) = groups
            .iter()
            .flatten()
            .find(|s| !self.pipelines.contains_key(s.0))
        {
            return Err(Error::Backend(format!(
                "the GPU has no pipeline for stage {stage}, which the Plan runs"
            )));
        }
        let run = |s: &&(&str, u32)| s.1 > 0;
        let apart = groups.map(|g| g.iter().filter(run).copied().collect::<Vec<_>>());
        let fused = apart.clone().map(|g| self.fuse(&g));
        Ok(Schedule { apart, fused })
    }

    /// A group's dispatches with each run of a composite's parts (a split
    /// stage's, or a fused dispatch's of [`layout::FUSED`]) replaced by the
    /// composite where it was built (bitwise the same results; the timed
    /// profile runs the parts apart). A composite may be a part of another.
    fn fuse(&self, stages: &[(&'static str, u32)]) -> Vec<(&'static str, u32)> {
        let mut out: Vec<(&'static str, u32)> = Vec::new();
        for &d in stages {
            out.push(d);
            while let Some((name, parts)) = layout::composites().find(|(name, parts)| {
                self.pipelines.contains_key(name)
                    && out.len() >= parts.len()
                    && out[out.len() - parts.len()..]
                        .iter()
                        .zip(parts.iter())
                        .all(|(o, p)| o.0 == *p)
            }) {
                let tail = out.split_off(out.len() - parts.len());
                let count = tail.iter().map(|t| t.1).max().unwrap_or(0);
                out.push((name, count));
            }
        }
        out
    }

    /// Stages `sort` and `cell_ranges`: keys, radix sort, ranges, gather into
    /// sorted order, id → slot table.
    pub fn encode_sort(&self, enc: &mut wgpu::CommandEncoder) {
        self.encode_sort_with(enc, false)
    }

    fn encode_sort_with(&self, enc: &mut wgpu::CommandEncoder, timed: bool) {
        // In a step the keys, and the first radix pass's digit counts, come
        // with the positions (`predict_keys`, `correct_keys`); only a first
        // sort computes them here, into counts cleared first.
        let fresh = self.keys_fresh.replace(false);
        if !fresh {
            self.clear(enc, self.buffer(B_COUNTS));
        }
        {
            let mut pass = self.pass(enc, "sort", timed);
            if !fresh {
                self.dispatch(&mut pass, "sort_keys", self.n);
            }
            let blocks = self.groups(self.n, SORT_BLOCK);
            // Each pass's counts come from the keys or the scatter before it.
            let tiles = sort_tiles(blocks);
            for bg in &self.sort_bgs {
                pass.set_bind_group(0, bg, &[]);
                if tiles == 1 {
                    pass.set_pipeline(&self.sort_pipelines[SCAN]);
                    pass.dispatch_workgroups(1, 1, 1);
                } else {
                    pass.set_pipeline(&self.sort_pipelines[REDUCE]);
                    pass.dispatch_workgroups(tiles, 1, 1);
                    pass.set_pipeline(&self.sort_pipelines[SCAN_TILES]);
                    pass.dispatch_workgroups(tiles, 1, 1);
                }
                pass.set_pipeline(&self.sort_pipelines[SCATTER]);
                pass.dispatch_workgroups(blocks, 1, 1);
                self.count(|o| o.dispatches += if tiles == 1 { 2 } else { 3 });
            }
        }
        // Nothing is cleared: `cell_ranges` writes every cell, empty ones
        // too, and the last radix pass leaves the counts zero for the next
        // cell keys.
        self.group(enc, "rbc.ranges", Group::Ranges, timed);
        // The gather targets now hold the particles: bind them as the arrays.
        self.swapped.set(!self.swapped.get());
        // Each slot's neighbour candidates, from the sorted positions.
        self.group(enc, "rbc.candidates", Group::Candidates, timed);
    }

    /// One step of the two-step scheme (docs/physics.md §3), as the CPU's `step`.
    /// `last`: the last step of an `advance`, whose positions are read back.
    pub fn encode_step(&self, enc: &mut wgpu::CommandEncoder, last: bool) {
        self.encode_step_with(enc, false, last)
    }

    fn encode_step_with(&self, enc: &mut wgpu::CommandEncoder, timed: bool, last: bool) {
        // Evaluation at r(t): viscosity, body force, membrane → predictor.
        if self.steps_left.get() == 0 {
            self.encode_sort_with(enc, timed);
            self.steps_left
                .set(crate::plan::steps_per_sort(self.sort_every.get()));
        }
        self.steps_left.set(self.steps_left.get() - 1);
        if !self.plan.walls {
            self.ghost_from_velocities(enc);
        }
        // Evaluation at r̃: density, pressure → corrector. With one sort per
        // evaluation, one sorts here too; else the next step's first may, and
        // the last step's keys wrap the positions that are read back. The
        // EDAC scheme's second evaluation has the viscosity too, which reads
        // the velocities from `ghost` where there are no walls.
        let ghost_again = self.plan.edac && !self.plan.walls;
        if self.sort_every.get() <= 1 {
            self.group(enc, "rbc.predictor", Group::PredictorKeys, timed);
            self.keys_fresh.set(true);
            self.encode_sort_with(enc, timed);
            if ghost_again {
                self.ghost_from_velocities(enc);
            }
            self.group(enc, "rbc.corrector", Group::CorrectorKeys, timed);
            self.keys_fresh.set(true);
        } else {
            self.group(enc, "rbc.predictor", Group::Predictor, timed);
            if ghost_again {
                self.ghost_from_velocities(enc);
            }
            if self.steps_left.get() == 0 || last {
                self.group(enc, "rbc.corrector", Group::CorrectorKeys, timed);
                self.keys_fresh.set(true);
            } else {
                self.group(enc, "rbc.corrector", Group::Corrector, timed);
            }
        }
    }

    /// Without walls the viscosity reads the velocities from `ghost`, as the
    /// CPU's stage does: copy them there before an evaluation that has it.
    fn ghost_from_velocities(&self, enc: &mut wgpu::CommandEncoder) {
        self.copy(enc, self.buffer(B_VEL), self.buffer(B_GHOST), None);
    }

    /// A group's stages with their item counts, then the next sort's keys
    /// (which `fuse` runs in the same dispatch as the group's last stage).
    fn with_keys(&self, stages: &[&'static str]) -> Vec<(&'static str, u32)> {
        let mut out: Vec<(&'static str, u32)> =
            stages.iter().map(|&s| (s, self.items(s))).collect();
        out.push(("sort_keys", self.n));
        out
    }

    /// `steps` steps sorting every `sort_every` evaluations. Each call starts
    /// from a sort and ends with wrapped positions (the last step's keys), as
    /// on the CPU, so a run read back between calls goes on as one that was
    /// not. Sorting less than every evaluation, the skin guard is read at the
    /// end: particles that outran both of its tests are an `Error::Skin`.
    fn advance_sorting(&mut self, steps: u64, sort_every: u32) -> Result<()> {
        let t0 = Instant::now();
        self.sort_every.set(sort_every);
        self.steps_left.set(0);
        let guarded = sort_every > 1;
        self.ctx
            .queue
            .write_buffer(&self.bufs.storage[B_CAND_MAX], 0, &[0u8; 4]);
        if guarded {
            // The largest |d|², then four words a row of cells (`crate::skin`).
            let words = 1 + 4 * self.prm.cells_y as usize;
            self.ctx
                .queue
                .write_buffer(&self.bufs.storage[B_SKIN_GUARD], 0, &vec![0u8; 4 * words]);
        }
        let mut left = steps;
        if left > 0 && self.timer.is_some() {
            self.profiled_step(left == 1);
            left -= 1;
        }
        let batch = left;
        while left > 0 {
            let k = left.min(STEPS_PER_SUBMIT);
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("rbc.steps"),
                });
            if let Some(c) = self.clock.as_ref().filter(|_| left == batch) {
                c.start(&mut enc);
            }
            for j in 0..k {
                self.encode_step(&mut enc, j + 1 == left);
            }
            if let Some(c) = self.clock.as_ref().filter(|_| k == left) {
                c.stop(&mut enc);
            }
            self.ctx.queue.submit(Some(enc.finish()));
            left -= k;
        }
        let _ = self.ctx.device.poll(wgpu::PollType::wait_indefinitely());
        self.seconds += t0.elapsed().as_secs_f64();
        if let Some(c) = self.clock.as_mut().filter(|_| batch > 0) {
            c.read(&self.ctx.device);
        }
        self.check_candidates()?;
        if guarded {
            let spread = self.skin_spread(steps);
            let periodic_y = self.prm.periodic_y != 0;
            if !spread.holds(2.0 * self.allowed_move, periodic_y) {
                return Err(crate::error::Error::Skin {
                    sort_every,
                    moved: spread.moved2.sqrt(),
                    allowed: self.allowed_move,
                    parted: spread.band_need(periodic_y),
                    step: self.step + steps,
                    time: self.time + steps as f64 * self.prm.dt as f64,
                });
            }
        }
        self.time += steps as f64 * self.prm.dt as f64;
        self.step += steps;
        self.steps_run += steps;
        Ok(())
    }

    /// That no slot had more neighbour candidates in the last call than its
    /// list holds (the pair stages would have missed the rest).
    fn check_candidates(&self) -> Result<()> {
        let most = bytemuck::cast_slice::<u8, u32>(&self.read(&[B_CAND_MAX])[0])[0];
        self.most_candidates
            .set(self.most_candidates.get().max(most));
        if most > self.prm.cand_depth {
            return Err(Error::Backend(format!(
                "a particle had {most} neighbour candidates in the steps from step {}, more than the GPU's list holds ({}; the device binds at most {} MiB a storage buffer)",
                self.step,
                self.prm.cand_depth,
                self.ctx.max_binding >> 20,
            )));
        }
        Ok(())
    }

    /// The most neighbour candidates a slot had in any call so far, and how
    /// many its list holds.
    pub fn candidate_room(&self) -> (u32, u32) {
        (self.most_candidates.get(), self.prm.cand_depth)
    }

    /// Copy the arrays a step carries to the next (the current set of the
    /// gathered pairs) aside, before a call that may be done again.
    fn save_state(&self) {
        self.copy_carried(true);
        self.saved_swapped.set(self.swapped.get());
    }

    /// Put back what [`GpuBackend::save_state`] copied aside.
    fn restore_state(&self) {
        self.swapped.set(self.saved_swapped.get());
        self.keys_fresh.set(false);
        self.copy_carried(false);
    }

    /// The [`CARRIED`] arrays into their copies (`saving`), or back.
    fn copy_carried(&self, saving: bool) {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("rbc.carried"),
            });
        for (&k, b) in CARRIED.iter().zip(&self.bufs.saved) {
            let (from, to) = if saving {
                (self.buffer(k), b)
            } else {
                (b, self.buffer(k))
            };
            enc.copy_buffer_to_buffer(from, 0, to, 0, None);
        }
        self.ctx.queue.submit(Some(enc.finish()));
    }

    /// One step with a timed pass per stage; adds its device times to the profile.
    fn profiled_step(&mut self, last: bool) {
        let Some(t) = &self.timer else { return };
        t.labels.borrow_mut().clear();
        let dev = &self.ctx.device;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("rbc.profiled_step"),
        });
        self.encode_step_with(&mut enc, true, last);
        let t = self.timer.as_ref().expect("timer");
        let passes = t.labels.borrow().len() as u32;
        enc.resolve_query_set(&t.set, 0..2 * passes, &t.resolve, 0);
        enc.copy_buffer_to_buffer(&t.resolve, 0, &t.read, 0, Some(16 * passes as u64));
        self.ctx.queue.submit(Some(enc.finish()));
        let ticks = clock::read_back::<u64>(dev, &t.read);
        let labels = t.labels.borrow().clone();
        let t = self.timer.as_mut().expect("timer");
        for (k, st) in labels.iter().enumerate() {
            let (a, b) = (ticks[2 * k], ticks[2 * k + 1]);
            let ns = b.saturating_sub(a) as f64 * t.period_ns;
            match t.ns.iter_mut().find(|e| e.0 == *st) {
                Some(e) => e.1 += ns,
                None => t.ns.push((st, ns)),
            }
        }
        t.sampled += 1;
    }

    /// Dispatch every stage on its own (the parity test of the fused dispatches).
    pub fn disable_fusion(&mut self) {
        self.fusion = false;
    }

    /// Time each batch of steps on the device too (where the adapter has
    /// timestamp queries): [`Backend::device_seconds`].
    pub fn enable_device_clock(&mut self) {
        if self.ctx.timestamps {
            self.clock = Some(clock::Clock::new(&self.ctx.device, &self.ctx.queue));
        }
    }

    /// The adapter's driver and version.
    pub fn driver(&self) -> &str {
        &self.ctx.driver
    }

    /// Stop timing stages (the profiled step then runs like the others).
    pub fn disable_profiling(&mut self) {
        self.timer = None;
    }

    /// Per-stage device seconds per step from the timestamp profile, if any.
    pub fn stage_profile(&self) -> Option<Vec<(&'static str, f64)>> {
        let t = self.timer.as_ref()?;
        (t.sampled > 0).then(|| {
            t.ns.iter()
                .map(|&(s, ns)| (s, ns * 1e-9 / t.sampled as f64))
                .collect()
        })
    }

    /// Read buffers back (blocking).
    fn read(&self, idx: &[usize]) -> Vec<Vec<u8>> {
        let dev = &self.ctx.device;
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("rbc.readback"),
        });
        let staging: Vec<wgpu::Buffer> = idx
            .iter()
            .map(|&k| {
                let src = self.buffer(k);
                let b = dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("rbc.staging"),
                    size: src.size(),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                enc.copy_buffer_to_buffer(src, 0, &b, 0, None);
                b
            })
            .collect();
        self.ctx.queue.submit(Some(enc.finish()));
        for b in &staging {
            b.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        }
        let _ = dev.poll(wgpu::PollType::wait_indefinitely());
        staging
            .iter()
            .map(|b| {
                let v = b
                    .slice(..)
                    .get_mapped_range()
                    .map(|m| m.to_vec())
                    .unwrap_or_default();
                b.unmap();
                v
            })
            .collect()
    }

    /// The skin guard's spread after a call of `steps` steps sorting less
    /// than every evaluation (`crate::skin`).
    pub fn skin_spread(&self, steps: u64) -> Spread {
        let tau_max = crate::skin::tau_max(steps, self.sort_every.get());
        let words = self.read(&[B_SKIN_GUARD]);
        Spread::from_words(bytemuck::cast_slice::<u8, u32>(&words[0]), tau_max)
    }

    /// Read a u32 buffer by its shader name (for the parity tests): `"keys"`,
    /// `"order"`, `"slots"`, `"kind"`, `"pid"`, and `"cell_start"`,
    /// `"cell_end"`, the two halves of `cells`. Panics on another name.
    pub fn read_u32(&self, name: &str) -> Vec<u32> {
        let (buffer, half) = match name {
            "cell_start" => ("cells", Some(0)),
            "cell_end" => ("cells", Some(1)),
            other => (other, None),
        };
        let words =
            bytemuck::cast_slice::<u8, u32>(&self.read(&[layout::storage_index(buffer)])[0])
                .to_vec();
        match half {
            Some(h) => words.chunks(2).map(|c| c[h]).collect(),
            None => words,
        }
    }

    /// Read the accelerations, ghost velocities, densities and pressures (parity tests).
    pub fn read_fields(&self) -> Fields {
        let r = self.read(&[B_ACC, B_GHOST, B_RHO, B_PRS]);
        (
            bytemuck::cast_slice(&r[0]).to_vec(),
            bytemuck::cast_slice(&r[1]).to_vec(),
            bytemuck::cast_slice(&r[2]).to_vec(),
            bytemuck::cast_slice(&r[3]).to_vec(),
        )
    }

    /// Read stage `edac`'s pressure rates and neighbourhood mean pressures (parity tests).
    pub fn read_pressure_rates(&self) -> (Vec<f32>, Vec<f32>) {
        let r = self.read(&[B_EDAC_P]);
        let pairs = bytemuck::cast_slice::<u8, [f32; 2]>(&r[0]);
        (
            pairs.iter().map(|p| p[0]).collect(),
            pairs.iter().map(|p| p[1]).collect(),
        )
    }

    /// Run a named list of stages once (parity tests): `"sort"` runs the whole sort.
    pub fn run_stages(&self, stages: &[&str]) {
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("rbc.stages"),
            });
        for st in stages {
            if *st == "sort" {
                self.encode_sort(&mut enc);
            } else {
                // A stage run alone may move particles: the next sort keys them.
                self.keys_fresh.set(false);
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(st),
                    timestamp_writes: None,
                });
                // A scheme's dispatches before the stage too; a split stage
                // the device could not build whole runs as its parts.
                let transports = self.plan.transport;
                for d in layout::dispatches_of(st, transports) {
                    let count = self.items(d);
                    if count == 0 {
                        continue;
                    } else if self.pipelines.contains_key(d) {
                        self.dispatch(&mut pass, d, count);
                    } else {
                        for part in layout::fused_stages(d) {
                            self.dispatch(&mut pass, part, count);
                        }
                    }
                }
            }
        }
        self.ctx.queue.submit(Some(enc.finish()));
        let _ = self.ctx.device.poll(wgpu::PollType::wait_indefinitely());
    }
}

/// Radix passes for keys below `cells`: 4 bits each. With an odd count the
/// cell keys are written into the ping-pong buffers, so that the last pass
/// writes `keys`/`order` (no copy, no extra pass).
pub fn sort_passes(cells: u32) -> u32 {
    let bits = 32 - cells.saturating_sub(1).leading_zeros();
    bits.div_ceil(4).max(1)
}

/// The membrane table the ring kernels read, one entry per node; `es` the
/// scene's shear modulus.
pub fn mem_nodes(rings: &[Ring], es: f64) -> Vec<MemNode> {
    let mut out = Vec::new();
    for ring in rings {
        let n = ring.len();
        let id = |k: usize| ring.first_id + (k % n) as u32;
        for k in 0..n {
            out.push(MemNode {
                id: id(k),
                prev: id(k + n - 1),
                next: id(k + 1),
                prev_second: id(k + n - 2),
                next_second: id(k + 2),
                rest_len: ring.l0[k] as f32,
                rest_len_prev: ring.l0[(k + n - 1) % n] as f32,
                eb: ring.eb as f32,
                es: (es * ring.shear_scale) as f32,
                rest_kappa_prev: ring.kappa0[(k + n - 1) % n] as f32,
                rest_kappa: ring.kappa0[k] as f32,
                rest_kappa_next: ring.kappa0[(k + 1) % n] as f32,
                ..MemNode::default()
            });
        }
    }
    out
}

impl Backend for GpuBackend {
    fn name(&self) -> &'static str {
        "gpu"
    }
    fn adapter(&self) -> String {
        let sg = if self.ctx.subgroups {
            ", subgroups"
        } else {
            ""
        };
        format!("{}{sg}", self.ctx.adapter)
    }
    fn plan(&self) -> &Plan {
        &self.plan
    }
    fn set_dt(&mut self, dt: f64) {
        // Rebase the walls' clocks first: their positions restart from here.
        self.run_stages(&["wall_clock"]);
        self.prm.dt = dt as f32;
        self.ctx
            .queue
            .write_buffer(&self.bufs.params, 0, &self.prm.bytes());
    }
    fn advance(&mut self, steps: u64) -> Result<()> {
        // Sorting less often, the call is done again from its start with a
        // sort before every evaluation if a particle outran the skin, as on
        // the CPU.
        if self.plan.sort_every > 1 {
            self.save_state();
            match self.advance_sorting(steps, self.plan.sort_every) {
                Err(crate::error::Error::Skin { .. }) => {
                    self.restore_state();
                    self.redone += 1;
                }
                out => return out,
            }
        }
        self.advance_sorting(steps, 1)
    }
    fn redone(&self) -> u64 {
        self.redone
    }
    fn candidate_room(&self) -> Option<(u32, u32)> {
        Some(GpuBackend::candidate_room(self))
    }
    fn dependent_operations(&self) -> Option<u64> {
        Some(self.ops.get().total())
    }
    /// Device seconds of the batches timed since [`GpuBackend::enable_device_clock`].
    fn device_seconds(&self) -> Option<f64> {
        self.clock.as_ref().map(|c| c.seconds)
    }
    fn state(&mut self) -> State {
        let r = self.read(&[B_POS, B_VEL, B_RHO, B_PRS, B_KIND, B_PID]);
        let v2 = |b: &[u8]| -> Vec<DVec2> {
            bytemuck::cast_slice::<u8, [f32; 2]>(b)
                .iter()
                .map(|a| dvec2(a[0] as f64, a[1] as f64))
                .collect()
        };
        // hi + lo, each coordinate's two words.
        let pos = bytemuck::cast_slice::<u8, [f32; 4]>(&r[0])
            .iter()
            .map(|a| dvec2(a[0] as f64 + a[2] as f64, a[1] as f64 + a[3] as f64))
            .collect();
        let f1 = |b: &[u8]| -> Vec<f64> {
            bytemuck::cast_slice::<u8, f32>(b)
                .iter()
                .map(|&a| a as f64)
                .collect()
        };
        State {
            pos,
            vel: v2(&r[1]),
            rho: f1(&r[2]),
            p: f1(&r[3]),
            kind: bytemuck::cast_slice::<u8, u32>(&r[4]).to_vec(),
            id: bytemuck::cast_slice::<u8, u32>(&r[5]).to_vec(),
            time: self.time,
            step: self.step,
        }
    }
    /// Device time per stage (timestamp queries, sampled once per observer
    /// interval and scaled to the steps run), and the rest of the wall time
    /// (encoding, submission, waiting) as `host`; without timestamps, the wall
    /// time of all stages together.
    fn stage_seconds(&self) -> Vec<(String, f64)> {
        match self.stage_profile() {
            Some(p) => {
                let mut out: Vec<(String, f64)> = p
                    .iter()
                    .map(|&(s, per_step)| (s.to_string(), per_step * self.steps_run as f64))
                    .collect();
                let device: f64 = out.iter().map(|e| e.1).sum();
                if device > self.seconds {
                    // The timed step (a pass per stage) ran slower than the
                    // fused ones: keep the measured shares, scaled to the wall time.
                    for e in &mut out {
                        e.1 *= self.seconds / device;
                    }
                    out.push(("host".to_string(), 0.0));
                } else {
                    out.push(("host".to_string(), self.seconds - device));
                }
                out
            }
            None => vec![("all stages (GPU)".to_string(), self.seconds)],
        }
    }
}

/// Each stage pipeline of the Plan with its bind groups (as laid out, and
/// with the gathered pairs swapped): a layout of the bindings its shader
/// uses, read by naga ([`reflect`]). A fused dispatch above the device's
/// storage-buffer limit is left out (its parts run apart); a stage above it
/// is an error.
fn stage_pipelines(
    ctx: &GpuContext,
    bufs: &Buffers,
    plan: &Plan,
    (mem, n_cells): (&[MemNode], u32),
) -> Result<StagePipelines> {
    let dev = &ctx.device;
    // Stage pipelines: each with a layout of the bindings its shader
    // uses (read by naga), and two bind groups, as laid out and with the
    // gathered pairs swapped.
    // After an odd number of radix passes the sorted keys land in the
    // buffers the passes started from: so with an odd count the cell keys
    // are written into the ping-pong pair (`keys_tmp`, `order_tmp`), and the
    // sort ends in `keys`, `order` with nothing copied back.
    let odd_passes = sort_passes(n_cells) % 2 == 1;
    let stage_bgs = |bgl: &wgpu::BindGroupLayout, used: &[reflect::Binding], stem: &str| {
        let into_tmp = odd_passes && layout::fused_stages(stem).contains(&"sort_keys");
        let pick = |k: usize| match k {
            B_KEYS if into_tmp => &bufs.keys_tmp,
            B_ORDER if into_tmp => &bufs.order_tmp,
            _ => &bufs.storage[k],
        };
        let bg = |map: fn(usize) -> usize| {
            let entries: Vec<wgpu::BindGroupEntry> = used
                .iter()
                .map(|b| wgpu::BindGroupEntry {
                    binding: b.binding,
                    resource: if b.uniform {
                        bufs.params.as_entire_binding()
                    } else {
                        pick(map(b.binding as usize - 1)).as_entire_binding()
                    },
                })
                .collect();
            dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("rbc.stage"),
                layout: bgl,
                entries: &entries,
            })
        };
        [bg(|k| k), bg(swapped)]
    };
    let transports = plan.transport;
    let wanted: Vec<&str> = [
        "sort_keys",
        "cell_ranges",
        "candidates",
        "gather",
        "gather_rest",
        "wall_clock",
    ]
    .into_iter()
    .chain(
        plan.stages
            .iter()
            .filter(|s| !matches!(s, Stage::Sort | Stage::CellRanges))
            .flat_map(|s| layout::dispatches_of(s.name(), transports)),
    )
    .flat_map(layout::fused_stages)
    .collect();
    let mut pipelines = HashMap::new();
    // Node stages run on the slot holding the node only where node m of
    // the table has id m (as every seeded scene has it).
    let nodes_by_id = mem.iter().enumerate().all(|(m, node)| node.id == m as u32);
    let fused = layout::composites()
        .filter(|(name, _)| {
            layout::fused_stages(name)
                .iter()
                .all(|p| wanted.contains(p))
                && (nodes_by_id || !layout::fuses_nodes_into_slots(name))
        })
        .map(|(name, _)| layout::fused_source(name).map(|src| (name, name, src)));
    let stages = layout::STAGES.iter().filter(|s| wanted.contains(&s.0));
    let sources: Vec<(&str, &str, String)> = stages
        .map(|&(stem, _, _)| {
            let entry = layout::entry_for(stem, transports);
            layout::stage_source(stem).map(|src| (stem, entry, src))
        })
        .chain(fused)
        .collect::<Result<_>>()?;
    let mut bind_groups = HashMap::new();
    for (stem, entry, src) in sources {
        let used = reflect::bindings(&src, entry)?;
        let storage = reflect::storage_count(&used);
        if storage > ctx.max_storage {
            if layout::parts_of(stem).is_some() {
                continue; // Its parts run apart.
            }
            return Err(Error::Backend(format!(
                "stage {stem} binds {storage} storage buffers; the device offers {}",
                ctx.max_storage
            )));
        }
        let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(stem),
            entries: &reflect::layout_entries(&used),
        });
        let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(stem),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(stem),
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let p = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(stem),
            layout: Some(&pl),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        });
        pipelines.insert(stem, p);
        bind_groups.insert(stem, stage_bgs(&bgl, &used, stem));
    }

    Ok((pipelines, bind_groups))
}

/// The radix sort's two pipelines (its own layout) and one bind group per
/// pass (shift, direction).
fn sort_pipelines(
    dev: &wgpu::Device,
    subgroups: bool,
    bufs: &Buffers,
    n: u32,
    n_cells: u32,
    num_blocks: u32,
) -> Result<([wgpu::ComputePipeline; 4], Vec<wgpu::BindGroup>)> {
    // Radix sort: its own layout, one bind group per pass (shift, direction).
    // One layout for the sort's entry points: the bindings any of them uses,
    // with the access its shader declares.
    let source = layout::radix_sort(subgroups)?;
    let sort_entries = reflect::layout_entries(&reflect::union_of(&source, &SORT_ENTRIES)?);
    let sbgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("rbc.sort"),
        entries: &sort_entries,
    });
    let spl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("rbc.sort"),
        bind_group_layouts: &[Some(&sbgl)],
        immediate_size: 0,
    });
    let smod = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("radix_sort"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let sp = |entry: &str| {
        dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&spl),
            module: &smod,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions {
                // Every workgroup variable is written before it is read.
                zero_initialize_workgroup_memory: false,
                ..Default::default()
            },
            cache: None,
        })
    };
    let sort_pipelines = SORT_ENTRIES.map(sp);
    let passes = sort_passes(n_cells);
    let mut sort_bgs = Vec::new();
    for pass in 0..passes {
        let spar = SortParams {
            n,
            shift: 4 * pass,
            num_blocks,
            count_next: (pass + 1 < passes) as u32,
        };
        let ub = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("rbc.sort_params"),
            contents: &spar.bytes(),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        // With an odd count the first pass reads the ping-pong pair, which
        // the cell keys were written into, so the last writes `keys`.
        let (ki, vi, ko, vo) = if (pass % 2 == 0) != (passes % 2 == 1) {
            (
                &bufs.storage[B_KEYS],
                &bufs.storage[B_ORDER],
                &bufs.keys_tmp,
                &bufs.order_tmp,
            )
        } else {
            (
                &bufs.keys_tmp,
                &bufs.order_tmp,
                &bufs.storage[B_KEYS],
                &bufs.storage[B_ORDER],
            )
        };
        let (even, odd) = (&bufs.storage[B_COUNTS], &bufs.hist_odd);
        let (h, h_next) = if pass % 2 == 0 {
            (even, odd)
        } else {
            (odd, even)
        };
        let res = [&ub, ki, vi, ko, vo, h, h_next, &bufs.tile_sums];
        let e: Vec<wgpu::BindGroupEntry> = res
            .iter()
            .enumerate()
            .map(|(k, b)| wgpu::BindGroupEntry {
                binding: k as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        sort_bgs.push(dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("rbc.sort"),
            layout: &sbgl,
            entries: &e,
        }));
    }

    Ok((sort_pipelines, sort_bgs))
}

/// Stage pipelines by name, and each one's two bind groups.
type StagePipelines = (
    HashMap<&'static str, wgpu::ComputePipeline>,
    HashMap<&'static str, [wgpu::BindGroup; 2]>,
);

/// The reach of the neighbour candidates (`candidates.wgsl`): the cells'
/// side when sorting less than every evaluation, as on the CPU, with a
/// margin of 1e-5 of it for the f32 arithmetic (a candidate more is
/// harmless, one less would lose a pair); else `2h`, tested in the same
/// arithmetic as the pair stages test it.
fn candidate_reach(prm: &Params, plan: &Plan, grid: &Grid) -> f64 {
    if plan.sort_every > 1 {
        grid.side[0].min(grid.side[1]) * (1.0 + 1e-5)
    } else {
        2.0 * prm.h
    }
}

/// Candidates each slot's list holds, and the rows of the lists (a count,
/// then the candidates) in the first of their two buffers: twice the mean
/// count a disc of the reach holds at the start's mean particle density,
/// and 16 more (a compressed region, a membrane's nodes on the fluid's
/// lattice; the bench's busiest particle has 1.1 times the mean), within
/// two of the device's largest storage bindings. A call whose particles
/// outgrow it is an error that names both figures; a device that cannot
/// hold 1.5 times the mean is one when the backend is made.
fn candidate_depth(gp: &GpuParams, geo: &Geometry, max_binding: u64) -> Result<(u32, u32)> {
    let area = (geo.hi[0] - geo.lo[0]) * (geo.hi[1] - geo.lo[1]);
    let mean = gp.n as f64 / area * std::f64::consts::PI * gp.cand_reach_sq as f64;
    let want = (2.0 * mean).ceil() as u64 + 16;
    let rows_fit = max_binding / (4 * gp.n.max(1) as u64);
    let depth = want.min((2 * rows_fit).saturating_sub(1));
    if (depth as f64) < 1.5 * mean {
        return Err(Error::Backend(format!(
            "{} particles need about {mean:.0} neighbour candidates each; the device's storage buffers ({} MiB each) hold {depth} a particle: use fewer particles or --backend cpu",
            gp.n,
            max_binding >> 20
        )));
    }
    Ok((depth as u32, (depth + 1).min(rows_fit) as u32))
}

/// The uniform parameters of every shader, in f32 where the shaders are.
fn gpu_params(
    geo: &Geometry,
    prm: &Params,
    plan: &Plan,
    grid: &Grid,
    n: u32,
    n_membrane: u32,
) -> GpuParams {
    GpuParams {
        n,
        n_membrane,
        cells_x: grid.n[0],
        cells_y: grid.n[1],
        periodic_x: geo.periodic_x as u32,
        periodic_y: geo.periodic_y as u32,
        bond_exclusion: prm.bond_exclusion,
        // Must stay 0: the shaders OR it into `add_ds`'s operand (`opaque`).
        zero: 0,
        lo_x: grid.lo[0] as f32,
        lo_y: grid.lo[1] as f32,
        inv_side_x: grid.inv_side32()[0],
        inv_side_y: grid.inv_side32()[1],
        period_x: geo.length as f32,
        period_y: geo.height as f32,
        h: prm.h as f32,
        support_sq: prm.support2 as f32,
        mass: prm.mass as f32,
        rho_ref: prm.rho0 as f32,
        c: prm.c as f32,
        background_pressure: prm.background_pressure as f32,
        mu_plasma: prm.mu_plasma as f32,
        mu_cytoplasm: prm.mu_cytoplasm as f32,
        epsilon: prm.epsilon as f32,
        epsilon_positive: prm.epsilon_positive as f32,
        viscosity_central: u32::from(prm.viscosity_central),
        // 0 unless the Plan has `shift` (A = 0, or a flow at rest).
        shift_rate: prm.shift_rate as f32,
        shift_velocity: prm.shift_velocity as u32,
        shift_near_membrane: prm.shift_near_membrane as u32,
        transport_pressure: prm.transport_pressure as f32,
        transport_h: prm.transport_h as f32,
        transport_rest_volume: prm.transport_rest_volume as u32,
        pressure_diffusion: prm.pressure_diffusion as f32,
        pressure_diffusion_across: prm.pressure_diffusion_across as u32,
        edac: prm.edac as u32,
        edac_relaxation_rate: prm.edac_relaxation_rate as f32,
        density_diffusion: prm.density_diffusion as f32,
        tensile_control: prm.tensile_control as u32,
        // Set with the list's buffer (`candidate_depth`).
        cand_depth: 0,
        cand_rows: 0,
        cand_reach_sq: candidate_reach(prm, plan, grid).powi(2) as f32,
        w_dx: prm.w_dx as f32,
        g_x: prm.g[0] as f32,
        g_y: prm.g[1] as f32,
        c_skalak: prm.c_skalak as f32,
        dt: plan.dt as f32,
        mass_membrane: prm.mass_membrane as f32,
        sort_every: plan.sort_every,
    }
}

impl Buffers {
    /// Every buffer of a run: the state uploaded (f32, with each
    /// coordinate's rounding error as its low word), the scratch the stages
    /// and the sort need, and the copies carried between sorts.
    fn new(
        dev: &wgpu::Device,
        state: &State,
        plan: &Plan,
        mem: &[MemNode],
        (gp, n_cells, num_blocks): (&GpuParams, u32, u32),
    ) -> Buffers {
        let n = state.len() as u32;
        let usage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let v2 = |v: &[DVec2]| -> Vec<[f32; 2]> {
            v.iter().map(|a| [a[0] as f32, a[1] as f32]).collect()
        };
        // Each coordinate in f32 (hi) and its rounding error (lo): hi.xy, lo.zw.
        let hi_lo = |v: &[DVec2]| -> Vec<[f32; 4]> {
            v.iter()
                .map(|a| {
                    let hi = [a[0] as f32, a[1] as f32];
                    [
                        hi[0],
                        hi[1],
                        (a[0] - hi[0] as f64) as f32,
                        (a[1] - hi[1] as f64) as f32,
                    ]
                })
                .collect()
        };
        let f1 = |v: &[f64]| -> Vec<f32> { v.iter().map(|&a| a as f32).collect() };
        let init = |label: &str, bytes: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            })
        };
        let zeros = |label: &str, size: u64| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let nn = n as u64;
        // Digit counts per radix pass: 16 per block of keys.
        let counts_bytes = 16 * num_blocks as u64 * 4;
        let mem_bytes: Vec<u8> = if mem.is_empty() {
            vec![0u8; std::mem::size_of::<MemNode>()]
        } else {
            bytemuck::cast_slice(mem).to_vec()
        };
        let particles = |bytes_each: u64| nn * bytes_each;
        // Arrays only some scenes read stay a word long in the others.
        let only = |used: bool, bytes: u64| if used { bytes } else { 16 };
        let transports = plan.transport;
        let storage: Vec<wgpu::Buffer> = layout::STORAGE
            .iter()
            .map(|&name| {
                let label = format!("rbc.{name}");
                match name {
                    "pos" => init(&label, bytemuck::cast_slice(&hi_lo(&state.pos))),
                    "vel" => init(&label, bytemuck::cast_slice(&v2(&state.vel))),
                    "rho" => init(&label, bytemuck::cast_slice(&f1(&state.rho))),
                    "prs" => init(&label, bytemuck::cast_slice(&f1(&state.p))),
                    "kind" => init(&label, bytemuck::cast_slice(&state.kind)),
                    "pid" => init(&label, bytemuck::cast_slice(&state.id)),
                    "mem" => init(&label, &mem_bytes),
                    "pos_s" | "pos_t" | "pos_t_s" | "vel_t" | "vel_t_s" | "home" | "home_s" => {
                        zeros(&label, particles(16))
                    }
                    "vel_s" | "acc" | "ghost" => zeros(&label, particles(8)),
                    "cells" => zeros(&label, n_cells as u64 * 8),
                    "first_counts" => zeros(&label, counts_bytes),
                    "pos_sorted" => zeros(&label, only(plan.sort_every > 1, particles(16))),
                    "skin_guard" => zeros(&label, 4 * (1 + 4 * gp.cells_y as u64)),
                    "edac_p" => zeros(&label, only(plan.edac, particles(8))),
                    "cand" => zeros(&label, particles(4 * gp.cand_rows as u64)),
                    "cand_more" => {
                        let rows = gp.cand_depth + 1 - gp.cand_rows;
                        zeros(&label, particles(4 * rows as u64))
                    }
                    "cand_max" => zeros(&label, 4),
                    "pterm" => zeros(&label, particles(8)),
                    "prs_terms" | "stress_terms" | "bonds" => {
                        zeros(&label, only(transports, particles(16)))
                    }
                    "rho_s" | "prs_s" | "kind_s" | "pid_s" | "keys" | "order" | "slots" => {
                        zeros(&label, particles(4))
                    }
                    other => {
                        panic!("no size for shaders/lib/buffers.wgsl's storage buffer {other}")
                    }
                }
            })
            .collect();
        let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("rbc.params"),
            contents: &gp.bytes(),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let saved = if plan.sort_every > 1 {
            CARRIED
                .iter()
                .map(|&k| zeros("rbc.saved", storage[k].size()))
                .collect()
        } else {
            Vec::new()
        };
        Buffers {
            params,
            storage,
            keys_tmp: zeros("rbc.keys_tmp", nn * 4),
            order_tmp: zeros("rbc.order_tmp", nn * 4),
            hist_odd: zeros("rbc.hist_odd", counts_bytes),
            tile_sums: zeros("rbc.tile_sums", 4 * sort_tiles(num_blocks) as u64),
            saved,
        }
    }
}

impl Timer {
    /// The query set and buffers of the device timestamps.
    fn new(ctx: &GpuContext) -> Timer {
        let dev = &ctx.device;
        let (set, resolve, read) =
            clock::query_buffers(dev, "rbc.timestamps", 2 * MAX_TIMED_PASSES);
        Timer {
            set,
            resolve,
            read,
            period_ns: ctx.queue.get_timestamp_period() as f64,
            labels: RefCell::new(Vec::new()),
            ns: Vec::new(),
            sampled: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A million particles in a unit box with the bench's mean of 24.5
    /// candidates a disc of the reach.
    fn million() -> (GpuParams, Geometry) {
        let n = 1_000_000u32;
        let gp = GpuParams {
            n,
            cand_reach_sq: (24.5 / (std::f64::consts::PI * n as f64)) as f32,
            ..Default::default()
        };
        let geo = Geometry {
            length: 1.0,
            height: 1.0,
            periodic_x: true,
            periodic_y: true,
            lo: [0.0, 0.0],
            hi: [1.0, 1.0],
        };
        (gp, geo)
    }

    /// On 128 MiB bindings (Mesa's, WebGPU's default) the lists of a million
    /// particles hold twice the mean and 16 more, split over the two
    /// buffers, each within the binding.
    #[test]
    fn a_million_particles_lists_fit_two_128_mib_bindings() {
        let (gp, geo) = million();
        let binding = 128u64 << 20;
        let (depth, rows) = candidate_depth(&gp, &geo, binding).unwrap();
        assert!(
            depth >= 64,
            "depth {depth}: twice the mean and 16 more is 65"
        );
        let bytes = |rows: u32| 4 * rows as u64 * gp.n as u64;
        assert!(bytes(rows) <= binding && bytes(depth + 1 - rows) <= binding);
    }

    /// A device whose bindings cannot hold 1.5 times the mean is refused
    /// when the backend is made, with both figures, not part-way through a run.
    #[test]
    fn bindings_too_small_for_the_lists_are_refused() {
        let (gp, geo) = million();
        let err = candidate_depth(&gp, &geo, 64 << 20)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("need about 25 neighbour candidates") && err.contains("64 MiB"),
            "{err}"
        );
    }
}
