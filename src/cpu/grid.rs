//! Stages `sort` and `cell_ranges`: particles into a uniform grid of cells of
//! side ≥ 2h by a stable sort on the cell key (the GPU runs a stable radix
//! sort of the same (key, index) pairs, so both give the same order).

use crate::state::{dvec2, DVec2};
use crate::state::{Geometry, Kind, State};

/// The uniform neighbour grid.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Lower corner.
    pub lo: [f64; 2],
    /// Cell side along each axis (≥ 2h).
    pub side: [f64; 2],
    /// Cells along each axis.
    pub n: [u32; 2],
    /// Periodic axes.
    pub periodic: [bool; 2],
    /// Periodic lengths.
    pub period: [f64; 2],
}

impl Grid {
    /// Cells of side at least `support` covering the box.
    pub fn new(geo: &Geometry, support: f64) -> Grid {
        let ext = [geo.hi[0] - geo.lo[0], geo.hi[1] - geo.lo[1]];
        let n = [0, 1].map(|a| ((ext[a] / support).floor() as u32).max(1));
        Grid {
            lo: geo.lo,
            side: [ext[0] / n[0] as f64, ext[1] / n[1] as f64],
            n,
            periodic: [geo.periodic_x, geo.periodic_y],
            period: [geo.length, geo.height],
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        (self.n[0] * self.n[1]) as usize
    }

    /// `1/side` in f32, as the shaders receive it.
    pub fn inv_side32(&self) -> [f32; 2] {
        [(1.0 / self.side[0]) as f32, (1.0 / self.side[1]) as f32]
    }

    /// Cell coordinates of a position (clamped into the grid). Computed in f32
    /// exactly as `cell_coords` in `shaders/lib/grid.wgsl` (a subtraction and a
    /// multiplication, both correctly rounded in WGSL), so that CPU and GPU
    /// give the same keys for the same f32 positions.
    #[inline]
    pub fn coords(&self, p: DVec2) -> [u32; 2] {
        let inv = self.inv_side32();
        [0, 1].map(|a| {
            let c = ((p[a] as f32 - self.lo[a] as f32) * inv[a]).floor();
            c.clamp(0.0, (self.n[a] - 1) as f32) as u32
        })
    }

    /// Linear cell key, row-major in `x`.
    #[inline]
    pub fn key(&self, p: DVec2) -> u32 {
        let c = self.coords(p);
        c[1] * self.n[0] + c[0]
    }

    /// How far a particle may move between sorts while every pair within
    /// `2h` stays in the 3 × 3 cells round its cell at the sort: half the
    /// room the cells leave beyond `2h` (a pair's two displacements add).
    pub fn allowed_move(&self, h: f64) -> f64 {
        0.5 * (self.side[0].min(self.side[1]) - 2.0 * h)
    }

    /// Cell coordinates of a key.
    #[inline]
    pub fn cell_of_key(&self, k: u32) -> [u32; 2] {
        [k % self.n[0], k / self.n[0]]
    }

    /// Visit every particle in the 3×3 block of cells around `p` with
    /// `r_ij = p - pos_j` (periodic images by whole-period shifts) and
    /// `r² < support²`; `j` is the sorted index.
    #[inline]
    pub fn for_each_neighbor(
        &self,
        p: DVec2,
        pos: &[DVec2],
        ranges: &CellRanges,
        support2: f64,
        mut f: impl FnMut(usize, DVec2, f64),
    ) {
        let c = self.coords(p);
        for dy in -1i32..=1 {
            let Some((cy, sy)) = self.neighbor_cell(1, c[1], dy) else {
                continue;
            };
            for dx in -1i32..=1 {
                let Some((cx, sx)) = self.neighbor_cell(0, c[0], dx) else {
                    continue;
                };
                let k = (cy * self.n[0] + cx) as usize;
                let (a, b) = (ranges.start[k] as usize, ranges.end[k] as usize);
                for (j, q) in pos.iter().enumerate().take(b).skip(a) {
                    let r = p - (*q + dvec2(sx, sy));
                    let r2 = r.x * r.x + r.y * r.y;
                    if r2 < support2 {
                        f(j, r, r2);
                    }
                }
            }
        }
    }

    /// The neighbouring cell index along `axis` and the shift that brings its
    /// particles next to `c` across a periodic seam.
    #[inline]
    pub(crate) fn neighbor_cell(&self, axis: usize, c: u32, d: i32) -> Option<(u32, f64)> {
        let n = self.n[axis] as i32;
        let mut t = c as i32 + d;
        let mut shift = 0.0;
        if self.periodic[axis] {
            if t < 0 {
                t += n;
                shift = -self.period[axis];
            } else if t >= n {
                t -= n;
                shift = self.period[axis];
            }
        } else if t < 0 || t >= n {
            return None;
        }
        Some((t as u32, shift))
    }
}

/// `start[k]..end[k]` is the sorted range of cell `k` (an empty cell's is
/// empty, at the slot where the next cell's starts).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CellRanges {
    /// First sorted index in each cell.
    pub start: Vec<u32>,
    /// One past the last.
    pub end: Vec<u32>,
}

