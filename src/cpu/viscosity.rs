//! Stage `viscosity`: Morris et al. (1997) viscous acceleration (eq. 2.15),
//! `Π_i = Σ_j m_j (μ_i + μ_j) (r_ij·∇_i W_ij) / (ρ_i ρ_j (r_ij² + 0.01h²)) v_ij`.
//! Walls enter with their ghost velocity (no slip).
//!
//! `fluid.viscosity_form = "central"` takes the pair force along `r_ij`
//! instead, `(d+2) m_j (μ_i + μ_j) (v_ij·r_ij) ∇_i W_ij / (ρ_i ρ_j (r_ij² + 0.01h²))`
//! with `d = 2` (Monaghan 1997; Cleary 1998; `2(d+2)` with the harmonic mean
//! of the viscosities): its continuum limit is `μ/ρ (∇²v + 2∇(∇·v))`, for
//! incompressible flow the same `∇²v`, but pairs exert no torque, so angular
//! momentum is conserved.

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
    // Mass and viscosity of each kind (indexed by the `Kind` value), looked
    // up per pair without a branch: the same numbers, so the same bits.
    let by_kind = [0u32, 1, 2, 3].map(|k| [prm.mass_of(k), prm.mu(k)]);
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
                let vij = [vi[0] - ghost_vel[j][0], vi[1] - ghost_vel[j][1]];
                let [m_j, mu_j] = by_kind[kind[j] as usize];
                let base = m_j * (mu_i + mu_j) / (rho[i] * rho[j] * (r2 + eta2));
                if prm.viscosity_central {
                    // ∇_i W_ij = (dW/dr / r) r_ij
                    let coef =
                        4.0 * base * (vij[0] * q.r[0] + vij[1] * q.r[1]) * q.dwdr / r2.sqrt();
                    s[0] += coef * q.r[0];
                    s[1] += coef * q.r[1];
                } else {
                    // r_ij · ∇_i W_ij = r dW/dr
                    let coef = base * r2.sqrt() * q.dwdr;
                    s[0] += coef * vij[0];
                    s[1] += coef * vij[1];
                }
            });
            *a = s;
        });
}
