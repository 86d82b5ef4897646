// buffers.wgsl: the particle arrays and the grid, one storage buffer each;
// a pipeline binds only those its entry point uses (src/gpu/reflect.rs).
// The host finds each by its name (gpu::layout::STORAGE).
#define_import_path rbc::buffers
#import rbc::params::{MemNode}

// Positions in two f32 words, pos.xy (hi, what the grid and render stages
// read) + pos.zw (lo, the rounding error of hi). An f32 coordinate of order
// the box rounds every step's displacement to ~5e-7 a, and that rounding,
// step after step, parted the shear twin's L/B and θ from the f64 path by
// ~0.6 % at kt = 10; with the lo word, by 0.003 % (README, "The GPU
// against its CPU twin"). Pair and ring geometry add the lo difference.
// One vec4 a particle, so a stage binds one buffer for both words.
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> rho: array<f32>;
@group(0) @binding(4) var<storage, read_write> prs: array<f32>;
@group(0) @binding(5) var<storage, read_write> kind: array<u32>;
@group(0) @binding(6) var<storage, read_write> pid: array<u32>;
@group(0) @binding(7) var<storage, read_write> pos_t: array<vec4<f32>>; // r(t): hi.xy, lo.zw
@group(0) @binding(8) var<storage, read_write> vel_t: array<vec4<f32>>; // v(t).xy, p(t), ρ(t)
@group(0) @binding(9) var<storage, read_write> acc: array<vec2<f32>>;
@group(0) @binding(10) var<storage, read_write> ghost: array<vec2<f32>>;
@group(0) @binding(11) var<storage, read_write> keys: array<u32>;
@group(0) @binding(12) var<storage, read_write> order: array<u32>;
// Each cell's run of sorted slots, start (x) and end (y); an empty cell's
// run is empty at the slot where the next cell starts (`cell_ranges`).
@group(0) @binding(13) var<storage, read_write> cells: array<vec2<u32>>;
@group(0) @binding(14) var<storage, read_write> slots: array<u32>;
@group(0) @binding(15) var<storage, read_write> mem: array<MemNode>;
// Gather targets: the particle arrays in sorted order. The next stages see
// them at bindings 1-8 (and 24): the host binds each pair the other way
// round after every sort (src/gpu/mod.rs, `GATHERED`), so nothing is copied.
@group(0) @binding(16) var<storage, read_write> pos_s: array<vec4<f32>>;
@group(0) @binding(17) var<storage, read_write> vel_s: array<vec2<f32>>;
@group(0) @binding(18) var<storage, read_write> rho_s: array<f32>;
@group(0) @binding(19) var<storage, read_write> prs_s: array<f32>;
@group(0) @binding(20) var<storage, read_write> kind_s: array<u32>;
@group(0) @binding(21) var<storage, read_write> pid_s: array<u32>;
@group(0) @binding(22) var<storage, read_write> pos_t_s: array<vec4<f32>>;
@group(0) @binding(23) var<storage, read_write> vel_t_s: array<vec4<f32>>;
// Rigid wall motion without f32 drift: a wall adding Δt·v_w to a coordinate
// of order the box every step drifts by ~1e-7 of the box per step (4e-3 dx
// in 2,000 steps of the shear scene), and compensated sums do not survive
// shader compilers' algebraic simplification. So each wall particle keeps
// its position at the last rebase (xy) and the steps since (z, exact in f32
// below 2^24), and sits at home + z Δt v_w (`wall_clock.wgsl` rebases
// whenever Δt changes).
@group(0) @binding(24) var<storage, read_write> home: array<vec4<f32>>;
@group(0) @binding(25) var<storage, read_write> home_s: array<vec4<f32>>;
// The first radix pass's digit counts, digit-major per block of 1,024 keys as
// radix_sort.wgsl lays them out: `sort_keys` adds each key as it writes it,
// so the sort needs no histogram dispatch of its own.
@group(0) @binding(26) var<storage, read_write> first_counts: array<atomic<u32>>;
// Sorting less than every evaluation (prm.sort_every > 1): each slot's
// position at the last sort (xy), which `gather` writes, with the skin's
// checks of it since (z), and the displacements since the sort as the
// skin's test keeps them (guard_skin.wgsl: the largest |d|², then each
// row's ranges of d/τ), which `predict` and `correct` raise and the host
// reads after each call to check the grid's skin.
@group(0) @binding(27) var<storage, read_write> pos_sorted: array<vec4<f32>>;
@group(0) @binding(28) var<storage, read_write> skin_guard: array<atomic<u32>>;
// The EDAC scheme (prm.edac): each particle's ṗ (x) and neighbourhood mean
// pressure (y), which stage `edac` writes and `pressure`, `predict` and
// `correct` read.
@group(0) @binding(29) var<storage, read_write> edac_p: array<vec2<f32>>;
// The paper pressure's per-particle terms, p/ρ² (x) and the artificial
// stress R (y), which `eos` (fluid, membrane) and `wall_pressure` (walls)
// write once a particle so that `pressure` does not divide per pair.
@group(0) @binding(30) var<storage, read_write> pterm: array<vec2<f32>>;
// The transport-velocity and EDAC schemes' pressure reads each particle's
// terms from these, written once a particle (`pressure_terms`,
// `pressure_bonds`, pressure.wgsl) so that its pair sweep binds 8 storage
// buffers: ρ, p, V² = (m/ρ)² and EDAC's mean pressure P̄ (0 otherwise); ρ v
// and Δt/2 a^b; a membrane node's bonded ring neighbours by slot (NO_ID
// where none).
@group(0) @binding(31) var<storage, read_write> prs_terms: array<vec4<f32>>;
@group(0) @binding(32) var<storage, read_write> stress_terms: array<vec4<f32>>;
@group(0) @binding(33) var<storage, read_write> bonds: array<vec4<u32>>;
// Each slot's neighbour candidates at the last sort (`candidates`): the
// particles within the grid's reach of it (its walk of the 3 × 3 cells
// round its cell, wall pairs of walls left out), which the pair stages walk
// instead of the cells. Row 0 holds each slot's count, row k + 1 its k-th
// candidate (slot | shift code << 28, `candidate`), slot i at i in each
// row, so that a workgroup's reads of one row are contiguous. The rows are
// split between two buffers (`prm.cand_rows` in the first), which doubles
// the particles a list fits on a device whose storage buffers bind at
// most 128 MiB (WebGPU's default, Mesa's drivers).
@group(0) @binding(34) var<storage, read_write> cand: array<u32>;
@group(0) @binding(36) var<storage, read_write> cand_more: array<u32>;
// The largest count `candidates` found since the host cleared it: the host
// checks it against the list's depth after each call.
@group(0) @binding(35) var<storage, read_write> cand_max: array<atomic<u32>>;