/// Stage `sort`, first: every position into the periodic box (the stages
/// between sorts leave them unwrapped, `integrate`); twin of the wrap in
/// `sort_keys.wgsl`.
pub fn wrap_all(geo: &Geometry, pos: &mut [DVec2]) {
    for p in pos.iter_mut() {
        *p = geo.wrap(*p);
    }
}

/// Stage `sort`: keys of all particles and the stable order by key.
/// Returns `(sorted keys, order)` where `order[s]` is the old index of sorted slot `s`.
pub fn sort(grid: &Grid, pos: &[DVec2]) -> (Vec<u32>, Vec<u32>) {
    let mut sorter = Sorter::default();
    sorter.sort(grid, pos);
    (sorter.keys, sorter.order)
}

/// Stage `sort` and its memory, kept from sort to sort so that a step
/// sorts without allocating.
#[derive(Debug, Clone, Default)]
pub struct Sorter {
    /// The sorted keys: each slot's cell.
    pub keys: Vec<u32>,
    /// `order[s]`: the old index of sorted slot `s`.
    pub order: Vec<u32>,
    unsorted: Vec<u32>,
    count: Vec<u32>,
    vec2s: Vec<DVec2>,
    floats: Vec<f64>,
    ints: Vec<u32>,
}

impl Sorter {
    /// The keys of the particles at `pos` and their stable order by key.
    pub fn sort(&mut self, grid: &Grid, pos: &[DVec2]) {
        let n = pos.len();
        self.unsorted.clear();
        self.unsorted.extend(pos.iter().map(|&p| grid.key(p)));
        // Stable counting sort: the order a stable LSD radix sort produces.
        self.count.clear();
        self.count.resize(grid.cells() + 1, 0);
        for &k in &self.unsorted {
            self.count[k as usize + 1] += 1;
        }
        for k in 0..grid.cells() {
            self.count[k + 1] += self.count[k];
        }
        self.order.resize(n, 0);
        self.keys.resize(n, 0);
        for (i, &k) in self.unsorted.iter().enumerate() {
            let s = self.count[k as usize] as usize;
            self.count[k as usize] += 1;
            self.order[s] = i as u32;
            self.keys[s] = k;
        }
    }

    /// Gather every per-particle array of a state into the sorted order.
    pub fn gather_state(&mut self, s: &mut State) {
        self.gather_vec2s(&mut s.pos);
        self.gather_vec2s(&mut s.vel);
        self.gather_floats(&mut s.rho);
        self.gather_floats(&mut s.p);
        gather_into(&self.order, &mut s.kind, &mut self.ints);
        gather_into(&self.order, &mut s.id, &mut self.ints);
    }

    /// Gather a vector array into the sorted order.
    pub fn gather_vec2s(&mut self, v: &mut Vec<DVec2>) {
        gather_into(&self.order, v, &mut self.vec2s);
    }

