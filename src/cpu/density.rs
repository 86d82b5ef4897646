//! Stage `density`: density summation `ρ_i = Σ_j m_j W_ij` over fluid,
//! membrane and wall neighbours (eq. 2.16). Wall densities are left to
//! `wall_pressure`.

use super::grid::Neighbors;
use crate::params::Params;
use crate::state::Kind;
use rayon::prelude::*;

/// Density of every moving particle, in place.
pub fn density(nb: &Neighbors, pos: &[[f64; 2]], kind: &[u32], prm: &Params, rho: &mut [f64]) {
    rho.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, rho_i)| {
            if kind[i] == Kind::Wall as u32 {
                return;
            }
            let mut sum = 0.0;
            nb.for_each(i, pos, |q| {
                sum += prm.mass_of(kind[q.j as usize]) * q.w;
            });
            *rho_i = sum;
        });
}
