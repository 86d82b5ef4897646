//! Stage `density`: density summation `ρ_i = Σ_j m_j W_ij` over fluid,
//! membrane and wall neighbours (eq. 2.16). Wall densities are left to
//! `wall_pressure`.

use super::grid::Neighbors;
use crate::params::Params;
use crate::state::Kind;
use rayon::prelude::*;

/// Density of every moving particle, in place.
pub fn density(nb: &Neighbors, pos: &[[f64; 2]], kind: &[u32], prm: &Params, rho: &mut [f64]) {
    // Mass of each kind (indexed by the `Kind` value), looked up per pair
    // without a branch.
    let mass = [0u32, 1, 2, 3].map(|k| prm.mass_of(k));
    let m = |i: usize| mass[kind[i] as usize];
    let mut sum = vec![[0.0]; rho.len()];
    nb.sweep(
        pos,
        &mut sum,
        |i, q| [m(i) * q.w],
        |i, j, q| ([m(j) * q.w], [m(i) * q.w]),
    );
    rho.par_iter_mut()
        .zip(&sum)
        .zip(kind)
        .for_each(|((rho_i, s), &k)| {
            if k != Kind::Wall as u32 {
                *rho_i = s[0];
            }
        });
}
