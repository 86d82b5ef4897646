//! Stage `guard_skin`'s test: between two sorts of the neighbour grid, is
//! every pair within `2h` still among the candidates of the sort?
//!
//! The grid's cells have side `2h + s` (`s`: the skin's room, twice
//! [`crate::cpu::grid::Grid::allowed_move`]). A pair within `2h` now was
//! within `2h + |d_i - d_j|` at the sort (`d`: a particle's displacement since
//! it), so only the particles' displacements *relative to each other* matter,
//! not how far the flow carried them all. At each evaluation `τ` steps after
//! a sort the guard takes each particle's `w = d/τ`, its mean velocity since
//! the sort in units of a step, and keeps, for each row of cells at the sort,
//! the range of `w_x` and of `w_y` over its particles and over the call's
//! evaluations, and the largest `|d|`. The pairs are all found if either
//!
//! - **every particle** moved at most `s/2` (the absolute test), or
//! - **every band** (two rows of the sort that hold particles, with no row
//!   between them that holds any, the last and first too where `y` is
//!   periodic) has `R_x² + R_y² ≤ s²`, where `R` is `τ_max` (the most steps
//!   between two sorts) times the band's range of `w`, and either `d_y`
//!   spans at most `s` over all rows (`τ_max` times the range of `w_y`) or
//!   every band's `R_y ≤ s/2`.
//!
//! At one evaluation, the range of `d = τ w` over a band is at most `τ_max`
//! times the range of `w` over every evaluation, so `R` bounds it at each.
//! Why the band test suffices: take `i`, `j` within `2h` now, in rows of the
//! sort `k ≥ 2` apart. Their `y` gap was more than `(k - 1)(2h + s)` then, so
//! `d_y` must differ by more than `(k - 2) 2h + (k - 1) s ≥ s`: more than all
//! rows' span, and more than the `m s/2 ≤ (k - 1) s` it can differ by
//! through the `m ≤ k` bands of held rows between them. So neighbours now
//! were in the same or adjacent rows, within one band, where `|d_i - d_j| ≤
//! √(R_x² + R_y²) ≤ s`: within `2h + s` at the sort (the CPU's candidates)
//! and in adjacent columns (the shaders' 3 × 3 cells). In a shear or channel
//! flow a band's range of `w` is the shear across two rows and what a cell
//! does there, not the walls' speed, so the grid can go many more steps
//! between sorts (`tests/skin.rs` checks the pairs by brute force).

use crate::state::DVec2;

/// The displacements since the last sort, as the guard keeps them: the largest
/// `|d|²`, and per row of the sort's grid `[min w_x, max w_x, min w_y, max
/// w_y]` of `w = d/τ` (an empty row: `min > max`). The CPU twin fills it in
/// f64; the GPU's comes from its `skin_guard` words ([`Spread::from_words`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    /// The largest squared displacement.
    pub moved2: f64,
    /// Per row: min and max of `w_x`, min and max of `w_y`.
    pub rows: Vec<[f64; 4]>,
    /// The most steps between two sorts (`τ_max`).
    pub tau_max: f64,
}