    /// Gather a scalar array into the sorted order.
    pub fn gather_floats(&mut self, v: &mut Vec<f64>) {
        gather_into(&self.order, v, &mut self.floats);
    }
}

/// `v` gathered into `order`, through `tmp` (which takes `v`'s old memory).
fn gather_into<T: Copy>(order: &[u32], v: &mut Vec<T>, tmp: &mut Vec<T>) {
    tmp.clear();
    tmp.extend(order.iter().map(|&i| v[i as usize]));
    std::mem::swap(v, tmp);
}

/// Stage `cell_ranges`: where each cell's run of sorted keys starts and ends
/// (an empty cell's run is empty, at the slot where the next cell's starts).
pub fn cell_ranges(grid: &Grid, sorted_keys: &[u32]) -> CellRanges {
    let mut r = CellRanges::default();
    fill_cell_ranges(grid, sorted_keys, &mut r);
    r
}

/// [`cell_ranges`] into `r`, reusing its memory.
pub fn fill_cell_ranges(grid: &Grid, sorted_keys: &[u32], r: &mut CellRanges) {
    r.start.resize(grid.cells(), 0);
    r.end.resize(grid.cells(), 0);
    // An empty cell's range is empty where the next cell's starts, so that
    // the cells of a row together are one range.
    let mut s = 0;
    for k in 0..grid.cells() {
        r.start[k] = s as u32;
        while s < sorted_keys.len() && sorted_keys[s] as usize == k {
            s += 1;
        }
        r.end[k] = s as u32;
    }
}

/// Gather an array into sorted order.
pub fn gather<T: Copy>(order: &[u32], v: &[T]) -> Vec<T> {
    order.iter().map(|&i| v[i as usize]).collect()
}

/// Gather every per-particle array of a state into sorted order.
pub fn gather_state(order: &[u32], s: &mut State) {
    let mut sorter = Sorter {
        order: order.to_vec(),
        ..Sorter::default()
    };
    sorter.gather_state(s);
}

/// Stages `sort` and `cell_ranges` on a whole state, outside a backend's
/// step (seeding, diagnostics): every per-particle array gathered into
/// sorted order, and the ranges of the cells.
pub fn sort_state(grid: &Grid, s: &mut State) -> CellRanges {
    let (keys, order) = sort(grid, &s.pos);
    gather_state(&order, s);
    cell_ranges(grid, &keys)
}

/// One neighbour pair `i → j` within the kernel support, with the kernel
/// values every stage needs. Made on the fly by [`Neighbors::for_each`] from
/// the positions and a candidate list of 4 bytes a pair: a stored table of
/// pairs (40 bytes each, written twice a step and read by three stages) made
/// the CPU path wait on memory (`docs/performance.md`).
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// `r_ij = r_i - r_j` (minimum image).
    pub r: DVec2,
    /// `W(|r_ij|, h)`.
    pub w: f64,
    /// `dW/dr` at `|r_ij|`.
    pub dwdr: f64,
    /// `|r_ij|`, the square root of [`Pair::r2`] (the same bits).
    pub dist: f64,
    /// Sorted index of the neighbour.
    pub j: u32,
}

impl Pair {
    /// `|r_ij|²`.
    #[inline]
    pub fn r2(&self) -> f64 {
        self.r.x * self.r.x + self.r.y * self.r.y
    }
}

/// Particles per block of the candidate lists (built block by block in parallel).
const BLOCK: usize = 256;

