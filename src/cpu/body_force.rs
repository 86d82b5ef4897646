//! Stage `body_force`: the driving acceleration `g` on fluid and membrane particles.

use crate::params::Params;
use crate::state::DVec2;
use crate::state::Kind;

/// Add `g` to the acceleration of every moving particle.
pub fn body_force(kind: &[u32], prm: &Params, acc: &mut [DVec2]) {
    for (a, &k) in acc.iter_mut().zip(kind) {
        if k != Kind::Wall as u32 {
            a[0] += prm.g[0];
            a[1] += prm.g[1];
        }
    }
}
