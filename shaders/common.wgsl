// common.wgsl: the structs, bindings and helpers every stage shares. The
// Rust twins are in src/gpu/layout.rs (checked field by field by a test)
// and src/physics.rs (kernel, EOS).

struct Params {
    n: u32,              // particles
    n_membrane: u32,     // membrane nodes over all rings
    cells_x: u32,
    cells_y: u32,
    periodic_x: u32,
    periodic_y: u32,
    bond_exclusion: u32, // ring neighbours each side with no pressure pair (0-2)
    zero: u32,           // always 0; see `opaque`
    lo_x: f32,
    lo_y: f32,
    inv_side_x: f32,
    inv_side_y: f32,
    period_x: f32,
    period_y: f32,
    h: f32,
    support2: f32,
    mass: f32,
    rho0: f32,
    c: f32,
    background_pressure: f32,
    mu_plasma: f32,
    mu_cytoplasm: f32,
    epsilon: f32,
    w_dx: f32,
    g_x: f32,
    g_y: f32,
    c_skalak: f32,
    dt: f32,
    mass_membrane: f32,
    epsilon_positive: f32,  // artificial stress for p > 0 (0 in the paper)
    viscosity_central: u32, // 1: central viscous pair force (fluid.viscosity_form)
    shift_rate: f32,        // particle shifting's A h U (0: off; stage `shift`)
    shift_velocity: u32,    // 1: correct shifted velocities, δv = (∇v) δr (fluid.shift_velocity)
    sort_every: u32,        // evaluations per sort of the grid (resolution.sort_every)
    transport_pressure: f32, // the transport velocity's p_b (0: the paper's scheme; stage `transport`)
    pressure_diffusion: f32, // EDAC's ν_p = α h c / 8 (stage `edac`)
    edac: u32,               // 1: the EDAC scheme (evolved pressure, midpoint step)
}

// One membrane node: its ring neighbours by id and its rest geometry.
struct MemNode {
    id: u32,
    prev: u32,
    next: u32,
    prev2: u32,
    next2: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    l0: f32,          // rest length of segment self → next
    l0_prev: f32,     // rest length of segment prev → self
    eb: f32,          // bending modulus of this ring
    kappa0_prev: f32, // rest curvature at prev, self, next
    kappa0: f32,
    kappa0_next: f32,
    es: f32,          // shear modulus E_S of this ring
    _pad4: f32,
}

const KIND_PLASMA: u32 = 0u;
const KIND_CYTOPLASM: u32 = 1u;
const KIND_MEMBRANE: u32 = 2u;
const KIND_WALL: u32 = 3u;
const SIGMA_2D: f32 = 0.45472840883398667; // 10 / (7π), eq. 2.13
const ETA2_OVER_H2: f32 = 0.01;
const SORT_BLOCK: u32 = 1024u; // keys per radix-sort block (radix_sort.wgsl BLOCK)

@group(0) @binding(0) var<uniform> prm: Params;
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
@group(0) @binding(7) var<storage, read_write> pos0: array<vec4<f32>>; // r(t): hi.xy, lo.zw
@group(0) @binding(8) var<storage, read_write> vel0: array<vec4<f32>>; // v(t).xy, p(t), 0
@group(0) @binding(9) var<storage, read_write> acc: array<vec2<f32>>;
@group(0) @binding(10) var<storage, read_write> ghost: array<vec2<f32>>;
@group(0) @binding(11) var<storage, read_write> keys: array<u32>;
@group(0) @binding(12) var<storage, read_write> order: array<u32>;
// Each cell's run of sorted slots, start (x) and end (y); 0..0 when empty.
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
@group(0) @binding(22) var<storage, read_write> pos0_s: array<vec4<f32>>;
@group(0) @binding(23) var<storage, read_write> vel0_s: array<vec4<f32>>;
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
// position at the last sort, which `gather` writes, and the largest squared
// displacement since then (f32 bits, whose order is the values' for
// positive floats), which `predict` and `correct` raise and the host reads
// after each call to check the grid's skin.
@group(0) @binding(27) var<storage, read_write> pos_sorted: array<vec2<f32>>;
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

