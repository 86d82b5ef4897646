//! Stage `continuity`: the δ-SPH density (Antuono et al. 2010; Marrone et
//! al. 2011), evolved by the continuity equation with a diffusive term in
//! place of the summation (`fluid.scheme = "delta-sph"`),
//! `dρ_i/dt = Σ_j m_j v_ij·∇_i W_ij + δ h c Σ_j ψ_ij·∇_i W_ij m_j/ρ_j`,
//! `ψ_ij = 2 (ρ_j - ρ_i) r_ji/|r_ij|²` (Molteni & Colagrossi 2009's form,
//! which needs no hydrostatic correction in these scenes without gravity).
//! The diffusion acts between particles of one kind only (walls never), so
//! that it does not carry a cell's pressure jump across its membrane. Walls
//! enter the divergence with their own velocity; their density is left to
//! `wall_pressure`.

use super::grid::{Neighbors, Pair, PairTerm};
use crate::params::Params;
use crate::state::{DVec2, Kind};
use rayon::prelude::*;

/// `ρ_i = ρ_i(t) + Δt dρ_i/dt` of every moving particle, the rate taken at
/// the positions `pos` with the velocities `vel` and the densities `start`
/// (`ρ(t)`); `rate` is the stage's memory for `dρ/dt`. The step calls it
/// twice (docs/schemes.md): at `r̃` with `ṽ` for the pressure (stage
/// `continuity`), and after the corrector at `r(t + Δt)` with each
/// particle's mean velocity over the step, `(r(t + Δt) - r(t))/Δt`, for
/// `ρ(t + Δt)` (stage `continuity_step`), so that the density follows the
/// positions the step takes.
#[allow(clippy::too_many_arguments)]
pub fn continuity(
    nb: &Neighbors,
    pos: &[DVec2],
    vel: &[DVec2],
    kind: &[u32],
    prm: &Params,
    dt: f64,
    rate: &mut Vec<f64>,
    start: &[f64],
    rho: &mut [f64],
) {
    rate.clear();
    rate.resize(rho.len(), 0.0);
    let term = Continuity {
        vel,
        rho: start,
        kind,
        mass: [0u32, 1, 2, 3].map(|k| prm.mass_of(k)),
        diffusion: 2.0 * prm.density_diffusion * prm.h * prm.c,
    };
    nb.sweep(pos, rate, &term);
    rho.par_iter_mut()
        .zip(start.par_iter().zip(rate.par_iter()))
        .zip(kind.par_iter())
        .for_each(|((r, (&r0, &d)), &k)| {
            if k != Kind::Wall as u32 {
                *r = r0 + dt * d;
            }
        });
}

/// What a pair's part of `dρ/dt` reads.
struct Continuity<'a> {
    vel: &'a [DVec2],
    rho: &'a [f64],
    kind: &'a [u32],
    mass: [f64; 4],
    /// `2 δ h c`.
    diffusion: f64,
}

impl PairTerm for Continuity<'_> {
    type Out = f64;
    /// The pair's parts on `i` and on `j` (none on a wall).
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (f64, f64) {
        let wall = Kind::Wall as u32;
        let (k_i, k_j) = (self.kind[i], self.kind[j]);
        let (m_i, m_j) = (self.mass[k_i as usize], self.mass[k_j as usize]);
        // F = -dW/dr / r ≥ 0, so ∇_i W_ij = -F r_ij.
        let f = -q.dwdr / q.dist;
        let vij = self.vel[i] - self.vel[j];
        // v_ij · ∇_i W_ij, the same for j (both signs turn).
        let div = -f * (vij.x * q.r.x + vij.y * q.r.y);
        let (mut on_i, mut on_j) = (m_j * div, m_i * div);
        if k_i == k_j && k_i != wall {
            // ψ_ij·∇_i W_ij = 2 (ρ_j - ρ_i) F.
            let d = self.diffusion * (self.rho[j] - self.rho[i]) * f;
            on_i += d * m_j / self.rho[j];
            on_j -= d * m_i / self.rho[i];
        }
        (
            if k_i == wall { 0.0 } else { on_i },
            if k_j == wall { 0.0 } else { on_j },
        )
    }
}
