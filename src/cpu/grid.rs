//! Stages `sort` and `cell_ranges`: particles into a uniform grid of cells of
//! side ≥ 2h by a stable sort on the cell key (the GPU runs a stable radix
//! sort of the same (key, index) pairs, so both give the same order).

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
    /// exactly as `cell_coords` in `shaders/common.wgsl` (a subtraction and a
    /// multiplication, both correctly rounded in WGSL), so that CPU and GPU
    /// give the same keys for the same f32 positions.
    #[inline]
    pub fn coords(&self, p: [f64; 2]) -> [u32; 2] {
        let inv = self.inv_side32();
        [0, 1].map(|a| {
            let c = ((p[a] as f32 - self.lo[a] as f32) * inv[a]).floor();
            c.clamp(0.0, (self.n[a] - 1) as f32) as u32
        })
    }

    /// Linear cell key, row-major in `x`.
    #[inline]
    pub fn key(&self, p: [f64; 2]) -> u32 {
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
        p: [f64; 2],
        pos: &[[f64; 2]],
        ranges: &CellRanges,
        support2: f64,
        mut f: impl FnMut(usize, [f64; 2], f64),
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
                    let r = [p[0] - (q[0] + sx), p[1] - (q[1] + sy)];
                    let r2 = r[0] * r[0] + r[1] * r[1];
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

/// `start[k]..end[k]` is the sorted range of cell `k`.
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
pub fn wrap_all(geo: &Geometry, pos: &mut [[f64; 2]]) {
    for p in pos.iter_mut() {
        *p = geo.wrap(*p);
    }
}

/// Stage `sort`: keys of all particles and the stable order by key.
/// Returns `(sorted keys, order)` where `order[s]` is the old index of sorted slot `s`.
pub fn sort(grid: &Grid, pos: &[[f64; 2]]) -> (Vec<u32>, Vec<u32>) {
    let keys: Vec<u32> = pos.iter().map(|&p| grid.key(p)).collect();
    // Stable counting sort: the order a stable LSD radix sort produces.
    let mut count = vec![0u32; grid.cells() + 1];
    for &k in &keys {
        count[k as usize + 1] += 1;
    }
    for k in 0..grid.cells() {
        count[k + 1] += count[k];
    }
    let mut order = vec![0u32; keys.len()];
    let mut sorted = vec![0u32; keys.len()];
    for (i, &k) in keys.iter().enumerate() {
        let s = count[k as usize] as usize;
        count[k as usize] += 1;
        order[s] = i as u32;
        sorted[s] = k;
    }
    (sorted, order)
}

/// Stage `cell_ranges`: where each cell's run of sorted keys starts and ends
/// (empty cells get `start = end = 0`).
pub fn cell_ranges(grid: &Grid, sorted_keys: &[u32]) -> CellRanges {
    let mut r = CellRanges {
        start: vec![0; grid.cells()],
        end: vec![0; grid.cells()],
    };
    for (s, &k) in sorted_keys.iter().enumerate() {
        if s == 0 || sorted_keys[s - 1] != k {
            r.start[k as usize] = s as u32;
        }
        if s + 1 == sorted_keys.len() || sorted_keys[s + 1] != k {
            r.end[k as usize] = s as u32 + 1;
        }
    }
    r
}

/// Gather an array into sorted order.
pub fn gather<T: Copy>(order: &[u32], v: &[T]) -> Vec<T> {
    order.iter().map(|&i| v[i as usize]).collect()
}

/// Gather every per-particle array of a state into sorted order.
pub fn gather_state(order: &[u32], s: &mut State) {
    s.pos = gather(order, &s.pos);
    s.vel = gather(order, &s.vel);
    s.rho = gather(order, &s.rho);
    s.p = gather(order, &s.p);
    s.kind = gather(order, &s.kind);
    s.id = gather(order, &s.id);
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
/// values every stage needs, computed once per sort.
///
/// 40 bytes: the table is written twice a step and read by three stages, so
/// its size is what the CPU path's speed follows; `|r|²` (and from it `|r|`) is
/// recomputed from `r` with the expressions that made them (bitwise equal).
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// `r_ij = r_i - r_j` (minimum image).
    pub r: [f64; 2],
    /// `W(|r_ij|, h)`.
    pub w: f64,
    /// `dW/dr` at `|r_ij|`.
    pub dwdr: f64,
    /// Sorted index of the neighbour.
    pub j: u32,
}

impl Pair {
    /// `|r_ij|²`.
    #[inline]
    pub fn r2(&self) -> f64 {
        self.r[0] * self.r[0] + self.r[1] * self.r[1]
    }
}

/// Particles per block of the neighbour table (built block by block in parallel).
const BLOCK: usize = 256;

/// Largest table kept in memory. Above it the pairs no longer stay in cache
/// between the stages that read them, and walking the grid again in each
/// stage measured faster (2.3e6 against 1.6e6 particle-steps/s at 200k
/// particles, README "Speed").
const TABLE_BYTES: usize = 64 << 20;

/// The CPU path's neighbour pairs at the current positions, in the order
/// [`Grid::for_each_neighbor`] visits them (so every sum is bitwise that of a
/// direct grid walk), with `W` and `dW/dr` evaluated once per pair. For scenes
/// whose table fits [`TABLE_BYTES`] the pairs are stored at each sort and
/// shared by every stage at those positions (density, the wall stages,
/// viscosity at `r(t)`; density, the wall stages, pressure at `r̃`); above it
/// each stage walks the grid again, with the same arithmetic. The GPU kernels
/// always walk the grid.
#[derive(Debug, Clone, Default)]
pub struct Neighbors {
    /// Dense cell starts: cell k holds sorted slots `first[k]..first[k + 1]`.
    first: Vec<u32>,
    grid: Option<Grid>,
    h: f64,
    /// Stored pairs, by blocks of [`BLOCK`] particles; empty in walk mode.
    blocks: Vec<(Vec<u32>, Vec<Pair>)>,
    table: bool,
    /// The cell key of each slot at the sort.
    cells: Vec<u32>,
    /// Between sorts (`resolution.sort_every > 1`, stored tables only): each
    /// particle's candidates at the sort, the particles within the cells'
    /// reach in walk order, as `j | shift code << 28`, by blocks of
    /// [`BLOCK`].
    candidates: Vec<(Vec<u32>, Vec<u32>)>,
    /// Whether `candidates` are those of the last rebuild.
    has_candidates: bool,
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

/// The shifts of a shift code: exactly the `±period` or `0.0` that
/// [`Grid::neighbor_cell`] gave the run.
#[inline]
fn shift_of(grid: &Grid, code: u32) -> (f64, f64) {
    let s = |k: u32, a: usize| match k {
        0 => -grid.period[a],
        2 => grid.period[a],
        _ => 0.0,
    };
    (s(code % 3, 0), s(code / 3, 1))
}

/// Visit the particles within `sqrt(cut2)` of a particle at `p` whose cell at
/// the sort is `c`: the same cells, in the same order, as
/// [`Grid::for_each_neighbor`], with the three cells of a row (contiguous in
/// sorted order) as one run of slots where no periodic seam cuts the row;
/// neighbours `j` with `keep(j)` false are passed over. `f` gets `j`, `r_ij`,
/// `|r_ij|²` and the run's [`shift_code`].
#[inline]
#[allow(clippy::too_many_arguments)]
fn walk_cells(
    grid: &Grid,
    first: &[u32],
    pos: &[[f64; 2]],
    p: [f64; 2],
    c: [u32; 2],
    cut2: f64,
    keep: impl Fn(usize) -> bool,
    f: &mut impl FnMut(usize, [f64; 2], f64, u32),
) {
    let mut visit = |a: usize, z: usize, sx: f64, sy: f64| {
        let code = shift_code(sx, sy);
        for (o, q) in pos[a..z].iter().enumerate() {
            let r = [p[0] - (q[0] + sx), p[1] - (q[1] + sy)];
            let r2 = r[0] * r[0] + r[1] * r[1];
            if r2 >= cut2 || !keep(a + o) {
                continue;
            }
            f(a + o, r, r2, code);
        }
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

/// Fill `blocks` of [`BLOCK`] particles each, in parallel, for particles
/// `0..n`: `each(i, items)` pushes particle `i`'s items, and each block's
/// `start` marks where every particle's begin (the layout of the table and
/// of the candidate lists). The blocks' memory is reused from call to call.
#[inline]
fn fill_blocks<T: Send>(
    blocks: &mut Vec<(Vec<u32>, Vec<T>)>,
    n: usize,
    each: impl Fn(usize, &mut Vec<T>) + Sync,
) {
    use rayon::prelude::*;
    blocks.resize_with(n.div_ceil(BLOCK), Default::default);
    blocks
        .par_iter_mut()
        .enumerate()
        .for_each(|(b, (start, items))| {
            start.clear();
            items.clear();
            start.push(0);
            for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                each(i, items);
                start.push(items.len() as u32);
            }
        });
}

/// The pair `i → j` at `r_ij` with the cubic spline and its derivative at
/// `s = r/h` in one branch: the same expressions as `kernel_w` and
/// `kernel_dwdr`, so the values are bitwise theirs. `cw`, `cg`: `σ/h²`, `σ/h³`.
#[inline]
fn kernel_pair(r: [f64; 2], r2: f64, h: f64, cw: f64, cg: f64, j: usize) -> Pair {
    let s = r2.sqrt() / h;
    let (fw, fg) = if s < 1.0 {
        (
            1.0 - 1.5 * s * s + 0.75 * s * s * s,
            -3.0 * s + 2.25 * s * s,
        )
    } else if s < 2.0 {
        let t = 2.0 - s;
        (0.25 * t * t * t, -0.75 * t * t)
    } else {
        (0.0, 0.0)
    };
    Pair {
        r,
        w: cw * fw,
        dwdr: cg * fg,
        j: j as u32,
    }
}

/// `σ/h²` and `σ/h³`, the spline's and its derivative's prefactors.
#[inline]
fn kernel_factors(h: f64) -> (f64, f64) {
    (
        crate::physics::SIGMA_2D / (h * h),
        crate::physics::SIGMA_2D / (h * h * h),
    )
}

/// Visit the pairs within `2h` of a particle at `p` whose cell at the sort
/// is `c` ([`walk_cells`]), with their kernel values.
#[inline]
#[allow(clippy::too_many_arguments)]
fn walk(
    grid: &Grid,
    first: &[u32],
    pos: &[[f64; 2]],
    p: [f64; 2],
    c: [u32; 2],
    h: f64,
    keep: impl Fn(usize) -> bool,
    f: &mut impl FnMut(Pair),
) {
    let (cw, cg) = kernel_factors(h);
    walk_cells(
        grid,
        first,
        pos,
        p,
        c,
        4.0 * h * h,
        keep,
        &mut |j, r, r2, _| f(kernel_pair(r, r2, h, cw, cg, j)),
    );
}

impl Neighbors {
    /// The pairs at `pos` (the self pair included, `r² = 0`), stored when the
    /// table fits in [`TABLE_BYTES`].
    pub fn build(grid: &Grid, ranges: &CellRanges, pos: &[[f64; 2]], h: f64) -> Neighbors {
        let mut nb = Neighbors::default();
        nb.rebuild_with(grid, ranges, None, pos, None, h, TABLE_BYTES);
        nb
    }

    /// [`Neighbors::build`] into the existing table, reusing its memory (the
    /// table is rebuilt twice a step; fresh allocations of this size would
    /// each be mapped and faulted in anew), without the wall-wall pairs when
    /// `kind` is given: the only stages that read a wall particle's pairs,
    /// `wall_velocity` and `wall_pressure`, sum over its fluid and membrane
    /// neighbours alone, so what they read, and in what order, is unchanged.
    pub fn rebuild(
        &mut self,
        grid: &Grid,
        ranges: &CellRanges,
        pos: &[[f64; 2]],
        kind: Option<&[u32]>,
        h: f64,
    ) {
        self.rebuild_with(grid, ranges, None, pos, kind, h, TABLE_BYTES)
    }

    /// [`Neighbors::rebuild`] with each slot's cell given (its sorted key),
    /// not taken from `pos`: between sorts (`resolution.sort_every > 1`) the
    /// particles have moved off the cells they were sorted into, and each
    /// walks the 3 × 3 cells round its own cell at the sort, which hold every
    /// particle within `2h` while the skin holds. At a sort the keys are
    /// those of `pos`, so the pairs are the same as [`Neighbors::rebuild`]'s.
    pub fn rebuild_at_cells(
        &mut self,
        grid: &Grid,
        ranges: &CellRanges,
        cells: &[u32],
        pos: &[[f64; 2]],
        kind: Option<&[u32]>,
        h: f64,
    ) {
        self.rebuild_with(grid, ranges, Some(cells), pos, kind, h, TABLE_BYTES)
    }

    /// Pairs to be walked by each stage, never stored (the path large scenes take).
    pub fn walking(grid: &Grid, ranges: &CellRanges, pos: &[[f64; 2]], h: f64) -> Neighbors {
        let mut nb = Neighbors::default();
        nb.rebuild_with(grid, ranges, None, pos, None, h, 0);
        nb
    }

    #[allow(clippy::too_many_arguments)]
    fn rebuild_with(
        &mut self,
        grid: &Grid,
        ranges: &CellRanges,
        cells: Option<&[u32]>,
        pos: &[[f64; 2]],
        kind: Option<&[u32]>,
        h: f64,
        limit: usize,
    ) {
        self.first.clear();
        self.first.push(0u32);
        for k in 0..grid.cells() {
            let c = ranges.end[k] - ranges.start[k];
            let last = self.first[k];
            self.first.push(last + c);
        }
        self.grid = Some(grid.clone());
        self.h = h;
        self.has_candidates = false;
        self.cells.clear();
        match cells {
            Some(c) => self.cells.extend_from_slice(c),
            None => self.cells.extend(pos.iter().map(|&p| grid.key(p))),
        }
        // Pairs per particle on the lattice: the disk of radius 2h in dx² cells.
        let area = grid.side[0] * grid.side[1] * grid.cells() as f64;
        let per = std::f64::consts::PI * 4.0 * h * h * pos.len() as f64 / area.max(1e-300) + 1.0;
        self.table = pos.len() as f64 * per * std::mem::size_of::<Pair>() as f64 <= limit as f64;
        if !self.table {
            self.blocks.clear();
            return;
        }
        let (first, cells) = (&self.first, &self.cells);
        let wall = |j: usize| kind.is_some_and(|k| k[j] == Kind::Wall as u32);
        fill_blocks(&mut self.blocks, pos.len(), |i, pairs| {
            let wall_i = wall(i);
            walk(
                grid,
                first,
                pos,
                pos[i],
                grid.cell_of_key(cells[i]),
                h,
                |j| !(wall_i && wall(j)),
                &mut |q| pairs.push(q),
            );
        });
    }

    /// After a rebuild at a sort: keep each particle's candidates, the
    /// particles within `reach` of it now (`reach` = the cells' smallest
    /// side, `2h` plus twice the allowed displacement), in the order the walk
    /// visits them, so that between sorts
    /// [`Neighbors::rebuild_from_candidates`] finds the pairs within `2h`
    /// without walking the cells. Only for stored tables.
    pub fn keep_candidates(&mut self, pos: &[[f64; 2]], kind: Option<&[u32]>, reach: f64) {
        self.has_candidates = false;
        let Some(grid) = &self.grid else { return };
        if !self.table || pos.len() >= CANDIDATE_SLOTS {
            return;
        }
        let (first, cells) = (&self.first, &self.cells);
        let wall = |j: usize| kind.is_some_and(|k| k[j] == Kind::Wall as u32);
        // Memory reused from sort to sort, as the table's.
        fill_blocks(&mut self.candidates, pos.len(), |i, cand| {
            let wall_i = wall(i);
            walk_cells(
                grid,
                first,
                pos,
                pos[i],
                grid.cell_of_key(cells[i]),
                reach * reach,
                |j| !(wall_i && wall(j)),
                &mut |j, _, _, code| cand.push(j as u32 | code << 28),
            );
        });
        self.has_candidates = true;
    }

    /// The pairs within `2h` at `pos` from the candidates kept at the last
    /// sort: the same pairs, in the same order and with the same arithmetic,
    /// as [`Neighbors::rebuild_at_cells`] at `pos` (while the skin holds), so
    /// bitwise its table. `false` (and nothing done) when none are kept.
    pub fn rebuild_from_candidates(&mut self, pos: &[[f64; 2]]) -> bool {
        let Some(grid) = &self.grid else { return false };
        if !self.has_candidates {
            return false;
        }
        let h = self.h;
        let (cw, cg) = kernel_factors(h);
        let support2 = 4.0 * h * h;
        let candidates = &self.candidates;
        fill_blocks(&mut self.blocks, pos.len(), |i, pairs| {
            let (cstart, cand) = &candidates[i / BLOCK];
            let k = i % BLOCK;
            let p = pos[i];
            for &packed in &cand[cstart[k] as usize..cstart[k + 1] as usize] {
                let j = (packed & (CANDIDATE_SLOTS as u32 - 1)) as usize;
                let (sx, sy) = shift_of(grid, packed >> 28);
                let q = pos[j];
                let r = [p[0] - (q[0] + sx), p[1] - (q[1] + sy)];
                let r2 = r[0] * r[0] + r[1] * r[1];
                if r2 < support2 {
                    pairs.push(kernel_pair(r, r2, h, cw, cg, j));
                }
            }
        });
        true
    }

    /// Whether the pairs are stored (else each stage walks the grid).
    pub fn stored(&self) -> bool {
        self.table
    }

    /// Pairs stored (0 when walking).
    pub fn stored_pairs(&self) -> usize {
        self.blocks.iter().map(|(_, p)| p.len()).sum()
    }

    /// Visit the pairs of particle `i` at positions `pos` (the positions the
    /// table was built at).
    #[inline]
    pub fn for_each(&self, i: usize, pos: &[[f64; 2]], mut f: impl FnMut(&Pair)) {
        if self.table {
            let (start, pairs) = &self.blocks[i / BLOCK];
            let k = i % BLOCK;
            for q in &pairs[start[k] as usize..start[k + 1] as usize] {
                f(q);
            }
        } else if let Some(g) = &self.grid {
            let c = g.cell_of_key(self.cells[i]);
            walk(g, &self.first, pos, pos[i], c, self.h, |_| true, &mut |q| {
                f(&q)
            });
        }
    }
}
