//! Stage `edac`: the pressure of the EDAC scheme (Ramachandran & Puri 2019;
//! `fluid.scheme = "edac"`), which the paper's scheme does not have. In place
//! of the EOS the pressure is evolved by the entropically damped artificial
//! compressibility equation, `dp/dt = -ρ c² ∇·v + ν_p ∇²p`:
//! `ṗ_i = Σ_j (ρ_i/ρ_j) c² m_j v_ij·∇_i W_ij
//!      + (1/m_i) Σ_j (V_i² + V_j²) η_ij (p_i - p_j) (r_ij·∇_i W_ij)/(r² + η²)`,
//! `η_ij = 2 ν_p ρ_i ρ_j/(ρ_i + ρ_j)`, `ν_p = α h c / 8`, `V = m/ρ`, over
//! every neighbour (walls with their own velocity and the pressure their
//! model gave them). The midpoint step (`predict`, `correct`) integrates
//! `ṗ` as it does the accelerations; walls get `ṗ = 0`. The same pass takes
//! each particle's neighbourhood mean pressure (Basa, Quinlan & Lastiwka
//! 2009), which stage `pressure` takes out of its pair pressures. By
//! default (`fluid.pressure_diffusion_across = false`) the diffusion term
//! skips pairs of unlike kinds but for walls, so that it does not carry a
//! cell's pressure excess across its membrane, which the membrane's tension
//! holds; `true` diffuses over every neighbour, as Ramachandran & Puri do.
//! With `fluid.edac_relaxation = τ` each cytoplasm particle's rate takes
//! `(c² (ρ_i - ρ0) - p_i)/τ` too, a pull to the linear EOS of its summed
//! density: EDAC's pressure follows the discrete divergence of `v`, whose
//! sum over a cell is not the change of the area its membrane encloses,
//! so without the pull a cell's cytoplasm drifts in volume.

use super::grid::{Neighbors, Pair, PairTerm};
use super::Scratch;
use crate::params::Params;
use crate::physics::ETA2_OVER_H2;
use crate::state::{DVec2, Kind};
use glam::{dvec3, DVec3};
use rayon::prelude::*;

/// `ṗ` into `p_rate` and the neighbourhood mean pressure into `p_avg`
/// (walls: 0 and their own pressure). Each pair once
/// ([`Neighbors::sweep`]): `v_ji·∇_j W_ji = v_ij·∇_i W_ij`, and the
/// diffusion's pair term changes sign with `p_i - p_j`. `scratch`: memory
/// for each particle's `V²` and sums.
#[allow(clippy::too_many_arguments)]
pub fn edac(
    nb: &Neighbors,
    pos: &[DVec2],
    vel: &[DVec2],
    rho: &[f64],
    p: &[f64],
    kind: &[u32],
    prm: &Params,
    scratch: &mut Scratch,
    p_rate: &mut [f64],
    p_avg: &mut [f64],
) {
    let wall = Kind::Wall as u32;
    super::volumes_squared(&mut scratch.v2, rho, kind, prm);
    let term = EdacPair {
        vel,
        rho,
        p,
        kind,
        v2: &scratch.v2,
        mass: [0u32, 1, 2, 3].map(|k| prm.mass_of(k)),
        c2: prm.c * prm.c,
        eta2: ETA2_OVER_H2 * prm.h * prm.h,
        alpha: prm.pressure_diffusion,
        across: prm.pressure_diffusion_across,
    };
    // The cytoplasm's pull to the linear EOS of its summed density
    // (`fluid.edac_relaxation`), none elsewhere.
    let c2 = prm.c * prm.c;
    let pull = |i: usize| {
        if prm.edac_relaxation_rate > 0.0 && kind[i] == Kind::Cytoplasm as u32 {
            prm.edac_relaxation_rate * (c2 * (rho[i] - prm.rho0) - p[i])
        } else {
            0.0
        }
    };
    // Per particle: (ṗ, Σ p_j, count) over its neighbours and itself.
    let sums = &mut scratch.sums;
    sums.clear();
    sums.resize(rho.len(), DVec3::ZERO);
    nb.sweep(pos, sums, &term);
    p_rate
        .par_iter_mut()
        .zip(p_avg.par_iter_mut())
        .enumerate()
        .for_each(|(i, (rate, avg))| {
            (*rate, *avg) = if kind[i] == wall {
                (0.0, p[i])
            } else {
                (sums[i].x + pull(i), sums[i].y / sums[i].z)
            };
        });
}

/// What a pair's part of `ṗ` and of the mean pressure reads: velocities,
/// densities, pressures, kinds, `V²`, the mass of each kind, `c²`, `0.01h²`,
/// the diffusion's `α` and whether it crosses kinds.
struct EdacPair<'a> {
    vel: &'a [DVec2],
    rho: &'a [f64],
    p: &'a [f64],
    kind: &'a [u32],
    v2: &'a [f64],
    mass: [f64; 4],
    c2: f64,
    eta2: f64,
    alpha: f64,
    across: bool,
}

impl PairTerm for EdacPair<'_> {
    type Out = DVec3;
    #[inline(always)]
    fn self_part(&self, i: usize, _q: &Pair) -> DVec3 {
        dvec3(0.0, self.p[i], 1.0)
    }
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (DVec3, DVec3) {
        let (rho, p, kind, v2) = (self.rho, self.p, self.kind, self.v2);
        let wall = Kind::Wall as u32;
        let m = |k: usize| self.mass[kind[k] as usize];
        let grad = q.dwdr / q.dist * q.r;
        let flow = self.c2 * (self.vel[i] - self.vel[j]).dot(grad);
        let eta = 2.0 * self.alpha * rho[i] * rho[j] / (rho[i] + rho[j]);
        let like = kind[i] == kind[j] || kind[i] == wall || kind[j] == wall;
        let lap = if self.across || like {
            (v2[i] + v2[j]) * eta * (p[i] - p[j]) * q.dwdr * q.dist / (q.dist * q.dist + self.eta2)
        } else {
            0.0
        };
        let on_i = rho[i] / rho[j] * m(j) * flow + lap / m(i);
        let on_j = rho[j] / rho[i] * m(i) * flow - lap / m(j);
        (dvec3(on_i, p[j], 1.0), dvec3(on_j, p[i], 1.0))
    }
}