// x, hidden from the compiler's algebra (prm.zero is 0 at run time but not
// known to it), so that `add_ds`'s error term is not simplified away (on
// lavapipe it is without this: tests/gpu_parity.rs then fails).
fn opaque(x: vec2<f32>) -> vec2<f32> {
    return bitcast<vec2<f32>>(bitcast<vec2<u32>>(x) | vec2<u32>(prm.zero));
}

// (hi, lo) + d as a new (hi, lo): Fast2Sum, exact while |hi| >= |lo + d|.
fn add_ds(hi: vec2<f32>, lo: vec2<f32>, d: vec2<f32>) -> vec4<f32> {
    let s = lo + d;
    let t = opaque(hi + s);
    return vec4<f32>(t, s - (t - hi));
}

// r_ij = r_i - (r_j + shift) of particle i (hi p, lo pl) and slot j: the hi
// difference is exact for neighbours (Sterbenz), the lo words add the rest.
fn pair_r(p: vec2<f32>, pl: vec2<f32>, j: u32, shift: vec2<f32>) -> vec2<f32> {
    let q = pos[j];
    return ((p - shift) - q.xy) + (pl - q.zw);
}

// Minimum-image r_j - r_i of ring neighbours by slot, with the lo words.
fn ring_delta(j: u32, i: u32) -> vec2<f32> {
    let a = pos[j];
    let b = pos[i];
    return min_image(a.xy, b.xy) + (a.zw - b.zw);
}

// Cubic spline W(r, h), support 2h (eq. 2.13); twin of physics::kernel_w.
fn kernel_w(r: f32, h: f32) -> f32 {
    let s = r / h;
    var f = 0.0;
    if (s < 1.0) {
        f = 1.0 - 1.5 * s * s + 0.75 * s * s * s;
    } else if (s < 2.0) {
        let t = 2.0 - s;
        f = 0.25 * t * t * t;
    }
    return SIGMA_2D / (h * h) * f;
}

// dW/dr; twin of physics::kernel_dwdr.
fn kernel_dwdr(r: f32, h: f32) -> f32 {
    let s = r / h;
    var f = 0.0;
    if (s < 1.0) {
        f = -3.0 * s + 2.25 * s * s;
    } else if (s < 2.0) {
        let t = 2.0 - s;
        f = -0.75 * t * t;
    }
    return SIGMA_2D / (h * h * h) * f;
}

// Tait EOS with background pressure (eq. 2.9); twin of physics::eos_pressure.
// (1+d)^7 - 1 is expanded in d = ρ/ρ0 - 1 so that f32 does not lose the
// small difference to cancellation (d is ~1e-3).
fn eos_pressure(r: f32) -> f32 {
    let p0 = prm.rho0 * prm.c * prm.c / 7.0;
    let d = (r - prm.rho0) / prm.rho0;
    let poly = d * (7.0 + d * (21.0 + d * (35.0 + d * (35.0 + d * (21.0 + d * (7.0 + d))))));
    return p0 * poly + prm.background_pressure;
}

// Grid coordinates of a position, clamped; twin of cpu::grid::Grid::coords
// (the same f32 arithmetic, so keys agree exactly).
fn cell_coords(p: vec2<f32>) -> vec2<i32> {
    let cx = clamp(i32(floor((p.x - prm.lo_x) * prm.inv_side_x)), 0, i32(prm.cells_x) - 1);
    let cy = clamp(i32(floor((p.y - prm.lo_y) * prm.inv_side_y)), 0, i32(prm.cells_y) - 1);
    return vec2<i32>(cx, cy);
}

