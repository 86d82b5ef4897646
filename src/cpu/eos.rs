//! Stage `eos`: Tait equation of state `p = p0[(ρ/ρ0)^7 - 1]` (eq. 2.9) for
//! fluid and membrane particles.

use crate::params::Params;
use crate::physics::eos_pressure;
use crate::state::Kind;
use rayon::prelude::*;

/// Pressure of every moving particle, in place.
pub fn eos(rho: &[f64], kind: &[u32], prm: &Params, p: &mut [f64]) {
    p.par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, p_i)| {
            if kind[i] != Kind::Wall as u32 {
                *p_i = eos_pressure(rho[i], prm.rho0, prm.c, prm.background_pressure);
            }
        });
}
