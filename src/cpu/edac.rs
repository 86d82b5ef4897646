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

use super::grid::Neighbors;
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
    let c2 = prm.c * prm.c;
    let eta2 = ETA2_OVER_H2 * prm.h * prm.h;
    let mass = [0u32, 1, 2, 3].map(|k| prm.mass_of(k));
    let m = |i: usize| mass[kind[i] as usize];
    super::volumes_squared(&mut scratch.v2, rho, kind, prm);
    let (v2, sums) = (&scratch.v2, &mut scratch.sums);
    // Per particle: (ṗ, Σ p_j, count) over its neighbours and itself.
    sums.clear();
    sums.resize(rho.len(), DVec3::ZERO);
    nb.sweep(
        pos,
        sums,
        |i, _| dvec3(0.0, p[i], 1.0),
        |i, j, q| {
            let grad = q.dwdr / q.dist * q.r;
            let flow = c2 * (vel[i] - vel[j]).dot(grad);
            let eta = 2.0 * prm.pressure_diffusion * rho[i] * rho[j] / (rho[i] + rho[j]);
            let like = kind[i] == kind[j] || kind[i] == wall || kind[j] == wall;
            let lap = if prm.pressure_diffusion_across || like {
                (v2[i] + v2[j]) * eta * (p[i] - p[j]) * q.dwdr * q.dist / (q.dist * q.dist + eta2)
            } else {
                0.0
            };
            let on_i = rho[i] / rho[j] * m(j) * flow + lap / m(i);
            let on_j = rho[j] / rho[i] * m(i) * flow - lap / m(j);
            (dvec3(on_i, p[j], 1.0), dvec3(on_j, p[i], 1.0))
        },
    );
    p_rate
        .par_iter_mut()
        .zip(p_avg.par_iter_mut())
        .enumerate()
        .for_each(|(i, (rate, avg))| {
            (*rate, *avg) = if kind[i] == wall {
                (0.0, p[i])
            } else {
                (sums[i].x, sums[i].y / sums[i].z)
            };
        });
}