/// The CPU path's neighbours: at each sort, every particle's candidates, the
/// particles within a reach of it (`2h` when sorting before every
/// evaluation; the cells' side, `2h` plus twice the displacement the skin
/// allows, when sorting less often), found by walking the 3 × 3 cells round
/// its cell, the later neighbours (`j >= i`) first, each part in the order of
/// that walk. [`Neighbors::for_each`] then gives the pairs within `2h` at the
/// current positions, with their kernel values, in that order (sums over
/// them equal a direct grid walk's to round-off, `tests/neighbors.rs`), and
/// [`Neighbors::sweep`] each pair once. The GPU kernels walk the grid
/// themselves.
#[derive(Debug, Clone, Default)]
pub struct Neighbors {
    h: f64,
    /// The whole-period shifts of the nine shift codes ([`shift_code`]).
    shifts: [DVec2; 9],
    /// Candidates by blocks of [`BLOCK`] particles.
    blocks: Vec<Block>,
    /// Dense cell starts: cell k holds sorted slots `first[k]..first[k + 1]`
    /// (memory reused from sort to sort).
    first: Vec<u32>,
    /// Where each row of cells (at the sort) starts in sorted order, and one
    /// past the last slot: the slabs of [`Neighbors::sweep`].
    rows: Vec<usize>,
    /// The rows with a particle whose later neighbour lies beyond the next
    /// row (across a periodic seam in `y`), in order.
    late_rows: Vec<usize>,
}

/// Slots a candidate's packed index can hold (the shift code takes the top 4 bits).
const CANDIDATE_SLOTS: usize = 1 << 28;

/// The shift code of a visited run: `3 (y + 1) + (x + 1)` for shifts of
/// `-1, 0, +1` periods along each axis (what a stored candidate keeps).
#[inline]
fn shift_code(sx: f64, sy: f64) -> u32 {
    let side = |s: f64| {
        if s == 0.0 {
            1
        } else if s < 0.0 {
            0
        } else {
            2
        }
    };
    3 * side(sy) + side(sx)
}

/// The shifts of every shift code: exactly the `±period` or `0.0` that
/// [`Grid::neighbor_cell`] gives a run.
fn shifts_of(grid: &Grid) -> [DVec2; 9] {
    let s = |k: u32, a: usize| match k {
        0 => -grid.period[a],
        2 => grid.period[a],
        _ => 0.0,
    };
    std::array::from_fn(|code| dvec2(s(code as u32 % 3, 0), s(code as u32 / 3, 1)))
}

/// The candidates within `sqrt(cut2)` of a particle at `p` whose cell at
/// the sort is `c`, each `j | shift code << 28` pushed onto `out`: the same
/// cells, in the same order, as [`Grid::for_each_neighbor`], with the three
/// cells of a row (contiguous in sorted order) as one run of slots where no
/// periodic seam cuts the row; neighbours `j` with `keep(j)` false are
/// passed over. Without a branch a particle: each is written and the list
/// grows only by those kept (about a third of the particles in the cells
/// are, as good as at random, so a branch would mispredict often).
#[inline]
#[allow(clippy::too_many_arguments)]
fn walk_cells(
    grid: &Grid,
    first: &[u32],
    pos: &[DVec2],
    p: DVec2,
    c: [u32; 2],
    cut2: f64,
    keep: impl Fn(usize) -> bool,
    out: &mut Vec<u32>,
) {
    let mut visit = |a: usize, z: usize, sx: f64, sy: f64| {
        let code = shift_code(sx, sy) << 28;
        let mut n = out.len();
        out.resize(n + (z - a), 0);
        for (o, q) in pos[a..z].iter().enumerate() {
            let r = p - (*q + dvec2(sx, sy));
            let r2 = r.x * r.x + r.y * r.y;
            out[n] = (a + o) as u32 | code;
            n += usize::from((r2 < cut2) & keep(a + o));
        }
        out.truncate(n);
    };
    let nx = grid.n[0] as i32;
    for dy in -1i32..=1 {
        let Some((cy, sy)) = grid.neighbor_cell(1, c[1], dy) else {
            continue;
        };
        let row = (cy as i32 * nx) as usize;
        let (x0, x1) = (c[0] as i32 - 1, c[0] as i32 + 1);
        if x0 >= 0 && x1 < nx && nx >= 3 {
            visit(
                first[row + x0 as usize] as usize,
                first[row + x1 as usize + 1] as usize,
                0.0,
                sy,
            );
        } else {
            for dx in -1i32..=1 {
                let Some((cx, sx)) = grid.neighbor_cell(0, c[0], dx) else {
                    continue;
                };
                let k = row + cx as usize;
                visit(first[k] as usize, first[k + 1] as usize, sx, sy);
            }
        }
    }
}

