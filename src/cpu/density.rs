//! Stage `density`: density summation `ρ_i = Σ_j m_j W_ij` over fluid,
//! membrane and wall neighbours (eq. 2.16). Wall densities are left to
//! `wall_pressure`.

use super::grid::{CellRanges, Grid};
use crate::params::Params;
use crate::physics::kernel_w;
use crate::state::Kind;
use rayon::prelude::*;

/// Density of every moving particle, in place.
pub fn density(
    grid: &Grid,
    ranges: &CellRanges,
    pos: &[[f64; 2]],
    kind: &[u32],
    prm: &Params,
    rho: &mut [f64],
) {
    rho.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, rho_i)| {
            if kind[i] == Kind::Wall as u32 {
                return;
            }
            let mut sum = 0.0;
            grid.for_each_neighbor(pos[i], pos, ranges, prm.support2, |j, _, r2| {
                sum += prm.mass_of(kind[j]) * kernel_w(r2.sqrt(), prm.h);
            });
            *rho_i = sum;
        });
}
