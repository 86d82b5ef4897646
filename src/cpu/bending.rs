//! Stage `bending`: element bending groups (paper §2.5). Node `j` has the
//! moment `M_j = E_B (κ_j - κ0_j)` (eq. 2.6) from the three-point curvature;
//! on each of its two segments `M_j` acts as a couple of forces `M_j / l`
//! normal to the segment. Gathering the couples of groups `i-1, i, i+1` on
//! node `i` gives
//! `F_i = (M_{i+1} - M_i) n_i / l_i + (M_{i-1} - M_i) n_{i-1} / l_{i-1}`,
//! with `n_k` the left normal of segment `k → k+1`. Every group's forces sum
//! to zero force and zero torque.

use crate::physics::three_point_curvature;
use crate::state::DVec2;
use crate::state::{Geometry, Ring};

/// Add bending accelerations to the membrane nodes.
pub fn bending(
    geo: &Geometry,
    rings: &[Ring],
    slots: &[u32],
    pos: &[DVec2],
    mass: f64,
    acc: &mut [DVec2],
) {
    for ring in rings {
        if ring.eb == 0.0 {
            continue;
        }
        let n = ring.len();
        let at = |k: usize| slots[ring.first_id as usize + k % n] as usize;
        // Node positions unwrapped around node k (minimum image, so rings may cross the seam).
        let local = |k: usize, off: usize| {
            let c = pos[at(k)];
            let p = pos[at(k + off)];
            let d = geo.delta(p, c);
            c + d
        };
        let moment = |k: usize| {
            let km = (k + n - 1) % n;
            let p0 = local(km, 0);
            let p1 = local(km, 1);
            let p2 = local(km, 2);
            ring.eb * (three_point_curvature(p0, p1, p2) - ring.kappa0[k % n])
        };
        // Left normal over length of segment k → k+1: (-dy, dx) / l².
        let normal_over_l = |k: usize| {
            let d = geo.delta(pos[at(k + 1)], pos[at(k)]);
            let l2 = d[0] * d[0] + d[1] * d[1];
            [-d[1] / l2, d[0] / l2]
        };
        for k in 0..n {
            let i = at(k);
            let (mm, m0, mp) = (moment(k + n - 1), moment(k), moment(k + 1));
            let ni = normal_over_l(k);
            let nim = normal_over_l(k + n - 1);
            acc[i][0] += ((mp - m0) * ni[0] + (mm - m0) * nim[0]) / mass;
            acc[i][1] += ((mp - m0) * ni[1] + (mm - m0) * nim[1]) / mass;
        }
    }
}
