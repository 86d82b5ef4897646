//! Stage `pressure`: pressure acceleration (eq. 2.14) with Monaghan's (2000)
//! artificial stress against the tensile instability (eq. 2.17):
//! `a_i = -Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + R_ij f_ij⁴) ∇_i W_ij`,
//! `f_ij = W(r_ij)/W(dx)`, `R_i = ε |p_i| / ρ_i²` where `p_i < 0`, and
//! `R_i = ε₊ p_i / ρ_i²` where `p_i > 0` (0 in the paper's scheme).

use super::grid::{third_law, Neighbors};
use crate::params::Params;
use crate::state::DVec2;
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

/// The artificial stress's part of a pair term, `R_ij f_ij⁴` (eq. 2.17), from
/// each side's `R` and `W_ij`; zero where the scheme has none.
#[inline]
pub fn artificial_term(ri: f64, rj: f64, w: f64, prm: &Params) -> f64 {
    let f = w * prm.inv_w_dx;
    let f2 = f * f;
    (ri + rj) * f2 * f2
}

/// The pair term `p_i/ρ_i² + p_j/ρ_j² + R_ij f_ij⁴` (eqs. 2.14, 2.17) from
/// each side's `p/ρ²` and `R` (`pi`, `ri`; `pj`, `rj`) and `W_ij`.
#[inline]
pub fn pair_term(pi: f64, ri: f64, pj: f64, rj: f64, w: f64, prm: &Params) -> f64 {
    let mut term = pi + pj;
    if has_artificial_stress(prm) {
        term += artificial_term(ri, rj, w, prm);
    }
    term
}

/// Whether the scheme has an artificial stress term (ε or ε₊ non-zero).
#[inline]
pub fn has_artificial_stress(prm: &Params) -> bool {
    prm.epsilon > 0.0 || prm.epsilon_positive > 0.0
}

/// Pressure acceleration of every moving particle (walls get zero). Each
/// pair once ([`Neighbors::sweep`]): the pair term is symmetric and
/// `∇_j W_ji = -∇_i W_ij`, so `j`'s part is `i`'s with `m_i` for `m_j` and
/// the sign turned. Bonded exclusion (`fluid.bond_exclusion`) is symmetric
/// too: ring neighbours are each other's.
#[allow(clippy::too_many_arguments)]
pub fn pressure(
    nb: &Neighbors,
    pos: &[DVec2],
    rho: &[f64],
    p: &[f64],
    kind: &[u32],
    id: &[u32],
    bonds: &[[u32; 4]],
    prm: &Params,
    acc: &mut [DVec2],
) {
    let (mem, wall) = (Kind::Membrane as u32, Kind::Wall as u32);
    // Each particle's `p/ρ²` and `R`, once per particle instead of once per pair.
    let (pr, ar): (Vec<f64>, Vec<f64>) = p
        .par_iter()
        .zip(rho)
        .map(|(&pj, &rhoj)| (pj / (rhoj * rhoj), artificial_r(pj, rhoj, prm)))
        .unzip();
    let mass = [0u32, 1, 2, 3].map(|k| prm.mass_of(k));
    let bonded = |i: usize, j: usize| {
        kind[i] == mem
            && kind[j] == mem
            && bonds
                .get(id[i] as usize)
                .is_some_and(|b| b.contains(&id[j]))
    };
    acc.fill(DVec2::ZERO);
    nb.sweep(
        pos,
        acc,
        |_, _| DVec2::ZERO,
        |i, j, q| {
            let (wall_i, wall_j) = (kind[i] == wall, kind[j] == wall);
            if (wall_i && wall_j) || bonded(i, j) {
                return (DVec2::ZERO, DVec2::ZERO);
            }
            let term = pair_term(pr[i], ar[i], pr[j], ar[j], q.w, prm);
            let g = term * q.dwdr / q.dist;
            let a = -(g * q.r);
            let (m_i, m_j) = (mass[kind[i] as usize], mass[kind[j] as usize]);
            third_law(a, m_i, m_j, wall_i, wall_j)
        },
    );
}
