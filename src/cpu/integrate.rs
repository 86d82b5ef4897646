//! Stages `predict` and `correct`: the paper's two-step explicit scheme (§2.4
//! as corrected in docs/physics.md §3). Walls move rigidly with their velocity.
//! Positions are not wrapped into the periodic box here but by the next sort
//! (`grid::wrap_all`): between sorts a particle must stay next to the cell it
//! was sorted into, also across a seam.

use crate::state::Kind;
use crate::state::{dvec2, DVec2};
use rayon::prelude::*;

/// Predictor: `ṽ = v + Δt a`, `r̃ = r + Δt ṽ` (walls: `r̃ = r + Δt v_w`), in place.
pub fn predict(kind: &[u32], acc: &[DVec2], dt: f64, pos: &mut [DVec2], vel: &mut [DVec2]) {
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .enumerate()
        .for_each(|(i, (r, v))| {
            if kind[i] != Kind::Wall as u32 {
                v[0] += dt * acc[i][0];
                v[1] += dt * acc[i][1];
            }
            *r = dvec2(r[0] + dt * v[0], r[1] + dt * v[1]);
        });
}

/// Corrector `v = ṽ + Δt a^p` (eq. 2.17, with the Δt its print lacks) and
/// positions `r = r(t) + Δt/2 (v(t) + v)` (eq. 2.18), plus the particle
/// shift `δr` when the scene has one (stage `shift`), in place.
#[allow(clippy::too_many_arguments)]
pub fn correct(
    kind: &[u32],
    acc: &[DVec2],
    pos0: &[DVec2],
    vel0: &[DVec2],
    dt: f64,
    shift: Option<&[DVec2]>,
    pos: &mut [DVec2],
    vel: &mut [DVec2],
) {
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .enumerate()
        .for_each(|(i, (r, v))| {
            if kind[i] != Kind::Wall as u32 {
                v[0] += dt * acc[i][0];
                v[1] += dt * acc[i][1];
            }
            let r0 = pos0[i];
            let mut d = [
                0.5 * dt * (vel0[i][0] + v[0]),
                0.5 * dt * (vel0[i][1] + v[1]),
            ];
            if let Some(s) = shift {
                d = [d[0] + s[i][0], d[1] + s[i][1]];
            }
            *r = dvec2(r0[0] + d[0], r0[1] + d[1]);
        });
}
