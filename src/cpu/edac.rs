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
//! 2009), which stage `pressure` takes out of its pair pressures.

use super::grid::Neighbors;
use crate::params::Params;
use crate::physics::ETA2_OVER_H2;
use crate::state::{DVec2, Kind};
use rayon::prelude::*;

/// `ṗ` into `p_rate` and the neighbourhood mean pressure into `p_avg`
/// (walls: 0 and their own pressure).
#[allow(clippy::too_many_arguments)]
pub fn edac(
    nb: &Neighbors,
    pos: &[DVec2],
    vel: &[DVec2],
    rho: &[f64],
    p: &[f64],
    kind: &[u32],
    prm: &Params,
    p_rate: &mut [f64],
    p_avg: &mut [f64],
) {
    let wall = Kind::Wall as u32;
    let c2 = prm.c * prm.c;
    let eta2 = ETA2_OVER_H2 * prm.h * prm.h;
    let volume = |j: usize| prm.mass_of(kind[j]) / rho[j];
    p_rate
        .par_iter_mut()
        .zip(p_avg.par_iter_mut())
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, (rate, avg))| {
            if kind[i] == wall {
                (*rate, *avg) = (0.0, p[i]);
                return;
            }
            let vi2 = volume(i) * volume(i);
            let (mut div, mut lap, mut sum, mut count) = (0.0, 0.0, 0.0, 0.0);
            nb.for_each(i, pos, |q| {
                let j = q.j as usize;
                sum += p[j];
                count += 1.0;
                if j == i {
                    return;
                }
                let grad = q.dwdr / q.dist * q.r;
                div += prm.mass_of(kind[j]) / rho[j] * (vel[i] - vel[j]).dot(grad);
                let vj = volume(j);
                let eta = 2.0 * prm.pressure_diffusion * rho[i] * rho[j] / (rho[i] + rho[j]);
                lap += (vi2 + vj * vj) * eta * (p[i] - p[j]) * q.dwdr * q.dist / (q.dist * q.dist + eta2);
            });
            *rate = rho[i] * c2 * div + lap / prm.mass_of(kind[i]);
            *avg = sum / count;
        });
}
