//! Stage `transport`: the transport velocity of Adami, Hu & Adams (2013),
//! which the paper's scheme does not have (`fluid.scheme =
//! "transport-velocity"`). Each fluid particle moves with `v̂_i = v_i + δv̂_i`,
//! `δv̂_i = (Δt/2) a^b_i`, where a background pressure `p_b` pushes it away
//! from where the particles crowd:
//! `a^b_i = -(p_b/m_i) Σ_j (V_i² + V_j²) ∇_i W(r_ij, h_b)`, `V = m/ρ`, over
//! every neighbour (fluid, membrane, walls). The push's smoothing length
//! `h_b` is `h` in Adami et al.'s form; the EDAC scheme takes `0.75 h` by
//! default, a narrower kernel after Zhang, Hu & Adams's (2017) generalised
//! transport velocity (they take `h/2`), which weighs the nearest
//! neighbours that a pairing particle crowds (`fluid.transport_kernel`,
//! docs/schemes.md). The volumes are the summed `m/ρ` in Adami et al.'s
//! form and the rest volumes `m/ρ0` in the EDAC scheme by default
//! (`fluid.transport_volume`): with `m/ρ` a smooth gradient of the
//! particles' number density cancels out of the sum at first order, so
//! without an EOS a slow compression stays; with `m/ρ0` the push is
//! `-(2 p_b V0²/m) Σ_j ∇W_ij`, down that gradient, as Lind et al.'s (2012)
//! Fickian shifting pushes. The half step is the kick of Adami et
//! al.'s integrator. The stage gives `a^b`: in the paper's two-step scheme
//! (`fluid.scheme = "transport-velocity"`) it is evaluated at r̃ and the
//! corrector adds `δr_i = Δt δv̂_i` to the positions (eq. 2.18); in the EDAC
//! scheme's midpoint step each stretch `τ` moves a fluid particle by
//! `τ (v + τ a^b)`. Stage `pressure` adds the stress `A = ρ v ⊗ (v̂ - v)`
//! that the difference carries, with `v̂ - v = (Δt/2) a^b` of the same
//! evaluation. Membrane nodes and walls are material and move with their own
//! velocity (`a^b = 0`).

use super::grid::{Neighbors, Pair, PairTerm};
use super::Scratch;
use crate::params::Params;
use crate::physics::kernel_dwdr;
use crate::state::{DVec2, Kind};

/// The background acceleration `a^b_i` of every fluid particle (zero for
/// membrane nodes and walls). Each pair once ([`Neighbors::sweep`]): the
/// pair's `(V_i² + V_j²) ∇_i W_ij` is `-(V_j² + V_i²) ∇_j W_ji`.
/// `scratch`: memory for the summed volumes.
pub fn transport(
    nb: &Neighbors,
    pos: &[DVec2],
    rho: &[f64],
    kind: &[u32],
    prm: &Params,
    scratch: &mut Scratch,
    out: &mut [DVec2],
) {
    let fluid = |k: u32| k == Kind::Plasma as u32 || k == Kind::Cytoplasm as u32;
    // V² of each particle: the rest volumes are one per kind, the summed
    // ones one per particle.
    let rest = [0u32, 1, 2, 3].map(|k| (prm.mass_of(k) / prm.rho0).powi(2));
    if !prm.transport_rest_volume {
        super::volumes_squared(&mut scratch.v2, rho, kind, prm);
    }
    let summed = (!prm.transport_rest_volume).then_some(&scratch.v2);
    // -p_b/m of each kind, 0 for the kinds that do not move with the transport.
    let push = [0u32, 1, 2, 3].map(|k| {
        if fluid(k) {
            -prm.transport_pressure / prm.mass_of(k)
        } else {
            0.0
        }
    });
    let term = Push {
        kind,
        summed: summed.map(|v| &v[..]),
        rest,
        push,
        hb: prm.transport_h,
        // Adami's `h_b = h` takes the pair's kernel as it is; another `h_b`
        // makes its own (within `2 h_b`, inside the pair's `2h`).
        own: prm.transport_h != prm.h,
    };
    out.fill(DVec2::ZERO);
    nb.sweep(pos, out, &term);
}

/// What a pair's push reads: the kinds, the summed volumes (or none: the
/// rest volume of each kind), `-p_b/m` of each kind, `h_b` and whether the
/// push makes its own kernel.
struct Push<'a> {
    kind: &'a [u32],
    summed: Option<&'a [f64]>,
    rest: [f64; 4],
    push: [f64; 4],
    hb: f64,
    own: bool,
}

impl PairTerm for Push<'_> {
    type Out = DVec2;
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (DVec2, DVec2) {
        let kind = self.kind;
        let v2 = |i: usize| self.summed.map_or(self.rest[kind[i] as usize], |s| s[i]);
        let dwdr = if self.own {
            kernel_dwdr(q.dist, self.hb)
        } else {
            q.dwdr
        };
        let g = (v2(i) + v2(j)) * dwdr / q.dist * q.r;
        (
            self.push[kind[i] as usize] * g,
            -self.push[kind[j] as usize] * g,
        )
    }
}
