//! Stage `density`: density summation `ρ_i = Σ_j m_j W_ij` over fluid,
//! membrane and wall neighbours (eq. 2.16). Wall densities are left to
//! `wall_pressure`.

use super::grid::Neighbors;
use crate::params::Params;
use crate::state::DVec2;
use crate::state::Kind;
use rayon::prelude::*;

/// Density of every moving particle, in place (walls keep theirs, which
/// `wall_pressure` sets).
pub fn density(nb: &Neighbors, pos: &[DVec2], kind: &[u32], prm: &Params, rho: &mut [f64]) {
    let wall = Kind::Wall as u32;
    // Mass of each kind (indexed by the `Kind` value), looked up per pair
    // without a branch.
    let mass = [0u32, 1, 2, 3].map(|k| prm.mass_of(k));
    let m = |i: usize| mass[kind[i] as usize];
    // A wall's part is zero, so its density is left as it was.
    let part = |i: usize, on: usize, w: f64| if kind[on] == wall { 0.0 } else { m(i) * w };
    rho.par_iter_mut().zip(kind).for_each(|(rho_i, &k)| {
        if k != wall {
            *rho_i = 0.0;
        }
    });
    nb.sweep(
        pos,
        rho,
        |i, q| part(i, i, q.w),
        |i, j, q| (part(j, i, q.w), part(i, j, q.w)),
    );
}
