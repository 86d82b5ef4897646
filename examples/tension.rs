//! What stretches the membrane: the virial budget of each cell's nodes over the
//! later half of a run (40 samples).
//!
//! For the springs of a closed ring, `Σ_i d_i · F_spring,i = -Σ_k T_k l_k`
//! (`d_i` the node's offset from the centroid, `T_k` and `l_k` a segment's
//! tension and length), whatever the shape. In quasi-steady motion the other
//! forces on the nodes balance the springs, so their virials, divided by the
//! perimeter `P`, say how much of the mean tension `T̄ = Σ T l / P` each one
//! holds up: a positive share stretches the membrane, a negative one shortens
//! it. The fluid forces are split by stage (viscosity, pressure with the
//! artificial stress), by what the node's partner is (plasma, cytoplasm,
//! another node, wall), and the pressure pair term `p_i/ρ_i² + p_j/ρ_j² + R f⁴`
//! (eqs. 2.14, 2.17) into its three parts. Density and pressure are
//! recomputed at each sample's positions with the stages' own functions.
//! `cargo run --release --example tension -- cases/shear-coarse.toml [key=value...]`
//! (docs/cell.md's "What stretches the membrane" gives what it measured).

mod common;

use rbc_sph::cpu::Scratch;
use rbc_sph::cpu::{bending, density, eos, pressure, skalak, viscosity, wall};
use rbc_sph::physics::{skalak_tension, ETA2_OVER_H2};
use rbc_sph::state::Kind;
use rbc_sph::state::{dvec2, DVec2};

/// Names of the budget's entries, in order.
const NAMES: [&str; 19] = [
    "mean tension T̄ = Σ T l / P (springs)",
    "springs' virial / P (must be -T̄)",
    "bending",
    "viscosity from plasma",
    "viscosity from cytoplasm",
    "viscosity from other nodes",
    "viscosity from walls",
    "pressure from plasma",
    "pressure from cytoplasm",
    "pressure from other nodes (bonds excluded)",
    "pressure from walls",
    "pressure: the node's own p_i/ρ_i² part",
    "pressure: the partners' p_j/ρ_j² part",
    "pressure: the artificial stress R f⁴ part",
    "all but the springs (should be +T̄)",
    "node inertia m a (from the velocity change over one step)",
    "perimeter change ΔP/P0",
    "pressure: the mean level's share (p̄ for every p, no R)",
    "mean pressure p̄ of the moving particles",
];

