//! Stage `shift`: particle shifting, which the paper's scheme does not have
//! (on only when a scene sets `fluid.shifting`). Each fluid particle moves
//! down the gradient of the particle concentration `C_i = Σ_j (m_j/ρ_j) W_ij`,
//! `δr_i = -A h U Δt ∇C_i` (Lind et al. 2012; the δ+SPH form of Sun et al.
//! 2017 is this with A = 4), U the flow's largest velocity. It evens out the
//! particle arrangement that shear disorders, whose pressure noise brakes a
//! turning ring (README, "The cell"). Membrane nodes and walls are material
//! and do not shift. Evaluated at r̃ with its densities and added to the
//! corrector's positions (eq. 2.18); velocities are left as they are.

use super::grid::Neighbors;
use crate::params::Params;
use crate::state::Kind;
use rayon::prelude::*;

/// The shift `δr_i` of every particle over a step `dt` (zero for membrane and walls).
pub fn shift(
    nb: &Neighbors,
    pos: &[[f64; 2]],
    rho: &[f64],
    kind: &[u32],
    prm: &Params,
    dt: f64,
    out: &mut [[f64; 2]],
) {
    let fluid = |k: u32| k == Kind::Plasma as u32 || k == Kind::Cytoplasm as u32;
    out.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, d)| {
            *d = [0.0, 0.0];
            if !fluid(kind[i]) {
                return;
            }
            // ∇C_i = Σ_j (m_j/ρ_j) ∇_i W_ij.
            let mut g = [0.0, 0.0];
            nb.for_each(i, pos, |q| {
                let r2 = q.r2();
                if r2 == 0.0 {
                    return;
                }
                let j = q.j as usize;
                let f = prm.mass_of(kind[j]) / rho[j] * q.dwdr / r2.sqrt();
                g[0] += f * q.r[0];
                g[1] += f * q.r[1];
            });
            let s = -prm.shift_rate * dt;
            *d = [s * g[0], s * g[1]];
        });
}
