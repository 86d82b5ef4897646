//! Stage `viscosity`: Morris et al. (1997) viscous acceleration (eq. 2.15),
//! `Π_i = Σ_j m_j (μ_i + μ_j) (r_ij·∇_i W_ij) / (ρ_i ρ_j (r_ij² + 0.01h²)) v_ij`.
//! Walls enter with their ghost velocity (no slip).

use super::grid::Neighbors;
use crate::params::Params;
use crate::physics::ETA2_OVER_H2;
use crate::state::Kind;
use rayon::prelude::*;

/// Viscous acceleration of every moving particle (walls get zero).
pub fn viscosity(
    nb: &Neighbors,
    pos: &[[f64; 2]],
    ghost_vel: &[[f64; 2]],
    rho: &[f64],
    kind: &[u32],
    prm: &Params,
    acc: &mut [[f64; 2]],
) {
    let eta2 = ETA2_OVER_H2 * prm.h * prm.h;
    acc.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, a)| {
            *a = [0.0, 0.0];
            if kind[i] == Kind::Wall as u32 {
                return;
            }
            let mu_i = prm.mu(kind[i]);
            let vi = ghost_vel[i];
            let mut s = [0.0, 0.0];
            nb.for_each(i, pos, |q| {
                let r2 = q.r2();
                if r2 == 0.0 {
                    return;
                }
                let j = q.j as usize;
                // r_ij · ∇_i W_ij = r dW/dr
                let coef = prm.mass_of(kind[j]) * (mu_i + prm.mu(kind[j])) * r2.sqrt() * q.dwdr
                    / (rho[i] * rho[j] * (r2 + eta2));
                s[0] += coef * (vi[0] - ghost_vel[j][0]);
                s[1] += coef * (vi[1] - ghost_vel[j][1]);
            });
            *a = s;
        });
}
