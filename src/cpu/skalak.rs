//! Stage `skalak`: Skalak springs between consecutive membrane nodes (eq. 2.4).
//! Node `k` gathers `T(λ) t̂` from its two segments, `λ = l / l0`; the
//! acceleration is `F / m` (forces and masses per unit depth).

use crate::params::Params;
use crate::physics::skalak_tension;
use crate::state::DVec2;
use crate::state::{Geometry, Ring};

/// Add spring accelerations to the membrane nodes; `slots[id]` locates a node.
pub fn skalak(
    geo: &Geometry,
    rings: &[Ring],
    slots: &[u32],
    pos: &[DVec2],
    prm: &Params,
    acc: &mut [DVec2],
) {
    for ring in rings {
        let n = ring.len();
        let es = prm.es * ring.shear_scale;
        let at = |k: usize| slots[ring.first_id as usize + k % n] as usize;
        for k in 0..n {
            let i = at(k);
            let mut f = [0.0, 0.0];
            // Segment k → k+1 (rest l0[k]) and segment k → k-1 (rest l0[k-1]).
            for (nb, l0) in [
                (at(k + 1), ring.l0[k]),
                (at(k + n - 1), ring.l0[(k + n - 1) % n]),
            ] {
                let d = geo.delta(pos[nb], pos[i]);
                let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let t = skalak_tension(l / l0, es, prm.c_skalak);
                f[0] += t * d[0] / l;
                f[1] += t * d[1] / l;
            }
            acc[i][0] += f[0] / prm.mass_membrane;
            acc[i][1] += f[1] / prm.mass_membrane;
        }
    }
}
