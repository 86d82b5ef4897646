//! Stage `pressure`: pressure acceleration (eq. 2.14) with Monaghan's (2000)
//! artificial stress against the tensile instability (eq. 2.17):
//! `a_i = -Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + R_ij f_ij⁴) ∇_i W_ij`,
//! `f_ij = W(r_ij)/W(dx)`, `R_i = ε |p_i| / ρ_i²` where `p_i < 0`, and
//! `R_i = ε₊ p_i / ρ_i²` where `p_i > 0` (0 in the paper's scheme).
//!
//! With Sun et al. (2017)'s tensile-instability control
//! (`fluid.tensile_control`) a particle with `p_i < 0` takes
//! `(p_j - p_i)/(ρ_i ρ_j) + R_ij f_ij⁴` for its side of the pair term (`ε = 0`
//! then, so `R` is the positive-pressure term's alone): a uniform tension
//! then exerts nothing, and the pair's two sides differ.
//!
//! In the transport-velocity scheme (Adami, Hu & Adams 2013) the pair force
//! is `F_ij = (V_i² + V_j²) (-p̃_ij ∇_i W_ij + ½(A_i + A_j)·∇_i W_ij)`,
//! `V = m/ρ`, `p̃_ij = (ρ_j p_i + ρ_i p_j)/(ρ_i + ρ_j)`, `A = ρ v ⊗ (v̂ - v)`
//! with `v̂ - v` from stage `transport`; `a_i = Σ_j F_ij / m_i`, without the
//! artificial stress for tension (the background pressure keeps the
//! arrangement even instead) but with the positive-pressure term where a
//! scene sets `ε₊`, added as in the paper's form, `-Σ_j m_j R_ij f_ij⁴ ∇_i W_ij`:
//! it is what holds the cytoplasm inside the membrane in the contraction
//! (`docs/schemes.md`). In the EDAC scheme each side takes its neighbourhood's
//! mean pressure `P` out of the pair pressure, `p̃_ij - P_i` on `i` and
//! `p̃_ij - P_j` on `j` (Basa, Quinlan & Lastiwka 2009): a constant
//! pressure then exerts nothing however disordered the particles.

use super::grid::{third_law, Neighbors, Pair, PairTerm};
use super::Scratch;
use crate::params::Params;
use crate::state::DVec2;
use crate::state::Kind;
use rayon::prelude::*;

/// `R_i` of the artificial stress (eq. 2.17 and the positive-pressure term).
#[inline]
pub fn artificial_r(p: f64, rho: f64, prm: &Params) -> f64 {
    if p < 0.0 {
        prm.epsilon * (-p) / (rho * rho)
    } else {
        prm.epsilon_positive * p / (rho * rho)
    }
}

/// The artificial stress's part of a pair term, `R_ij f_ij⁴` (eq. 2.17), from
/// each side's `R` and `W_ij`; zero where the scheme has none.
#[inline]
pub fn artificial_term(ri: f64, rj: f64, w: f64, prm: &Params) -> f64 {
    let f = w * prm.inv_w_dx;
    let f2 = f * f;
    (ri + rj) * f2 * f2
}

/// The pair term `p_i/ρ_i² + p_j/ρ_j² + R_ij f_ij⁴` (eqs. 2.14, 2.17) from
/// each side's `p/ρ²` and `R` (`pi`, `ri`; `pj`, `rj`) and `W_ij`.
#[inline]
pub fn pair_term(pi: f64, ri: f64, pj: f64, rj: f64, w: f64, prm: &Params) -> f64 {
    let mut term = pi + pj;
    if has_artificial_stress(prm) {
        term += artificial_term(ri, rj, w, prm);
    }
    term
}

/// Whether the scheme has an artificial stress term (ε or ε₊ non-zero).
#[inline]
pub fn has_artificial_stress(prm: &Params) -> bool {
    prm.epsilon > 0.0 || prm.epsilon_positive > 0.0
}

/// What the transport-velocity form of the stage reads beyond the paper's:
/// the velocities and stage `transport`'s background accelerations `a^b`
/// (`v̂ - v = (Δt/2) a^b`).
#[derive(Clone, Copy)]
pub struct Transported<'a> {
    /// `v` where the stage is evaluated.
    pub vel: &'a [DVec2],
    /// `a^b` there.
    pub background: &'a [DVec2],
    /// The step `Δt`.
    pub dt: f64,
    /// EDAC: each particle's neighbourhood mean pressure, taken out of its
    /// side of the pair pressure (Basa, Quinlan & Lastiwka 2009); the
    /// stage then adds to `acc` (the midpoint step's other forces are in it).
    pub p_avg: Option<&'a [f64]>,
}

