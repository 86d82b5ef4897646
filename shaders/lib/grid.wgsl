// grid.wgsl: the uniform grid, the periodic box and the runs of sorted
// slots round a cell that every pair stage walks; twin of src/cpu/grid.rs.
#define_import_path rbc::grid
#import rbc::params::{prm}
#import rbc::buffers::{keys, cells, cand, cand_more}

// Grid coordinates of a position, clamped; twin of cpu::grid::Grid::coords
// (the same f32 arithmetic, so keys agree exactly).
fn cell_coords(p: vec2<f32>) -> vec2<i32> {
    let cx = clamp(i32(floor((p.x - prm.lo_x) * prm.inv_side_x)), 0, i32(prm.cells_x) - 1);
    let cy = clamp(i32(floor((p.y - prm.lo_y) * prm.inv_side_y)), 0, i32(prm.cells_y) - 1);
    return vec2<i32>(cx, cy);
}

// The cell slot i was sorted into (its sorted key): `candidates` walks the
// 3 × 3 cells round it; at a sort it is cell_coords(pos[i]). Twin of
// cpu::grid::Grid::cell_of_key.
fn sorted_cell(i: u32) -> vec2<i32> {
    let k = keys[i];
    return vec2<i32>(i32(k % prm.cells_x), i32(k / prm.cells_x));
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

// A run's shift as a candidate keeps it: 3 (y + 1) + (x + 1) for shifts
// of -1, 0, +1 periods along each axis; twin of cpu::grid::shift_code.
fn shift_code(shift: vec2<f32>) -> u32 {
    return 3u * u32(sign(shift.y) + 1.0) + u32(sign(shift.x) + 1.0);
}

// The shift of a candidate's code: exactly the ±period or 0 its run had.
fn shift_of_code(code: u32) -> vec2<f32> {
    return vec2<f32>(side_shift(code % 3u, prm.period_x), side_shift(code / 3u, prm.period_y));
}

fn side_shift(side: u32, period: f32) -> f32 {
    if (side == 0u) { return -period; }
    if (side == 2u) { return period; }
    return 0.0;
}

// Slot i's neighbour candidates at the last sort (`candidates`), in the
// order of its walk of the cells: every pair stage loops over them.
fn candidate_count(i: u32) -> u32 {
    return cand[i];
}

// Slot i's k-th candidate: the neighbour's slot and the shift that brings it
// next to i across a periodic seam.
struct Candidate {
    j: u32,
    shift: vec2<f32>,
}

fn candidate(i: u32, k: u32) -> Candidate {
    let c = candidate_word(i, k + 1u);
    return Candidate(c & 0x0fffffffu, shift_of_code(c >> 28u));
}

// Row `row` of the lists at slot i (`cand`, then `cand_more`).
fn candidate_word(i: u32, row: u32) -> u32 {
    if (row < prm.cand_rows) { return cand[row * prm.n + i]; }
    return cand_more[(row - prm.cand_rows) * prm.n + i];
}

// Write row `row` of the lists at slot i.
fn set_candidate_word(i: u32, row: u32, c: u32) {
    if (row < prm.cand_rows) {
        cand[row * prm.n + i] = c;
    } else {
        cand_more[(row - prm.cand_rows) * prm.n + i] = c;
    }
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