/// One sample's budget per ring, each entry a virial over the perimeter.
fn budget(x: &common::Sample) -> Vec<[f64; 19]> {
    let (geo, rings, prm) = (x.geo, x.rings, x.prm);
    let common::Sorted {
        mut s,
        nb,
        slots,
        ghost,
    } = common::sorted(geo, prm, x.state);
    let slots0 = x.before.slots();
    let n = s.len();
    density::density(&nb, &s.pos, &s.kind, prm, &mut s.rho);
    eos::eos(&s.rho, &s.kind, prm, &mut s.p);
    wall::wall_pressure(
        &nb,
        &s.pos,
        &s.kind,
        prm,
        &mut Scratch::default(),
        &mut s.rho,
        &mut s.p,
    );
    let mut a_sk = vec![DVec2::ZERO; n];
    skalak::skalak(geo, rings, &slots, &s.pos, prm, &mut a_sk);
    let mut a_b = vec![DVec2::ZERO; n];
    bending::bending(geo, rings, &slots, &s.pos, prm.mass_membrane, &mut a_b);
    let bonds = rbc_sph::cpu::bonds_of(rings, prm.bond_exclusion);
    let eta2 = ETA2_OVER_H2 * prm.h * prm.h;
    let mem = Kind::Membrane as u32;
    let p_mean = common::mean_pressure(&s);
    let mut out = Vec::new();
    for ring in rings {
        let poly = rbc_sph::analysis::ring_polygon(geo, ring, &slots, &s);
        let m = poly.len();
        let mut c = [0.0, 0.0];
        for p in &poly {
            c[0] += p[0] / m as f64;
            c[1] += p[1] / m as f64;
        }
        let mut v = [0.0; 19];
        let (mut tl, mut per) = (0.0, 0.0);
        for k in 0..m {
            let (a, b) = (poly[k], poly[(k + 1) % m]);
            let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            tl += skalak_tension(l / ring.l0[k], prm.es, prm.c_skalak) * l;
            per += l;
        }
        v[0] = tl / per;
        let mi = prm.mass_membrane;
        for (k, d) in poly.iter().enumerate() {
            let i = slots[ring.first_id as usize + k] as usize;
            let d = [d[0] - c[0], d[1] - c[1]];
            let dot = |f: DVec2| (d[0] * f[0] + d[1] * f[1]) * mi / per;
            v[1] += dot(a_sk[i]);
            v[2] += dot(a_b[i]);
            // Node inertia: m (v(t) - v(t - Δt)) / Δt.
            let i0 = slots0[ring.first_id as usize + k] as usize;
            v[15] += dot(dvec2(
                (s.vel[i][0] - x.before.vel[i0][0]) / x.dt,
                (s.vel[i][1] - x.before.vel[i0][1]) / x.dt,
            ));
            let pi = s.p[i] / (s.rho[i] * s.rho[i]);
            let ri = pressure::artificial_r(s.p[i], s.rho[i], prm);
            let bonded = bonds.get(s.id[i] as usize);
            nb.for_each(i, &s.pos, |q| {
                let r2 = q.r2();
                if r2 == 0.0 {
                    return;
                }
                let j = q.j as usize;
                let class = s.kind[j] as usize; // plasma, cytoplasm, membrane, wall
                let mj = prm.mass_of(s.kind[j]);
                // Morris' viscous pair (eq. 2.15), as the stage sums it.
                let vij = ghost[i] - ghost[j];
                let base = mj * (prm.mu(s.kind[i]) + prm.mu(s.kind[j]))
                    / (s.rho[i] * s.rho[j] * (r2 + eta2));
                let av = viscosity::pair_acceleration(
                    base,
                    q.r,
                    q.dist,
                    q.dwdr,
                    vij,
                    prm.viscosity_central,
                );
                v[3 + class] += dot(av);
                if s.kind[j] == mem && bonded.is_some_and(|b| b.contains(&s.id[j])) {
                    return;
                }
                // The pressure pair (eqs. 2.14, 2.17), split into its parts.
                let pj = s.p[j] / (s.rho[j] * s.rho[j]);
                let rj = pressure::artificial_r(s.p[j], s.rho[j], prm);
                let art = if pressure::has_artificial_stress(prm) {
                    pressure::artificial_term(ri, rj, q.w, prm)
                } else {
                    0.0
                };
                let g = -mj * q.dwdr / r2.sqrt();
                let ap = |t: f64| dot(dvec2(g * t * q.r[0], g * t * q.r[1]));
                v[7 + class] += ap(pressure::pair_term(pi, ri, pj, rj, q.w, prm));
                v[11] += ap(pi);
                v[12] += ap(pj);
                v[13] += ap(art);
                v[17] += ap(p_mean / (s.rho[i] * s.rho[i]) + p_mean / (s.rho[j] * s.rho[j]));
            });
        }
        v[14] = v[2..11].iter().sum();
        v[16] = per / ring.perimeter0 - 1.0;
        v[18] = p_mean;
        out.push(v);
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (prm, sum) = common::later_half_mean(40, budget)?;
    for (ci, v) in sum.iter().enumerate() {
        println!("cell {ci}: means over the later half, 40 samples; virials over P, in E_S");
        for (k, name) in NAMES.iter().enumerate() {
            let scale = if k == 16 || k == 18 { 1.0 } else { prm.es };
            println!("  {name:<58} {:+.5}", v[k] / scale);
        }
    }
    Ok(())
}
