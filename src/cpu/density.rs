//! Stage `density`: density summation `ρ_i = Σ_j m_j W_ij` over fluid,
//! membrane and wall neighbours (eq. 2.16). Wall densities are left to
//! `wall_pressure`.

use super::grid::{Neighbors, Pair, PairTerm};
use crate::params::Params;
use crate::state::DVec2;
use crate::state::Kind;
use rayon::prelude::*;

/// Density of every moving particle, in place (walls keep theirs, which
/// `wall_pressure` sets).
pub fn density(nb: &Neighbors, pos: &[DVec2], kind: &[u32], prm: &Params, rho: &mut [f64]) {
    let wall = Kind::Wall as u32;
    rho.par_iter_mut().zip(kind).for_each(|(rho_i, &k)| {
        if k != wall {
            *rho_i = 0.0;
        }
    });
    let term = Summation {
        kind,
        mass: [0u32, 1, 2, 3].map(|k| prm.mass_of(k)),
    };
    nb.sweep(pos, rho, &term);
}

/// What a pair's part of the sum reads: the kinds and the mass of each kind
/// (indexed by the `Kind` value, looked up per pair without a branch).
struct Summation<'a> {
    kind: &'a [u32],
    mass: [f64; 4],
}

impl Summation<'_> {
    /// `m_from W` on particle `on`; zero on a wall, whose density is left
    /// as it was.
    #[inline(always)]
    fn part(&self, from: usize, on: usize, w: f64) -> f64 {
        if self.kind[on] == Kind::Wall as u32 {
            0.0
        } else {
            self.mass[self.kind[from] as usize] * w
        }
    }
}

impl PairTerm for Summation<'_> {
    type Out = f64;
    #[inline(always)]
    fn self_part(&self, i: usize, q: &Pair) -> f64 {
        self.part(i, i, q.w)
    }
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (f64, f64) {
        (self.part(j, i, q.w), self.part(i, j, q.w))
    }
}
