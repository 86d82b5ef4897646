//! Stages `predict` and `correct`: the paper's two-step explicit scheme (§2.4
//! as corrected in docs/physics.md §3). Walls move rigidly with their velocity.
//! Positions are not wrapped into the periodic box here but by the next sort
//! (`grid::wrap_all`): between sorts a particle must stay next to the cell it
//! was sorted into, also across a seam.

use crate::state::{DVec2, Kind};
use rayon::prelude::*;

/// Predictor: `ṽ = v + Δt a`, `r̃ = r + Δt ṽ` (walls: `r̃ = r + Δt v_w`), in place.
pub fn predict(kind: &[u32], acc: &[DVec2], dt: f64, pos: &mut [DVec2], vel: &mut [DVec2]) {
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .enumerate()
        .for_each(|(i, (r, v))| {
            if kind[i] != Kind::Wall as u32 {
                *v += dt * acc[i];
            }
            *r += dt * *v;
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
                *v += dt * acc[i];
            }
            let mut d = 0.5 * dt * (vel0[i] + *v);
            if let Some(s) = shift {
                d += s[i];
            }
            *r = pos0[i] + d;
        });
}
