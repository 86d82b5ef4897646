//! Torque budget of each cell over the later half of a run (40 samples): the
//! angular acceleration each stage gives the body (membrane and cytoplasm) about its centroid, with
//! the viscous term split by pair type and the pressure term by where it acts
//! (membrane nodes or cytoplasm) and by the mean level's share and the
//! departures' (`results/rings/ring-torque.md`). A freely turning body in steady motion
//! has a budget that sums to zero; a stage with a persistent one-signed share
//! is a source or a sink of angular momentum.
//! `cargo run --release --example torque -- cases/ring-circle.toml [key=value...]`
//! (docs/cell.md's circular-ring section gives what it measured).

mod common;

use rbc_sph::cpu::Scratch;
use rbc_sph::cpu::{bending, pressure, skalak, viscosity};
use rbc_sph::params::Params;
use rbc_sph::physics::ETA2_OVER_H2;
use rbc_sph::scene::seed;
use rbc_sph::state::Kind;
use rbc_sph::state::{dvec2, DVec2};

/// Per cell: `[Ω, viscosity, skalak, bending, pressure, body-body viscous,
/// body-outside viscous, pressure on membrane nodes from outside, pressure on
/// cytoplasm from outside (across the membrane), pressure from the mean
/// pressure level, pressure from the departures from it]`, torques divided
/// by the body's moment of inertia.
fn budget(
    geo: &rbc_sph::state::Geometry,
    rings: &[rbc_sph::state::Ring],
    prm: &Params,
    state: &rbc_sph::state::State,
) -> Vec<[f64; 11]> {
    let common::Sorted {
        s,
        nb,
        slots,
        ghost,
    } = common::sorted(geo, prm, state);
    let n = s.len();
    let mut a_visc = vec![DVec2::ZERO; n];
    viscosity::viscosity(&nb, &s.pos, &ghost, &s.rho, &s.kind, prm, &mut a_visc);
    let mut a_sk = vec![DVec2::ZERO; n];
    skalak::skalak(geo, rings, &slots, &s.pos, prm, &mut a_sk);
    let mut a_b = vec![DVec2::ZERO; n];
    bending::bending(geo, rings, &slots, &s.pos, prm.mass_membrane, &mut a_b);
    let mut a_p = vec![DVec2::ZERO; n];
    let bonds = rbc_sph::cpu::bonds_of(rings, prm.bond_exclusion);
    pressure::pressure(
        &nb,
        &s.pos,
        &s.rho,
        &s.p,
        &s.kind,
        &s.id,
        &bonds,
        prm,
        None,
        &mut Scratch::default(),
        &mut a_p,
    );
    let p_mean = common::mean_pressure(&s);
    let mut out = Vec::new();
    for ring in rings {
        let nodes: Vec<usize> = (0..ring.len())
            .map(|k| slots[ring.first_id as usize + k] as usize)
            .collect();
        let poly = rbc_sph::analysis::ring_polygon(geo, ring, &slots, &s);
        let mut c = DVec2::ZERO;
        for p in &poly {
            c[0] += p[0] / poly.len() as f64;
            c[1] += p[1] / poly.len() as f64;
        }
        let inside = |i: usize| {
            let d = geo.delta(s.pos[i], c);
            s.kind[i] == Kind::Membrane as u32 && nodes.contains(&i)
                || s.kind[i] == Kind::Cytoplasm as u32
                    && seed::inside(&poly, dvec2(c[0] + d[0], c[1] + d[1]))
        };
        let body: Vec<bool> = (0..n).map(inside).collect();
        let cross = |d: DVec2, a: DVec2| d[0] * a[1] - d[1] * a[0];
        let (mut i_mom, mut l_mom) = (0.0, 0.0);
        let mut t = [0.0; 4];
        for i in 0..n {
            if !body[i] {
                continue;
            }
            let m = prm.mass_of(s.kind[i]);
            let d = geo.delta(s.pos[i], c);
            i_mom += m * (d[0] * d[0] + d[1] * d[1]);
            l_mom += m * cross(d, s.vel[i]);
            for (k, a) in [&a_visc, &a_sk, &a_b, &a_p].iter().enumerate() {
                t[k] += m * cross(d, a[i]);
            }
        }
        // Viscous torque by pair class: (body, body) pairs and (body, outside)
        // pairs, with the Morris pair acceleration of the stage.
        let eta2 = ETA2_OVER_H2 * prm.h * prm.h;
        let mut tv = [0.0; 2];
        for i in 0..n {
            if !body[i] {
                continue;
            }
            let mi = prm.mass_of(s.kind[i]);
            let d = geo.delta(s.pos[i], c);
            nb.for_each(i, &s.pos, |q| {
                let r2 = q.r2();
                if r2 == 0.0 {
                    return;
                }
                let j = q.j as usize;
                let vij = ghost[i] - ghost[j];
                let base = prm.mass_of(s.kind[j]) * (prm.mu(s.kind[i]) + prm.mu(s.kind[j]))
                    / (s.rho[i] * s.rho[j] * (r2 + eta2));
                let a = viscosity::pair_acceleration(
                    base,
                    q.r,
                    q.dist,
                    q.dwdr,
                    vij,
                    prm.viscosity_central,
                );
                tv[usize::from(!body[j])] += mi * cross(d, a);
            });
        }
        // Pressure torque by pair class (body-body pairs are central and
        // cancel): body-outside pairs on membrane nodes and on cytoplasm, and
        // the same pairs split into the mean level's share (p_mean in place of
        // both pressures, no artificial stress) and the rest.
        let mem = Kind::Membrane as u32;
        let mut tp = [0.0; 4];
        for i in 0..n {
            if !body[i] || s.kind[i] == Kind::Wall as u32 {
                continue;
            }
            let mi = prm.mass_of(s.kind[i]);
            let d = geo.delta(s.pos[i], c);
            let bonded = (s.kind[i] == mem)
                .then(|| bonds.get(s.id[i] as usize))
                .flatten();
            let pi = s.p[i] / (s.rho[i] * s.rho[i]);
            let ri = pressure::artificial_r(s.p[i], s.rho[i], prm);
            nb.for_each(i, &s.pos, |q| {
                let r2 = q.r2();
                let j = q.j as usize;
                if r2 == 0.0 || body[j] {
                    return;
                }
                if let Some(b) = bonded {
                    if s.kind[j] == mem && b.contains(&s.id[j]) {
                        return;
                    }
                }
                let pj = s.p[j] / (s.rho[j] * s.rho[j]);
                let rj = pressure::artificial_r(s.p[j], s.rho[j], prm);
                let full = pressure::pair_term(pi, ri, pj, rj, q.w, prm);
                let level = p_mean / (s.rho[i] * s.rho[i]) + p_mean / (s.rho[j] * s.rho[j]);
                let g = -prm.mass_of(s.kind[j]) * q.dwdr / r2.sqrt();
                let torque = |term: f64| mi * cross(d, dvec2(g * term * q.r[0], g * term * q.r[1]));
                tp[usize::from(s.kind[i] != mem)] += torque(full);
                tp[2] += torque(level);
                tp[3] += torque(full - level);
            });
        }
        out.push([
            l_mom / i_mom,
            t[0] / i_mom,
            t[1] / i_mom,
            t[2] / i_mom,
            t[3] / i_mom,
            tv[0] / i_mom,
            tv[1] / i_mom,
            tp[0] / i_mom,
            tp[1] / i_mom,
            tp[2] / i_mom,
            tp[3] / i_mom,
        ]);
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (_, sum) = common::later_half_mean(40, |x| budget(x.geo, x.rings, x.prm, x.state))?;
    for (ci, v) in sum.iter().enumerate() {
        println!("cell {ci}: mean over the later half of 40 samples");
        println!(
            "  Ω = L/I = {:+.4} (k = 1: a freely turning circle -0.5)",
            v[0]
        );
        println!("  torque / I by stage:");
        for (k, name) in ["viscosity", "skalak", "bending", "pressure"]
            .iter()
            .enumerate()
        {
            println!("    {name:<10} {:+.4e}", v[1 + k]);
        }
        println!(
            "    viscosity: body-body pairs {:+.4e}, body-outside pairs {:+.4e}",
            v[5], v[6]
        );
        println!(
            "    pressure: on membrane nodes {:+.4e}, on cytoplasm {:+.4e} (from outside the body)",
            v[7], v[8]
        );
        println!(
            "    pressure: mean level's share {:+.4e}, the departures' {:+.4e}",
            v[9], v[10]
        );
        println!("    sum        {:+.4e}", v[1] + v[2] + v[3] + v[4]);
    }
    Ok(())
}
