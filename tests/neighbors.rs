//! The CPU stages that sum over pairs take each pair once
//! (`Neighbors::sweep`, Newton's third law): their densities, viscous and
//! pressure accelerations must be those of summing every pair from each
//! side by a direct walk of the grid (`Grid::for_each_neighbor`, the loop the
//! shaders run), to round-off, and the same to the bit whatever the number
//! of threads.

use rbc_sph::cpu::grid::{self, Grid, Neighbors};
use rbc_sph::cpu::Scratch;
use rbc_sph::cpu::{density, eos, pressure, viscosity, wall};
use rbc_sph::params::Params;
use rbc_sph::physics::{kernel_dwdr, kernel_w, ETA2_OVER_H2};
use rbc_sph::scene::{seed, Scene};
use rbc_sph::state::Kind;
use rbc_sph::state::{dvec2, DVec2};

/// Particles sorted into the grid, with a velocity field that has some shape.
struct Sample {
    prm: Params,
    g: Grid,
    pos: Vec<DVec2>,
    vel: Vec<DVec2>,
    kind: Vec<u32>,
    id: Vec<u32>,
    nb: Neighbors,
}

fn sample(toml: &str, overrides: &[&str]) -> Sample {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_str(toml, "sample.toml", &ov).unwrap();
    let (st, _) = seed::seed(&scene);
    let geo = seed::geometry(&scene);
    let prm = Params::new(&scene);
    let g = Grid::new(&geo, 2.0 * prm.h);
    let mut pos = st.pos.clone();
    grid::wrap_all(&geo, &mut pos);
    // Off the lattice, so that pairs are not all at a few distances.
    for (i, p) in pos.iter_mut().enumerate() {
        let a = i as f64 * 2.399_963;
        p[0] += 0.2 * prm.h * a.cos();
        p[1] += 0.2 * prm.h * a.sin();
    }
    grid::wrap_all(&geo, &mut pos);
    let (keys, order) = grid::sort(&g, &pos);
    let pos = grid::gather(&order, &pos);
    let kind = grid::gather(&order, &st.kind);
    let id = grid::gather(&order, &st.id);
    let vel = pos
        .iter()
        .map(|p| dvec2(p[1].sin(), 0.3 * p[0].cos()))
        .collect();
    let mut nb = Neighbors::default();
    nb.rebuild(&g, &grid::cell_ranges(&g, &keys), &pos, Some(&kind), prm.h);
    Sample {
        prm,
        g,
        pos,
        vel,
        kind,
        id,
        nb,
    }
}

/// Densities, viscous accelerations, densities with the walls' from
/// `wall_pressure`, pressures and pressure accelerations of the CPU stages.
type Sums = (Vec<f64>, Vec<DVec2>, Vec<f64>, Vec<f64>, Vec<DVec2>);

fn stages(s: &Sample) -> Sums {
    let n = s.pos.len();
    let mut rho = vec![s.prm.rho0; n];
    density::density(&s.nb, &s.pos, &s.kind, &s.prm, &mut rho);
    let mut ghost = vec![DVec2::ZERO; n];
    wall::wall_velocity(&s.nb, &s.pos, &s.vel, &s.kind, &mut ghost);
    let mut visc = vec![DVec2::ZERO; n];
    viscosity::viscosity(&s.nb, &s.pos, &ghost, &rho, &s.kind, &s.prm, &mut visc);
    let mut p = vec![0.0; n];
    eos::eos(&rho, &s.kind, &s.prm, &mut p);
    let rho_fluid = rho.clone();
    wall::wall_pressure(
        &s.nb,
        &s.pos,
        &s.kind,
        &s.prm,
        &mut Scratch::default(),
        &mut rho,
        &mut p,
    );
    // Both signs of pressure, so the artificial stress's R enters too.
    for (k, v) in p.iter_mut().enumerate() {
        *v += if k % 3 == 0 { -0.5 } else { 0.2 };
    }
    let mut acc = vec![DVec2::ZERO; n];
    pressure::pressure(
        &s.nb,
        &s.pos,
        &rho,
        &p,
        &s.kind,
        &s.id,
        &[],
        &s.prm,
        None,
        &mut Scratch::default(),
        &mut acc,
    );
    (rho_fluid, visc, rho, p, acc)
}

