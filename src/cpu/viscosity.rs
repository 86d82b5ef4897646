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

use super::grid::{third_law, Neighbors, Pair, PairTerm};
use crate::params::Params;
use crate::physics::ETA2_OVER_H2;
use crate::state::DVec2;
use crate::state::Kind;

/// One pair's viscous acceleration on `i` from `j`, given
/// `base = m_j (μ_i + μ_j) / (ρ_i ρ_j (r_ij² + 0.01h²))` (or that without
/// `m_j`, then per unit mass of `j`), `r_ij`, its length,
/// `dW/dr` and `v_ij` (ghost velocities for walls): Morris' form (eq. 2.15)
/// along `v_ij`, or the central form along `r_ij`.
#[inline]
pub fn pair_acceleration(
    base: f64,
    r: DVec2,
    dist: f64,
    dwdr: f64,
    vij: DVec2,
    central: bool,
) -> DVec2 {
    if central {
        // ∇_i W_ij = (dW/dr / r) r_ij
        let coef = 4.0 * base * (vij.x * r.x + vij.y * r.y) * dwdr / dist;
        coef * r
    } else {
        // r_ij · ∇_i W_ij = r dW/dr
        let coef = base * dist * dwdr;
        coef * vij
    }
}

/// Viscous acceleration of every moving particle (walls get zero). Each
/// pair once ([`Neighbors::sweep`]): `j`'s part is `i`'s with `m_i` for
/// `m_j` and the sign turned, as `v_ji = -v_ij` (and in the central form
/// `r_ji = -r_ij` twice).
pub fn viscosity(
    nb: &Neighbors,
    pos: &[DVec2],
    ghost_vel: &[DVec2],
    rho: &[f64],
    kind: &[u32],
    prm: &Params,
    acc: &mut [DVec2],
) {
    let eta2 = ETA2_OVER_H2 * prm.h * prm.h;
    // Mass and viscosity of each kind (indexed by the `Kind` value), looked
    // up per pair without a branch.
    let by_kind = [0u32, 1, 2, 3].map(|k| [prm.mass_of(k), prm.mu(k)]);
    let pair = MorrisPair {
        ghost_vel,
        rho,
        kind,
        by_kind,
        eta2,
        central: prm.viscosity_central,
    };
    acc.fill(DVec2::ZERO);
    nb.sweep(pos, acc, &pair);
}

/// What a pair's viscous term reads: the (ghost) velocities, densities and
/// kinds, the mass and viscosity of each kind, `0.01h²`, the form.
struct MorrisPair<'a> {
    ghost_vel: &'a [DVec2],
    rho: &'a [f64],
    kind: &'a [u32],
    by_kind: [[f64; 2]; 4],
    eta2: f64,
    central: bool,
}

impl PairTerm for MorrisPair<'_> {
    type Out = DVec2;
    /// The pair's parts on `i` and on `j` (none between walls).
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (DVec2, DVec2) {
        let wall = Kind::Wall as u32;
        let (wall_i, wall_j) = (self.kind[i] == wall, self.kind[j] == wall);
        if wall_i && wall_j {
            return (DVec2::ZERO, DVec2::ZERO);
        }
        let [m_i, mu_i] = self.by_kind[self.kind[i] as usize];
        let [m_j, mu_j] = self.by_kind[self.kind[j] as usize];
        let vij = self.ghost_vel[i] - self.ghost_vel[j];
        let common = (mu_i + mu_j) / (self.rho[i] * self.rho[j] * (q.r2() + self.eta2));
        let a = pair_acceleration(common, q.r, q.dist, q.dwdr, vij, self.central);
        third_law(a, m_i, m_j, wall_i, wall_j)
    }
}