/// Pressure acceleration of every moving particle (walls get zero). Each
/// pair once ([`Neighbors::sweep`]): the pair term is symmetric and
/// `∇_j W_ji = -∇_i W_ij`, so `j`'s part is `i`'s with `m_i` for `m_j` and
/// the sign turned. Bonded exclusion (`fluid.bond_exclusion`) is symmetric
/// too: ring neighbours are each other's. `scratch`: memory for each
/// particle's `p/ρ²` and `R` (or `V²`).
#[allow(clippy::too_many_arguments)]
pub fn pressure(
    nb: &Neighbors,
    pos: &[DVec2],
    rho: &[f64],
    p: &[f64],
    kind: &[u32],
    id: &[u32],
    bonds: &[[u32; 4]],
    prm: &Params,
    transported: Option<Transported>,
    scratch: &mut Scratch,
    acc: &mut [DVec2],
) {
    let (mem, wall) = (Kind::Membrane as u32, Kind::Wall as u32);
    let bonded = |i: usize, j: usize| {
        kind[i] == mem
            && kind[j] == mem
            && bonds
                .get(id[i] as usize)
                .is_some_and(|b| b.contains(&id[j]))
    };
    let mass = [0u32, 1, 2, 3].map(|k| prm.mass_of(k));
    if transported.is_none_or(|t| t.p_avg.is_none()) {
        acc.fill(DVec2::ZERO);
    }
    if let Some(t) = transported {
        let skip = |i: usize, j: usize| (kind[i] == wall && kind[j] == wall) || bonded(i, j);
        super::volumes_squared(&mut scratch.v2, rho, kind, prm);
        return transport_form(nb, pos, rho, p, kind, prm, t, &scratch.v2, skip, acc);
    }
    // Each particle's `p/ρ²` and `R`, once per particle instead of once per pair.
    scratch.pairs.resize(p.len(), [0.0; 2]);
    scratch
        .pairs
        .par_iter_mut()
        .zip(p.par_iter().zip(rho))
        .for_each(|(t, (&pj, &rhoj))| *t = [pj / (rhoj * rhoj), artificial_r(pj, rhoj, prm)]);
    let pair = PaperPair {
        tension: prm.tensile_control.then_some((p, rho)),
        terms: &scratch.pairs,
        kind,
        id,
        bonds,
        mass,
        prm,
    };
    nb.sweep(pos, acc, &pair);
}

/// What the paper's pair term reads: each particle's `p/ρ²` and `R`, its
/// kind and id, the bonds, the mass of each kind.
struct PaperPair<'a> {
    /// With tensile control, each particle's `p` and `ρ`.
    tension: Option<(&'a [f64], &'a [f64])>,
    terms: &'a [[f64; 2]],
    kind: &'a [u32],
    id: &'a [u32],
    bonds: &'a [[u32; 4]],
    mass: [f64; 4],
    prm: &'a Params,
}

impl PairTerm for PaperPair<'_> {
    type Out = DVec2;
    /// The pair's parts on `i` and on `j` (none between walls or bonded
    /// ring neighbours).
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (DVec2, DVec2) {
        let (kind, wall, mem) = (self.kind, Kind::Wall as u32, Kind::Membrane as u32);
        let (wall_i, wall_j) = (kind[i] == wall, kind[j] == wall);
        let bonded = || {
            kind[i] == mem
                && kind[j] == mem
                && self
                    .bonds
                    .get(self.id[i] as usize)
                    .is_some_and(|b| b.contains(&self.id[j]))
        };
        if (wall_i && wall_j) || bonded() {
            return (DVec2::ZERO, DVec2::ZERO);
        }
        let ([pi, ri], [pj, rj]) = (self.terms[i], self.terms[j]);
        let (m_i, m_j) = (self.mass[kind[i] as usize], self.mass[kind[j] as usize]);
        if let Some((p, rho)) = self.tension.filter(|(p, _)| p[i] < 0.0 || p[j] < 0.0) {
            // Tensile control: each side its own term (module docs).
            let art = if has_artificial_stress(self.prm) {
                artificial_term(ri, rj, q.w, self.prm)
            } else {
                0.0
            };
            let rr = rho[i] * rho[j];
            let side = |a: usize, b: usize| {
                if p[a] < 0.0 {
                    (p[b] - p[a]) / rr + art
                } else {
                    pi + pj + art
                }
            };
            let a_i = -((side(i, j) * q.dwdr / q.dist) * q.r);
            let a_j = -((side(j, i) * q.dwdr / q.dist) * q.r);
            return (
                if wall_i { DVec2::ZERO } else { m_j * a_i },
                if wall_j { DVec2::ZERO } else { -m_i * a_j },
            );
        }
        let term = pair_term(pi, ri, pj, rj, q.w, self.prm);
        let g = term * q.dwdr / q.dist;
        let a = -(g * q.r);
        third_law(a, m_i, m_j, wall_i, wall_j)
    }
}