/// The candidates of [`BLOCK`] particles: particle `k`'s are
/// `cand[start[k]..start[k + 1]]`, its later neighbours (`j >= i`, the self
/// pair included) first, up to `start[k] + later[k]`, then its earlier
/// ones, each part in the order of the walk.
#[derive(Debug, Clone, Default)]
struct Block {
    start: Vec<u32>,
    later: Vec<u32>,
    cand: Vec<u32>,
    /// The earlier candidates of the particle being filled (memory reused).
    scratch: Vec<u32>,
}

/// Fill the blocks of particles `0..n` in parallel, `each(i, cand)` pushing
/// particle `i`'s candidates as `j | shift code << 28`. The blocks' memory
/// is reused from call to call.
fn fill_blocks(blocks: &mut Vec<Block>, n: usize, each: impl Fn(usize, &mut Vec<u32>) + Sync) {
    use rayon::prelude::*;
    blocks.resize_with(n.div_ceil(BLOCK), Default::default);
    blocks.par_iter_mut().enumerate().for_each(|(b, blk)| {
        blk.start.clear();
        blk.later.clear();
        blk.cand.clear();
        blk.start.push(0);
        for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
            let base = blk.cand.len();
            each(i, &mut blk.cand);
            // Stable partition: the later neighbours first.
            blk.scratch.clear();
            let mut at = base;
            for r in base..blk.cand.len() {
                let c = blk.cand[r];
                if ((c & (CANDIDATE_SLOTS as u32 - 1)) as usize) < i {
                    blk.scratch.push(c);
                } else {
                    blk.cand[at] = c;
                    at += 1;
                }
            }
            blk.cand.truncate(at);
            blk.cand.extend_from_slice(&blk.scratch);
            blk.later.push((at - base) as u32);
            blk.start.push(blk.cand.len() as u32);
        }
    });
}

/// The cubic spline and its derivative at `s = r/h`, as `(W, dW/dr)`: the
/// expressions of `kernel_w` and `kernel_dwdr` (which divide `r` by `h`;
/// here `s` is `r` times `1/h`, one rounding apart, as a division per pair
/// would cost as much as the square root). `cw`, `cg`: `σ/h²`, `σ/h³`.
#[inline(always)]
fn kernel_values(s: f64, cw: f64, cg: f64) -> (f64, f64) {
    // Both branches' values, then a select: the pattern of inner and outer
    // pairs is as good as random, so a branch would mispredict half the time.
    // `t = 2 - s` is exact inside the support, and beyond it (where the
    // candidate is passed over) the values vanish.
    let t = (2.0 - s).max(0.0);
    let inner = below_one(s);
    let fw_in = 1.0 - 1.5 * s * s + 0.75 * s * s * s;
    let fg_in = -3.0 * s + 2.25 * s * s;
    let fw_out = 0.25 * t * t * t;
    let fg_out = -0.75 * t * t;
    (
        cw * select(inner, fw_in, fw_out),
        cg * select(inner, fg_in, fg_out),
    )
}

/// All ones where `0 ≤ s < 1`, else zero, from the bits (for non-negative
/// floats their order is that of the bits): a mask the compiler does not
/// turn back into a branch, as it does a plain `if` or a mask made from a
/// `bool` (the pipeline then loses the overlap of neighbouring pairs' square
/// roots at every mispredicted one).
#[inline(always)]
fn below_one(s: f64) -> u64 {
    ((s.to_bits().wrapping_sub(1.0f64.to_bits()) as i64) >> 63) as u64
}

