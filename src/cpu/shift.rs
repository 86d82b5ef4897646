//! Stage `shift`: particle shifting, which the paper's scheme does not have
//! (on only when a scene sets `fluid.shifting`). Each fluid particle moves
//! down the gradient of the particle concentration `C_i = Σ_j (m_j/ρ_j) W_ij`,
//! `δr_i = -A h U Δt ∇C_i` (Lind et al. 2012; the δ+SPH form of Sun et al.
//! 2017 is this with A = 4), U the flow's largest velocity. It evens out the
//! particle arrangement that shear disorders, whose pressure noise brakes a
//! turning ring (docs/cell.md, "The exact answers"). Membrane nodes and
//! walls are material and do not shift, and with `fluid.shift_near_membrane
//! = false` neither does a fluid particle with a membrane node within `2h`.
//! Evaluated at r̃ with its densities
//! and added to the corrector's positions (eq. 2.18).
//!
//! Velocities are left as they are unless `fluid.shift_velocity` is set. Then
//! a shifted particle takes the velocity of the flow at its new place to
//! first order, `δv_i = (∇ṽ)_i δr_i` (Xu et al. 2009; Lind et al. 2012), with
//! the gradient `(∇v)_i = G_i M_i⁻¹`, `G_i = Σ_j V_j (v_j - v_i) ⊗ ∇_i W_ij`,
//! `M_i = Σ_j V_j (r_j - r_i) ⊗ ∇_i W_ij`, `V_j = m_j/ρ_j`, over the fluid and
//! membrane neighbours (walls carry the wall's velocity, not the flow's
//! extension): `M⁻¹` makes it exact for any linear field, however disordered
//! or one-sided the neighbourhood. `δv_i` enters the corrector as an
//! acceleration `δv_i/Δt` added to `a_i`, so `v = ṽ + Δt a^p + δv`.

use super::grid::Neighbors;
use crate::params::Params;
use crate::state::Kind;
use crate::state::{dvec2, DVec2};
use rayon::prelude::*;

/// `δv = G M⁻¹ δr` from the sums `g = [G_xx, G_xy, G_yx, G_yy]` (row: the
/// velocity component, column: the gradient's) and `m = [M_xx, M_xy, M_yy]`
/// (symmetric); zero where `M` is singular (fewer than two directions).
#[inline]
pub fn velocity_correction(g: [f64; 4], m: [f64; 3], dr: DVec2) -> DVec2 {
    let det = m[0] * m[2] - m[1] * m[1];
    let invertible = det > 1e-6 * (m[0] * m[0] + m[2] * m[2]);
    if !invertible {
        return DVec2::ZERO;
    }
    // J = G M⁻¹, M⁻¹ = [m_yy, -m_xy; -m_xy, m_xx] / det.
    let inv = [m[2] / det, -m[1] / det, m[0] / det];
    let j = [
        g[0] * inv[0] + g[1] * inv[1],
        g[0] * inv[1] + g[1] * inv[2],
        g[2] * inv[0] + g[3] * inv[1],
        g[2] * inv[1] + g[3] * inv[2],
    ];
    dvec2(j[0] * dr[0] + j[1] * dr[1], j[2] * dr[0] + j[3] * dr[1])
}

/// The shift `δr_i` of every particle over a step `dt` (zero for membrane and
/// walls); with `prm.shift_velocity`, `δv_i/dt` is added to `acc` (`vel` is
/// ṽ at r̃).
#[allow(clippy::too_many_arguments)]
pub fn shift(
    nb: &Neighbors,
    pos: &[DVec2],
    vel: &[DVec2],
    rho: &[f64],
    kind: &[u32],
    prm: &Params,
    dt: f64,
    out: &mut [DVec2],
    acc: &mut [DVec2],
) {
    let fluid = |k: u32| k == Kind::Plasma as u32 || k == Kind::Cytoplasm as u32;
    out.par_iter_mut()
        .zip(acc.par_iter_mut())
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, (d, a))| {
            *d = DVec2::ZERO;
            if !fluid(kind[i]) {
                return;
            }
            // ∇C_i = Σ_j (m_j/ρ_j) ∇_i W_ij; G_i and M_i as above.
            let mut gc = DVec2::ZERO;
            let mut membrane = false;
            let (mut gv, mut m) = ([0.0; 4], [0.0; 3]);
            nb.for_each(i, pos, |q| {
                let r2 = q.r2();
                if r2 == 0.0 {
                    return;
                }
                let j = q.j as usize;
                membrane |= kind[j] == Kind::Membrane as u32;
                let f = prm.mass_of(kind[j]) / rho[j] * q.dwdr / r2.sqrt();
                gc += f * q.r;
                if prm.shift_velocity && kind[j] != Kind::Wall as u32 {
                    // V_j ∇_i W_ij = f r_ij; r_j - r_i = -r_ij.
                    let dv = [vel[j][0] - vel[i][0], vel[j][1] - vel[i][1]];
                    let w = [f * q.r[0], f * q.r[1]];
                    gv[0] += dv[0] * w[0];
                    gv[1] += dv[0] * w[1];
                    gv[2] += dv[1] * w[0];
                    gv[3] += dv[1] * w[1];
                    m[0] -= q.r[0] * w[0];
                    m[1] -= q.r[0] * w[1];
                    m[2] -= q.r[1] * w[1];
                }
            });
            if membrane && !prm.shift_near_membrane {
                return;
            }
            let s = -prm.shift_rate * dt;
            *d = s * gc;
            if prm.shift_velocity {
                let dv = velocity_correction(gv, m, *d);
                a[0] += dv[0] / dt;
                a[1] += dv[1] / dt;
            }
        });
}
