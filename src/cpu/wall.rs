//! Stages `wall_velocity` and `wall_pressure`: the wall model of Adami, Hu &
//! Adams (2012, J. Comput. Phys. 231:7057). Wall particles take a ghost
//! velocity `2 v_w - Σ v_f W / Σ W` (no slip) and a pressure
//! `(Σ p_f W + g · Σ ρ_f r_wf W) / Σ W` (no penetration, hydrostatics),
//! with the density the EOS gives for that pressure.

use super::grid::Neighbors;
use super::Scratch;
use crate::params::Params;
use crate::physics::eos_density;
use crate::state::Kind;
use crate::state::{dvec2, DVec2};
use rayon::prelude::*;

/// Ghost velocities: walls extrapolated from their fluid neighbours, others their own velocity.
pub fn wall_velocity(
    nb: &Neighbors,
    pos: &[DVec2],
    vel: &[DVec2],
    kind: &[u32],
    ghost: &mut [DVec2],
) {
    ghost
        .par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, out)| {
            if kind[i] != Kind::Wall as u32 {
                *out = vel[i];
                return;
            }
            let (mut sw, mut sv) = (0.0, [0.0, 0.0]);
            nb.for_each(i, pos, |q| {
                let j = q.j as usize;
                if kind[j] != Kind::Wall as u32 {
                    sw += q.w;
                    sv[0] += vel[j][0] * q.w;
                    sv[1] += vel[j][1] * q.w;
                }
            });
            *out = if sw > 0.0 {
                dvec2(2.0 * vel[i][0] - sv[0] / sw, 2.0 * vel[i][1] - sv[1] / sw)
            } else {
                vel[i]
            };
        });
}

/// Wall pressure and density from the fluid, in place (walls only). In the
/// EDAC scheme, where the pressure is not the density's, a wall particle
/// keeps `ρ0` (its volume `dx²` on the wall's lattice). `scratch`: memory
/// for the new values, which are made from the old ones.
pub fn wall_pressure(
    nb: &Neighbors,
    pos: &[DVec2],
    kind: &[u32],
    prm: &Params,
    scratch: &mut Scratch,
    rho: &mut [f64],
    p: &mut [f64],
) {
    let (rho_in, p_in): (&[f64], &[f64]) = (rho, p);
    scratch.pairs.resize(kind.len(), [0.0; 2]);
    scratch
        .pairs
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, out)| {
            if kind[i] != Kind::Wall as u32 {
                *out = [p_in[i], rho_in[i]];
                return;
            }
            let (mut sw, mut sp, mut srr) = (0.0, 0.0, [0.0, 0.0]);
            nb.for_each(i, pos, |q| {
                let j = q.j as usize;
                if kind[j] != Kind::Wall as u32 {
                    let w = q.w;
                    sw += w;
                    sp += p_in[j] * w;
                    srr[0] += rho_in[j] * q.r[0] * w;
                    srr[1] += rho_in[j] * q.r[1] * w;
                }
            });
            *out = if sw > 0.0 {
                let pw = (sp + prm.g[0] * srr[0] + prm.g[1] * srr[1]) / sw;
                let rw = if prm.edac {
                    prm.rho0
                } else {
                    eos_density(pw, prm.rho0, prm.c, prm.background_pressure)
                };
                [pw, rw]
            } else {
                [prm.background_pressure, prm.rho0]
            };
        });
    for (i, &[pw, rw]) in scratch.pairs.iter().enumerate() {
        p[i] = pw;
        rho[i] = rw;
    }
}