// The cell slot i was sorted into (its sorted key): between sorts the pair
// stages walk the 3 × 3 cells round it, not round where i is now; at a sort
// it is cell_coords(pos[i]). Twin of cpu::grid::Grid::cell_of_key.
fn sorted_cell(i: u32) -> vec2<i32> {
    let k = keys[i];
    return vec2<i32>(i32(k % prm.cells_x), i32(k / prm.cells_x));
}

// The membrane node slot i holds, else n_membrane (which the node stages
// pass over): membrane nodes have ids 0..n_membrane, rings first, and node
// m of the table has id m (checked on the host), so a dispatch over
// particles can run the node stages in the invocation of the node's slot.
fn node_at_slot(i: u32) -> u32 {
    if (i < prm.n && pid[i] < prm.n_membrane) { return pid[i]; }
    return prm.n_membrane;
}

// p moved by whole periods to the image nearest q (a wall's position next to
// where it was at the last sort, across a seam it crossed since).
fn nearest_image(p: vec2<f32>, q: vec2<f32>) -> vec2<f32> {
    var r = p;
    if (prm.periodic_x == 1u) {
        r.x = r.x + prm.period_x * round((q.x - r.x) / prm.period_x);
    }
    if (prm.periodic_y == 1u) {
        r.y = r.y + prm.period_y * round((q.y - r.y) / prm.period_y);
    }
    return r;
}

// Neighbouring cell along x (axis 0) or y (axis 1) and the shift that brings
// its particles next to us across a periodic seam; .x < 0 when outside.
fn neighbor_cell(axis: u32, c: i32, d: i32) -> vec2<f32> {
    var n = i32(prm.cells_x);
    var periodic = prm.periodic_x;
    var period = prm.period_x;
    if (axis == 1u) {
        n = i32(prm.cells_y);
        periodic = prm.periodic_y;
        period = prm.period_y;
    }
    var t = c + d;
    var shift = 0.0;
    if (periodic == 1u) {
        if (t < 0) {
            t = t + n;
            shift = -period;
        } else if (t >= n) {
            t = t - n;
            shift = period;
        }
    } else if (t < 0 || t >= n) {
        return vec2<f32>(-1.0, 0.0);
    }
    return vec2<f32>(f32(t), shift);
}

// One of the 3 × 3 cells round cell c, b = 3 (dy + 1) + (dx + 1): rows in
// turn, as cpu::grid walks them, so every pair is summed in the CPU's order.
// Its run of sorted slots and the shift that brings its particles next to us
// across a periodic seam; an empty run beyond a wall-bounded edge.
struct NeighborBlock {
    start: u32,
    end: u32,
    shift: vec2<f32>,
}

fn neighbor_block(c: vec2<i32>, b: u32) -> NeighborBlock {
    let ny = neighbor_cell(1u, c.y, i32(b / 3u) - 1);
    let nx = neighbor_cell(0u, c.x, i32(b % 3u) - 1);
    if (ny.x < 0.0 || nx.x < 0.0) {
        return NeighborBlock(0u, 0u, vec2<f32>(0.0, 0.0));
    }
    let k = u32(ny.x) * prm.cells_x + u32(nx.x);
    let run = cells[k];
    return NeighborBlock(run.x, run.y, vec2<f32>(nx.y, ny.y));
}

// The runs of sorted slots round cell c that the pair stages walk, in the
// CPU's order: where no periodic seam runs between a row's three cells
// they are one run of slots (`cell_ranges`), so the block is 3 runs, one a
// row; else 9, one a cell (`neighbor_block`). The same pairs in the same
// order either way, in fewer, longer loops.
fn neighbor_runs(c: vec2<i32>) -> u32 {
    if (prm.periodic_x == 1u && (c.x < 1 || c.x + 2 > i32(prm.cells_x))) { return 9u; }
    return 3u;
}