/// A row's range before any particle is added.
const EMPTY: [f64; 4] = [
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

impl Spread {
    /// Nothing moved yet, `rows` rows of cells, at most `tau_max` steps
    /// between sorts.
    pub fn new(rows: usize, tau_max: f64) -> Spread {
        Spread {
            moved2: 0.0,
            rows: vec![EMPTY; rows],
            tau_max,
        }
    }

    /// Forget what was added (a new call of `advance`; the memory is kept).
    pub fn reset(&mut self, rows: usize, tau_max: f64) {
        self.moved2 = 0.0;
        self.rows.clear();
        self.rows.resize(rows, EMPTY);
        self.tau_max = tau_max;
    }

    /// The particles of one row at the sort have moved by `d` in `tau`
    /// steps: what [`Spread::add`] of each gives, as that row's range and the
    /// largest squared displacement (min and max do not depend on the order,
    /// so rows can be taken in parallel and merged by [`Spread::merge`]).
    pub fn of_row(d: impl Iterator<Item = DVec2>, tau: f64) -> (f64, [f64; 4]) {
        let (mut moved2, mut range) = (0.0f64, EMPTY);
        for d in d {
            moved2 = moved2.max(d.x * d.x + d.y * d.y);
            let w = d / tau;
            range = [
                range[0].min(w.x),
                range[1].max(w.x),
                range[2].min(w.y),
                range[3].max(w.y),
            ];
        }
        (moved2, range)
    }

    /// Take in row `row`'s part from [`Spread::of_row`].
    pub fn merge(&mut self, row: usize, (moved2, range): (f64, [f64; 4])) {
        self.moved2 = self.moved2.max(moved2);
        let r = &mut self.rows[row];
        r[0] = r[0].min(range[0]);
        r[1] = r[1].max(range[1]);
        r[2] = r[2].min(range[2]);
        r[3] = r[3].max(range[3]);
    }

    /// A particle of row `row` at the sort has moved by `d` in `tau` steps.
    #[inline]
    pub fn add(&mut self, row: usize, d: DVec2, tau: f64) {
        self.merge(row, Spread::of_row(std::iter::once(d), tau));
    }

    /// The GPU's guard: word 0 the largest `|d|²`'s f32 bits, then per row
    /// `!ordered(min w_x)`, `ordered(max w_x)`, `!ordered(min w_y)`,
    /// `ordered(max w_y)` ([`ordered`]), each raised by `atomicMax` from 0,
    /// which no value gives.
    pub fn from_words(words: &[u32], tau_max: f64) -> Spread {
        let value = |w: u32, min: bool| -> Option<f64> {
            (w != 0).then(|| unordered(if min { !w } else { w }) as f64)
        };
        let rows = words[1..]
            .chunks_exact(4)
            .map(|w| match (value(w[0], true), value(w[1], false)) {
                (Some(a), Some(b)) => [
                    a,
                    b,
                    value(w[2], true).unwrap_or(f64::INFINITY),
                    value(w[3], false).unwrap_or(f64::NEG_INFINITY),
                ],
                _ => EMPTY,
            })
            .collect();
        Spread {
            moved2: f32::from_bits(words[0]) as f64,
            rows,
            tau_max,
        }
    }

    /// Whether every pair within `2h` is still found, for cells whose side
    /// leaves `room` beyond `2h` (the module's tests).
    pub fn holds(&self, room: f64, periodic_y: bool) -> bool {
        self.need(periodic_y) <= room
    }

    /// The least room beyond `2h` in which the module's tests find every
    /// pair: the smaller of the absolute test's `2 max |d|` and the band
    /// test's (0 with no particle).
    pub fn need(&self, periodic_y: bool) -> f64 {
        (2.0 * self.moved2.sqrt()).min(self.band_need(periodic_y))
    }

    /// The room the band test needs: the largest band's `√(R_x² + R_y²)`,
    /// or the smaller of `R_y` over all rows and twice the largest band's
    /// if that is more.
    pub fn band_need(&self, periodic_y: bool) -> f64 {
        let ranges = |a: &[f64; 4], b: &[f64; 4]| -> [f64; 2] {
            [
                a[1].max(b[1]) - a[0].min(b[0]),
                a[3].max(b[3]) - a[2].min(b[2]),
            ]
        };
        let mut held = self.rows.iter().filter(|r| r[0] <= r[1]);
        let Some(first) = held.next() else {
            return 0.0;
        };
        // Over the bands: the largest √(R_x² + R_y²) and R_y; over all
        // rows, the span of w_y.
        let (mut pair, mut band_y) = (0.0f64, 0.0f64);
        let mut all = *first;
        let mut band = |r: [f64; 2]| {
            pair = pair.max(r[0].hypot(r[1]));
            band_y = band_y.max(r[1]);
        };
        let (mut last, mut count) = (first, 1);
        for row in held {
            band(ranges(last, row));
            all = [all[0], all[1], all[2].min(row[2]), all[3].max(row[3])];
            (last, count) = (row, count + 1);
        }
        if count == 1 || periodic_y {
            band(ranges(last, first));
        }
        let all_y = all[3] - all[2];
        self.tau_max * pair.max(all_y.min(2.0 * band_y))
    }
}

/// `τ`, the steps since the sort in which a particle moved the `d` the guard
/// sees at its `evaluations`-th check since the sort (after each `predict`
/// and `correct`): the paper's `predict` already puts `r̃` a whole step on,
/// the EDAC scheme's half a step. Twin of `steps_since_sort` in
/// `shaders/guard_skin.wgsl`.
pub fn steps_since_sort(evaluations: u32, midpoint: bool) -> f64 {
    if midpoint {
        0.5 * evaluations as f64
    } else {
        evaluations.div_ceil(2) as f64
    }
}

/// `τ_max` of a call of `steps` steps sorting every `sort_every`
/// evaluations: the most steps one sort serves in it (each call starts
/// from a sort).
pub fn tau_max(steps: u64, sort_every: u32) -> f64 {
    steps.clamp(1, u64::from(crate::plan::steps_per_sort(sort_every))) as f64
}

/// An f32's bits mapped to a `u32` whose unsigned order is the floats' order
/// (negatives flipped whole, positives with the sign bit set), so that
/// `atomicMax` on the GPU takes a maximum of floats; `!ordered(x)` takes a
/// minimum. Twin of `ordered` in `shaders/guard_skin.wgsl`.
pub fn ordered(x: f32) -> u32 {
    let b = x.to_bits();
    if b >> 31 == 1 {
        !b
    } else {
        b | 0x8000_0000
    }
}

/// The inverse of [`ordered`].
pub fn unordered(w: u32) -> f32 {
    f32::from_bits(if w >> 31 == 1 { w & 0x7fff_ffff } else { !w })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::dvec2;

    #[test]
    fn ordered_words_sort_as_their_floats() {
        let xs = [-3.5e3f32, -1.0, -1e-30, -0.0, 0.0, 1e-30, 0.25, 7.0e4];
        for w in xs.windows(2) {
            assert!(ordered(w[0]) <= ordered(w[1]), "{} {}", w[0], w[1]);
        }
        for x in xs {
            assert_eq!(unordered(ordered(x)).to_bits(), x.to_bits());
            assert!(ordered(x) != 0 && !ordered(x) != 0, "0 is kept for nothing");
        }
    }

    #[test]
    fn a_shear_passes_the_band_test_that_the_absolute_one_fails() {
        // Rows of height 1, d_x = 0.1 y: each band's d_x spans 0.15 (rows y and
        // y + 1, two particles each), while the top row has moved 1.95 from the bottom one.
        let mut s = Spread::new(20, 1.0);
        for row in 0..20 {
            for k in 0..2 {
                let y = row as f64 + 0.5 * k as f64;
                s.add(row, dvec2(0.1 * y - 1.0, 0.0), 1.0);
            }
        }
        assert!(s.moved2.sqrt() > 0.9, "the flow carried them far");
        let band = s.band_need(false);
        assert!((band - 0.15).abs() < 1e-12, "band {band}");
        assert!(s.holds(0.2, false) && !s.holds(0.14, false));
        // Periodic in y, the last and first rows make a band too: 1.95 apart.
        assert!(!s.holds(0.2, true));
        // Rows that hold nothing are passed over: the band is rows 3 and 7.
        let mut gap = Spread::new(10, 1.0);
        gap.add(3, dvec2(0.0, 0.0), 1.0);
        gap.add(7, dvec2(0.0, 0.05), 1.0);
        assert!((gap.band_need(false) - 0.05).abs() < 1e-12);
        // d_y spanning 0.3 over the rows but 0.1 in each band: twice the
        // band's (0.2) is less than the span.
        let mut rise = Spread::new(4, 1.0);
        for row in 0..4 {
            rise.add(row, dvec2(0.0, 0.1 * row as f64), 1.0);
        }
        assert!((rise.band_need(false) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_flow_at_one_speed_spreads_nothing_over_the_steps() {
        // Everything carried at 0.3 a step for 8 steps: the absolute test
        // needs 2 × 2.4, the band test nothing (d/τ is the same at each).
        let mut s = Spread::new(5, 8.0);
        for tau in 1..=8 {
            for row in 0..5 {
                s.add(row, dvec2(0.3 * tau as f64, 0.0), tau as f64);
            }
        }
        assert!((s.moved2.sqrt() - 2.4).abs() < 1e-12);
        assert!(s.band_need(false) < 1e-12 && s.holds(1e-9, true));
    }

    #[test]
    fn the_gpu_words_read_back_as_the_spread() {
        let mut s = Spread::new(3, 4.0);
        s.add(0, dvec2(-0.5, 0.25), 1.0);
        s.add(0, dvec2(0.75, -0.125), 2.0);
        s.add(2, dvec2(0.0, 1.5), 1.0);
        let mut words = vec![(s.moved2 as f32).to_bits()];
        for r in &s.rows {
            if r[0] > r[1] {
                words.extend([0; 4]);
            } else {
                words.extend([
                    !ordered(r[0] as f32),
                    ordered(r[1] as f32),
                    !ordered(r[2] as f32),
                    ordered(r[3] as f32),
                ]);
            }
        }
        assert_eq!(Spread::from_words(&words, 4.0), s);
    }
}
