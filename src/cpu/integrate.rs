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

/// The rates the EDAC scheme's midpoint step integrates: the whole
/// acceleration, the transport's background acceleration `a^b` and `ṗ`.
#[derive(Clone, Copy)]
pub struct Rates<'a> {
    /// `a`.
    pub acc: &'a [DVec2],
    /// `a^b` (zero but for fluid particles).
    pub background: &'a [DVec2],
    /// `ṗ` (zero for walls).
    pub p_rate: &'a [f64],
}

/// The start of a midpoint step, `r(t)`, `v(t)`, `p(t)`.
#[derive(Clone, Copy)]
pub struct Start<'a> {
    /// `r(t)`.
    pub pos: &'a [DVec2],
    /// `v(t)`.
    pub vel: &'a [DVec2],
    /// `p(t)`.
    pub p: &'a [f64],
}

/// A stretch `τ` of the EDAC scheme's midpoint step from its start, with the
/// rates `k` (`predict`: `τ = Δt/2` with the rates at `t`; `correct`: `τ =
/// Δt` with those at the half step): `v = v(t) + τ a`, `p = p(t) + τ ṗ`,
/// `r = r(t) + τ (v + τ a^b)` (membrane nodes: `a^b = 0`; walls keep their
/// velocity and pressure and move rigidly).
pub fn midpoint(
    kind: &[u32],
    k: Rates,
    start: Start,
    tau: f64,
    pos: &mut [DVec2],
    vel: &mut [DVec2],
    p: &mut [f64],
) {
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(p.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((r, v), p))| {
            if kind[i] != Kind::Wall as u32 {
                *v = start.vel[i] + tau * k.acc[i];
                *p = start.p[i] + tau * k.p_rate[i];
            }
            *r = start.pos[i] + tau * (*v + tau * k.background[i]);
        });
}

/// Corrector `v = ṽ + Δt a^p` (eq. 2.17, with the Δt its print lacks) and
/// positions `r = r(t) + Δt/2 (v(t) + v)` (eq. 2.18), plus the particle
/// shift `δr = s · shift` when the scene has one (stage `shift`: `s = 1`;
/// stage `transport`'s `a^b`: `s = Δt²/2`), in place.
#[allow(clippy::too_many_arguments)]
pub fn correct(
    kind: &[u32],
    acc: &[DVec2],
    pos0: &[DVec2],
    vel0: &[DVec2],
    dt: f64,
    shift: Option<(&[DVec2], f64)>,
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
            if let Some((s, scale)) = shift {
                d += scale * s[i];
            }
            *r = pos0[i] + d;
        });
}

/// δ-SPH's mean velocity of each particle over the step, `(v(t) + v)/2`,
/// plus `δr/Δt` of stage `shift` when the scene has one: `(r(t + Δt) -
/// r(t))/Δt` of the positions `correct` gave (walls: their own velocity).
pub fn mean_velocity(
    vel0: &[DVec2],
    vel: &[DVec2],
    shift: Option<&[DVec2]>,
    dt: f64,
    out: &mut [DVec2],
) {
    out.par_iter_mut().enumerate().for_each(|(i, m)| {
        *m = 0.5 * (vel0[i] + vel[i]);
        if let Some(s) = shift {
            *m += s[i] / dt;
        }
    });
}