/// `a` where the mask `m` is set, else `b`.
#[inline(always)]
fn select(m: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// `σ/h²` and `σ/h³`, the spline's and its derivative's prefactors.
#[inline]
fn kernel_factors(h: f64) -> (f64, f64) {
    (
        crate::physics::SIGMA_2D / (h * h),
        crate::physics::SIGMA_2D / (h * h * h),
    )
}

impl Neighbors {
    /// The pairs at `pos` (the self pair included, `r² = 0`): candidates
    /// within `2h`, every particle's cell its own.
    pub fn build(grid: &Grid, ranges: &CellRanges, pos: &[DVec2], h: f64) -> Neighbors {
        let mut nb = Neighbors::default();
        let cells: Vec<u32> = pos.iter().map(|&p| grid.key(p)).collect();
        nb.rebuild_at_cells(grid, ranges, &cells, pos, None, h, 2.0 * h);
        nb
    }

    /// [`Neighbors::build`] into the existing lists, reusing their memory,
    /// without the wall-wall pairs when `kind` is given: the only stages that
    /// read a wall particle's pairs, `wall_velocity` and `wall_pressure`, sum
    /// over its fluid and membrane neighbours alone, so what they read, and
    /// in what order, is unchanged.
    pub fn rebuild(
        &mut self,
        grid: &Grid,
        ranges: &CellRanges,
        pos: &[DVec2],
        kind: Option<&[u32]>,
        h: f64,
    ) {
        let cells: Vec<u32> = pos.iter().map(|&p| grid.key(p)).collect();
        self.rebuild_at_cells(grid, ranges, &cells, pos, kind, h, 2.0 * h)
    }

    /// The candidates within `reach` of each particle at `pos`, walking the
    /// 3 × 3 cells round each slot's cell `cells` (its sorted key), without
    /// the wall-wall pairs when `kind` is given. Between sorts
    /// (`resolution.sort_every > 1`) the pairs within `2h` at the moved
    /// positions are all among them while every particle has moved less than
    /// `(reach - 2h) / 2` and `reach` is at most the cells' side.
    #[allow(clippy::too_many_arguments)]
    pub fn rebuild_at_cells(
        &mut self,
        grid: &Grid,
        ranges: &CellRanges,
        cells: &[u32],
        pos: &[DVec2],
        kind: Option<&[u32]>,
        h: f64,
        reach: f64,
    ) {
        assert!(
            pos.len() < CANDIDATE_SLOTS,
            "more particles than a candidate holds"
        );
        self.first.clear();
        self.first.push(0u32);
        for k in 0..grid.cells() {
            let c = ranges.end[k] - ranges.start[k];
            let last = self.first[k];
            self.first.push(last + c);
        }
        self.h = h;
        self.shifts = shifts_of(grid);
        self.rows.clear();
        for (slot, &c) in cells.iter().enumerate() {
            if slot == 0 || c / grid.n[0] != cells[slot - 1] / grid.n[0] {
                self.rows.push(slot);
            }
        }
        self.rows.push(cells.len());
        let first = &self.first;
        let wall = |j: usize| kind.is_some_and(|k| k[j] == Kind::Wall as u32);
        fill_blocks(&mut self.blocks, pos.len(), |i, cand| {
            let wall_i = wall(i);
            walk_cells(
                grid,
                first,
                pos,
                pos[i],
                grid.cell_of_key(cells[i]),
                reach * reach,
                |j| !(wall_i && wall(j)),
                cand,
            );
        });
        self.find_late_rows();
    }

    /// [`Neighbors::late_rows`] from the candidates.
    fn find_late_rows(&mut self) {
        let slabs = self.slabs();
        self.late_rows.clear();
        for row in 0..slabs {
            let hi = self.rows[(row + 2).min(slabs)];
            let late = (self.rows[row]..self.rows[row + 1]).any(|i| {
                let blk = &self.blocks[i / BLOCK];
                let a = blk.start[i % BLOCK] as usize;
                let later = &blk.cand[a..a + blk.later[i % BLOCK] as usize];
                later
                    .iter()
                    .any(|&c| (c & (CANDIDATE_SLOTS as u32 - 1)) as usize >= hi)
            });
            if late {
                self.late_rows.push(row);
            }
        }
    }

    /// The first slot of each row of cells at the sort that holds a
    /// particle, then the number of particles: row `k`'s particles are
    /// slots `row_starts()[k]..row_starts()[k + 1]`.
    pub fn row_starts(&self) -> &[usize] {
        &self.rows
    }

    /// Candidates kept (pairs within the reach at the last rebuild).
    pub fn candidates(&self) -> usize {
        self.blocks.iter().map(|b| b.cand.len()).sum()
    }

    /// Particle `i`'s candidates, each `j | shift code << 28`, the later
    /// neighbours first (the twin of the GPU's list, `candidates.wgsl`,
    /// which keeps its walk's order).
    pub fn candidates_of(&self, i: usize) -> &[u32] {
        let blk = &self.blocks[i / BLOCK];
        let k = i % BLOCK;
        &blk.cand[blk.start[k] as usize..blk.start[k + 1] as usize]
    }

    /// Visit the pairs within `2h` of particle `i` at positions `pos`, in the
    /// order of its candidates (the later neighbours first), with their
    /// kernel values, made here for each visit (a table of them, written at
    /// each evaluation and read back, measured slower: `docs/performance.md`).
    #[inline]
    pub fn for_each(&self, i: usize, pos: &[DVec2], f: impl FnMut(&Pair)) {
        self.visit(i, false, pos, f)
    }

    /// [`Neighbors::for_each`], over the later neighbours (`j >= i`) alone
    /// when `later`.
    #[inline]
    fn visit(&self, i: usize, later: bool, pos: &[DVec2], mut f: impl FnMut(&Pair)) {
        let h = self.h;
        let (cw, cg) = kernel_factors(h);
        let inv_h = 1.0 / h;
        let support2 = 4.0 * h * h;
        let blk = &self.blocks[i / BLOCK];
        let k = i % BLOCK;
        let p = pos[i];
        let a = blk.start[k] as usize;
        let z = if later {
            a + blk.later[k] as usize
        } else {
            blk.start[k + 1] as usize
        };
        for &packed in &blk.cand[a..z] {
            let j = packed & (CANDIDATE_SLOTS as u32 - 1);
            let s = self.shifts[(packed >> 28) as usize];
            let q = pos[j as usize];
            let r = p - (q + s);
            let r2 = r.x * r.x + r.y * r.y;
            if r2 < support2 {
                let dist = r2.sqrt();
                let (w, dwdr) = kernel_values(dist * inv_h, cw, cg);
                f(&Pair {
                    r,
                    w,
                    dwdr,
                    dist,
                    j,
                });
            }
        }
    }

    /// Each pair within `2h` once: the stage's [`PairTerm`] gives the pair's
    /// parts on `i` and on `j` (`pair.r` is `r_ij`), which are added to `out`
    /// (the caller sets its start: zeros for a sum), and the self pair's part
    /// on `i` (`r = 0`). Its methods are inlined into the loop over the
    /// candidates (a closure there stayed a call per pair:
    /// docs/performance.md). Each pair's kernel is made once, where the CPU
    /// stages used to make it for each side. Each particle's sum is taken in an order that the sort
    /// fixes (its row, its slot, its candidates' order), so it is the same
    /// whatever the number of threads.
    ///
    /// The rows of cells at the sort are the slabs: a particle's later
    /// neighbours are in its row or the next one, so the even rows with the
    /// row after each run in parallel, then the odd rows. The few pairs
    /// whose later neighbour is elsewhere (across a periodic seam in `y`)
    /// are added after both, in slot order.
    pub fn sweep<P: PairTerm>(&self, pos: &[DVec2], out: &mut [P::Out], term: &P) {
        let slabs = self.slabs();
        for parity in 0..2 {
            // The windows of two rows from row `parity` on, every other row:
            // disjoint in `out`, and together its tail from that row.
            let first = parity.min(slabs);
            let at = self.rows[first];
            let count = (slabs - first).div_ceil(2);
            self.sweep_windows(first, count, &mut out[at..], pos, term);
        }
        // The pairs whose later neighbour lies beyond its window, their part
        // on `j` made again (a term is a function of its arguments alone), in
        // slot order, as a list of them kept during the sweep would add them.
        for &row in &self.late_rows {
            let hi = self.rows[(row + 2).min(slabs)];
            for i in self.rows[row]..self.rows[row + 1] {
                self.visit(i, true, pos, |q| {
                    let j = q.j as usize;
                    if j >= hi {
                        out[j] += term.parts(i, j, q).1;
                    }
                });
            }
        }
    }

    /// Rows of cells at the sort ([`Neighbors::sweep`]'s slabs).
    fn slabs(&self) -> usize {
        self.rows.len().saturating_sub(1)
    }

    /// `count` windows of [`Neighbors::sweep`] from row `first` on, every
    /// other row, halved recursively on rayon's threads (no list of them is
    /// made); `win` is `out` from the first window's first slot on.
    fn sweep_windows<P: PairTerm>(
        &self,
        first: usize,
        count: usize,
        win: &mut [P::Out],
        pos: &[DVec2],
        term: &P,
    ) {
        if count == 0 {
            return;
        }
        if count > 1 {
            let mid = first + 2 * (count / 2);
            let (a, b) = win.split_at_mut(self.rows[mid] - self.rows[first]);
            rayon::join(
                || self.sweep_windows(first, count / 2, a, pos, term),
                || self.sweep_windows(mid, count - count / 2, b, pos, term),
            );
            return;
        }
        // One window: the particles of row `first`, their later neighbours in
        // it or the next row (the rest are added after the sweep).
        let lo = self.rows[first];
        let hi = self.rows[(first + 2).min(self.slabs())];
        for i in lo..self.rows[first + 1] {
            let mut sum = P::Out::default();
            self.visit(i, true, pos, |q| {
                let j = q.j as usize;
                if j == i {
                    win[i - lo] += term.self_part(i, q);
                    return;
                }
                let (pi, pj) = term.parts(i, j, q);
                sum += pi;
                if j < hi {
                    win[j - lo] += pj;
                }
            });
            win[i - lo] += sum;
        }
    }
}

/// A pair's parts on `i` and on `j` ([`Neighbors::sweep`]) from `a`, the
/// acceleration a unit mass of `j` gives `i`: `m_j a` on `i` and, by
/// Newton's third law, `-m_i a` on `j`; none on a wall particle.
#[inline(always)]
pub fn third_law(a: DVec2, m_i: f64, m_j: f64, wall_i: bool, wall_j: bool) -> (DVec2, DVec2) {
    let on_i = if wall_i { DVec2::ZERO } else { m_j * a };
    let on_j = if wall_j { DVec2::ZERO } else { -m_i * a };
    (on_i, on_j)
}

/// A stage's pair term for [`Neighbors::sweep`]: each pair's parts on
/// `i` and on `j` (`q.r` is `r_ij`), and the self pair's part on `i`. The
/// stages implement it with `#[inline(always)]` methods, so that the sweep's
/// loop has no call per pair.
pub trait PairTerm: Sync {
    /// What is summed a particle.
    type Out: Sum;
    /// The self pair's part on `i` (`r = 0`); none unless a stage says.
    #[inline(always)]
    fn self_part(&self, _i: usize, _q: &Pair) -> Self::Out {
        Self::Out::default()
    }
    /// The pair's parts on `i` and on `j`.
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (Self::Out, Self::Out);
}

/// What [`Neighbors::sweep`] sums: a density (`f64`), an acceleration
/// (`DVec2`) or three sums at once (`DVec3`), added component by component.
pub trait Sum: Copy + Default + Send + Sync + std::ops::AddAssign {}
impl Sum for f64 {}
impl Sum for DVec2 {}
impl Sum for glam::DVec3 {}
