//! Stage `pressure`: pressure acceleration (eq. 2.14) with Monaghan's (2000)
//! artificial stress against the tensile instability (eq. 2.17):
//! `a_i = -Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + R_ij f_ij⁴) ∇_i W_ij`,
//! `f_ij = W(r_ij)/W(dx)`, `R_i = ε |p_i| / ρ_i²` where `p_i < 0`, and
//! `R_i = ε₊ p_i / ρ_i²` where `p_i > 0` (0 in the paper's scheme).

use super::grid::Neighbors;
use crate::params::Params;
use crate::state::Kind;
use rayon::prelude::*;

/// `R_i` of the artificial stress (eq. 2.17 and the positive-pressure term).
#[inline]
pub fn artificial_r(p: f64, rho: f64, prm: &Params) -> f64 {
    if p < 0.0 {
        prm.epsilon * (-p) / (rho * rho)
    } else {
        prm.epsilon_positive * p / (rho * rho)
    }
}

/// The pair term `p_i/ρ_i² + p_j/ρ_j² + R_ij f_ij⁴` (eqs. 2.14, 2.17) from
/// particle i's `pi = p_i/ρ_i²` and `ri = R_i`, neighbour j's pressure and
/// density, and `W_ij`.
#[inline]
pub fn pair_term(pi: f64, ri: f64, pj: f64, rhoj: f64, w: f64, prm: &Params) -> f64 {
    let mut term = pi + pj / (rhoj * rhoj);
    if prm.epsilon > 0.0 || prm.epsilon_positive > 0.0 {
        let f = w / prm.w_dx;
        let f2 = f * f;
        term += (ri + artificial_r(pj, rhoj, prm)) * f2 * f2;
    }
    term
}

/// Pressure acceleration of every moving particle (walls get zero).
#[allow(clippy::too_many_arguments)]
pub fn pressure(
    nb: &Neighbors,
    pos: &[[f64; 2]],
    rho: &[f64],
    p: &[f64],
    kind: &[u32],
    id: &[u32],
    bonds: &[[u32; 4]],
    prm: &Params,
    acc: &mut [[f64; 2]],
) {
    let mem = Kind::Membrane as u32;
    acc.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, a)| {
            *a = [0.0, 0.0];
            if kind[i] == Kind::Wall as u32 {
                return;
            }
            let pi = p[i] / (rho[i] * rho[i]);
            let ri = artificial_r(p[i], rho[i], prm);
            let mut s = [0.0, 0.0];
            let bonded = if kind[i] == mem {
                bonds.get(id[i] as usize)
            } else {
                None
            };
            nb.for_each(i, pos, |q| {
                let r2 = q.r2();
                if r2 == 0.0 {
                    return;
                }
                let j = q.j as usize;
                if let Some(b) = bonded {
                    if kind[j] == mem && b.contains(&id[j]) {
                        return;
                    }
                }
                let term = pair_term(pi, ri, p[j], rho[j], q.w, prm);
                let g = prm.mass_of(kind[j]) * term * q.dwdr / r2.sqrt();
                s[0] -= g * q.r[0];
                s[1] -= g * q.r[1];
            });
            *a = s;
        });
}