/// The same sums over every pair from each side, by a direct grid walk and
/// the kernel functions, from the densities and pressures the stages gave
/// (the wall stages are not under test here).
fn direct(s: &Sample, sums: &Sums) -> (Vec<f64>, Vec<DVec2>, Vec<DVec2>) {
    let (rho_fluid, _, rho, p, _) = sums;
    let n = s.pos.len();
    let (prm, h) = (&s.prm, s.prm.h);
    let wall = |i: usize| s.kind[i] == Kind::Wall as u32;
    let mut ghost = vec![DVec2::ZERO; n];
    wall::wall_velocity(&s.nb, &s.pos, &s.vel, &s.kind, &mut ghost);
    let ranges = {
        let keys: Vec<u32> = s.pos.iter().map(|&q| s.g.key(q)).collect();
        grid::cell_ranges(&s.g, &keys)
    };
    let (mut d, mut v, mut a) = (vec![0.0; n], vec![DVec2::ZERO; n], vec![DVec2::ZERO; n]);
    let eta2 = ETA2_OVER_H2 * h * h;
    for i in 0..n {
        if wall(i) {
            d[i] = rho_fluid[i];
            continue;
        }
        let (pi, ri) = (
            p[i] / (rho[i] * rho[i]),
            pressure::artificial_r(p[i], rho[i], prm),
        );
        s.g.for_each_neighbor(s.pos[i], &s.pos, &ranges, 4.0 * h * h, |j, r, r2| {
            let m_j = prm.mass_of(s.kind[j]);
            let dist = r2.sqrt();
            d[i] += m_j * kernel_w(dist, h);
            if r2 == 0.0 {
                return;
            }
            let dwdr = kernel_dwdr(dist, h);
            let vij = ghost[i] - ghost[j];
            let mu = prm.mu(s.kind[i]) + prm.mu(s.kind[j]);
            let base = m_j * mu / (rho_fluid[i] * rho_fluid[j] * (r2 + eta2));
            let va = viscosity::pair_acceleration(base, r, dist, dwdr, vij, prm.viscosity_central);
            v[i] = dvec2(v[i][0] + va[0], v[i][1] + va[1]);
            let (pj, rj) = (
                p[j] / (rho[j] * rho[j]),
                pressure::artificial_r(p[j], rho[j], prm),
            );
            let term = pressure::pair_term(pi, ri, pj, rj, kernel_w(dist, h), prm);
            let g = m_j * term * dwdr / dist;
            a[i] = dvec2(a[i][0] - g * r[0], a[i][1] - g * r[1]);
        });
    }
    (d, v, a)
}

/// The largest difference over the largest magnitude.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 0.0, "nothing to compare");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn flat(v: &[DVec2]) -> Vec<f64> {
    v.iter().flat_map(|p| p.to_array()).collect()
}

fn check(name: &str, s: &Sample) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| stages(s));
    let b = three.install(|| stages(s));
    assert!(a == b, "{name}: the sums depend on the number of threads");
    let (d, v, acc) = direct(s, &a);
    // Round-off of sums of ~20 terms taken in another order: some 1e-15 of
    // the largest term; 1e-12 leaves room and still catches a wrong sign, a
    // wrong mass or a pair counted twice or not at all.
    let errs = [
        ("density", rel(&a.0, &d)),
        ("viscosity", rel(&flat(&a.1), &flat(&v))),
        ("pressure", rel(&flat(&a.4), &flat(&acc))),
    ];
    for (what, e) in errs {
        eprintln!("{name}: {what} off the direct sums by {e:.2e} of the largest");
        assert!(e < 1e-12, "{name}: {what} off the direct sums by {e:.2e}");
    }
}

#[test]
fn each_pair_once_gives_the_sums_of_each_side() {
    // Walls, cytoplasm, membrane (a mass of its own) and a ring across the
    // periodic seam in x.
    let shear = sample(
        include_str!("../cases/shear-coarse.toml"),
        &["cell.0.center=[0.3, 2.0]", "fluid.viscosity_ratio=5"],
    );
    check("shear", &shear);
    // Periodic in y as well: pairs across that seam reach rows that are not
    // the next one.
    let tg = sample(include_str!("../cases/taylor-green.toml"), &[]);
    check("taylor-green", &tg);
}