// Run b of the `runs` round cell c (`neighbor_runs`).
fn neighbor_run(c: vec2<i32>, b: u32, runs: u32) -> NeighborBlock {
    if (runs == 9u) { return neighbor_block(c, b); }
    let ny = neighbor_cell(1u, c.y, i32(b) - 1);
    if (ny.x < 0.0) {
        return NeighborBlock(0u, 0u, vec2<f32>(0.0, 0.0));
    }
    let row = u32(ny.x) * prm.cells_x;
    let x0 = u32(max(c.x - 1, 0));
    let x1 = u32(min(c.x + 1, i32(prm.cells_x) - 1));
    return NeighborBlock(cells[row + x0].x, cells[row + x1].y, vec2<f32>(0.0, ny.y));
}

// Minimum-image difference a - b; twin of state::Geometry::delta.
fn min_image(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    var d = a - b;
    if (prm.periodic_x == 1u) {
        d.x = d.x - prm.period_x * round(d.x / prm.period_x);
    }
    if (prm.periodic_y == 1u) {
        d.y = d.y - prm.period_y * round(d.y / prm.period_y);
    }
    return d;
}

// Wrap a position into the periodic box; twin of state::Geometry::wrap.
fn wrap(p: vec2<f32>) -> vec2<f32> {
    var q = p;
    if (prm.periodic_x == 1u) {
        q.x = q.x - prm.period_x * floor(q.x / prm.period_x);
        if (q.x >= prm.period_x) { q.x = q.x - prm.period_x; }
    }
    if (prm.periodic_y == 1u) {
        q.y = q.y - prm.period_y * floor(q.y / prm.period_y);
        if (q.y >= prm.period_y) { q.y = q.y - prm.period_y; }
    }
    return q;
}

// Monaghan's (2000) artificial stress R_i = ε|p_i|/ρ_i² where p_i < 0, ε₊
// p_i/ρ_i² where p_i > 0 (0 in the paper's scheme); eq. 2.17.
fn artificial_r(p: f32, r: f32) -> f32 {
    if (p < 0.0) { return prm.epsilon * (-p) / (r * r); }
    return prm.epsilon_positive * p / (r * r);
}

// Particle i's pressure terms into `pterm`, from its pressure and density.
fn set_pterm(i: u32) {
    let p = prs[i];
    let r = rho[i];
    pterm[i] = vec2<f32>(p / (r * r), artificial_r(p, r));
}

fn mass_of(k: u32) -> f32 {
    if (k == KIND_MEMBRANE) { return prm.mass_membrane; }
    return prm.mass;
}

fn mu_of(k: u32) -> f32 {
    if (k == KIND_CYTOPLASM) { return prm.mu_cytoplasm; }
    return prm.mu_plasma;
}

// Walls move rigidly: home + (steps since the rebase) Δt v_w, see `home`;
// `steps` of them now (a half in each part of the EDAC scheme's step).
fn move_wall(i: u32, steps: f32) {
    var hm = home[i];
    hm.z = hm.z + steps;
    home[i] = hm;
    var w = wrap(hm.xy + (hm.z * prm.dt) * vel[i]);
    if (prm.sort_every > 1u) { w = nearest_image(w, pos_sorted[i]); }
    pos[i] = vec4<f32>(w, 0.0, 0.0);
}

// A stretch τ of the EDAC scheme's midpoint step from r(t), v(t), p(t) in
// pos0, vel0 with the rates in acc, ghost (a^b) and edac_p.x: v = v(t) + τ a,
// p = p(t) + τ ṗ (this part), then r = r(t) + τ (v + τ a^b)
// (`midpoint_position`); walls move in `predict` and `correct`. Twin of
// cpu::integrate::midpoint.
fn midpoint_velocity(i: u32, tau: f32) {
    let s0 = vel0[i];
    vel[i] = s0.xy + tau * acc[i];
    prs[i] = s0.z + tau * edac_p[i].x;
}

fn midpoint_position(i: u32, tau: f32) {
    let r0 = pos0[i];
    pos[i] = add_ds(r0.xy, r0.zw, tau * (vel[i] + tau * ghost[i]));
}