/// The transport-velocity form (module docs), each pair once, with each
/// particle's `V²`; `skip(i, j)`: the pairs that exert nothing (wall-wall,
/// bonded ring neighbours).
#[allow(clippy::too_many_arguments)]
fn transport_form<S: Fn(usize, usize) -> bool + Sync>(
    nb: &Neighbors,
    pos: &[DVec2],
    rho: &[f64],
    p: &[f64],
    kind: &[u32],
    prm: &Params,
    t: Transported,
    v2: &[f64],
    skip: S,
    acc: &mut [DVec2],
) {
    let term = TransportPair {
        rho,
        p,
        kind,
        t,
        v2,
        skip,
        mass: [0u32, 1, 2, 3].map(|k| prm.mass_of(k)),
        half: 0.5 * t.dt,
        prm,
    };
    nb.sweep(pos, acc, &term);
}

/// What the transport-velocity pair force reads (module docs): densities,
/// pressures, kinds, the transported velocities, `V²`, the pairs skipped,
/// the mass of each kind, `Δt/2`, the parameters (for `ε₊`).
struct TransportPair<'a, S> {
    rho: &'a [f64],
    p: &'a [f64],
    kind: &'a [u32],
    t: Transported<'a>,
    v2: &'a [f64],
    skip: S,
    mass: [f64; 4],
    half: f64,
    prm: &'a Params,
}

impl<S: Fn(usize, usize) -> bool + Sync> PairTerm for TransportPair<'_, S> {
    type Out = DVec2;
    #[inline(always)]
    fn parts(&self, i: usize, j: usize, q: &Pair) -> (DVec2, DVec2) {
        let (rho, p, kind, t, v2) = (self.rho, self.p, self.kind, self.t, self.v2);
        let wall = Kind::Wall as u32;
        let (wall_i, wall_j) = (kind[i] == wall, kind[j] == wall);
        if (self.skip)(i, j) {
            return (DVec2::ZERO, DVec2::ZERO);
        }
        let grad = q.dwdr / q.dist * q.r;
        let pt = (rho[j] * p[i] + rho[i] * p[j]) / (rho[i] + rho[j]);
        // ½(A_i + A_j)·∇W, A·∇W = ρ v ((v̂ - v)·∇W).
        let ai = rho[i] * t.vel[i] * (self.half * t.background[i]).dot(grad);
        let aj = rho[j] * t.vel[j] * (self.half * t.background[j]).dot(grad);
        let (pa_i, pa_j) = t.p_avg.map_or((0.0, 0.0), |a| (a[i], a[j]));
        let vv = v2[i] + v2[j];
        let stress = 0.5 * (ai + aj);
        let f_i = vv * (stress - (pt - pa_i) * grad);
        let f_j = vv * (stress - (pt - pa_j) * grad);
        let (m_i, m_j) = (self.mass[kind[i] as usize], self.mass[kind[j] as usize]);
        let (mut on_i, mut on_j) = (f_i / m_i, -f_j / m_j);
        if self.prm.epsilon_positive > 0.0 {
            // The positive-pressure artificial stress (ε is 0 in these schemes).
            let ri = artificial_r(p[i], rho[i], self.prm);
            let rj = artificial_r(p[j], rho[j], self.prm);
            let a = -(artificial_term(ri, rj, q.w, self.prm) * grad);
            on_i += m_j * a;
            on_j -= m_i * a;
        }
        (
            if wall_i { DVec2::ZERO } else { on_i },
            if wall_j { DVec2::ZERO } else { on_j },
        )
    }
}
