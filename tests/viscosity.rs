//! The two viscous pair forces (`fluid.viscosity_form`): Morris' (eq. 2.15)
//! is along `v_ij`, so a disk of fluid turning as a whole feels a torque from
//! its own viscosity; the central form is along `r_ij`, so it feels none,
//! but on a square lattice it misjudges a shear's Laplacian.

use rbc_sph::cpu::grid::{self, Neighbors};
use rbc_sph::cpu::viscosity;
use rbc_sph::params::Params;
use rbc_sph::scene::{seed, Scene};
use rbc_sph::state::Kind;
use rbc_sph::state::{dvec2, DVec2};

/// A disk of fluid, 12 dx in radius, in the middle of the periodic
/// Taylor-Green box (no walls, no pair across the seam), turning rigidly at
/// ω = 1 about its centre plus a quadratic shear `u = y²` whose Laplacian is
/// (2, 0). Returns (torque of the viscous forces about the centre over the
/// disk's I ω μ/ρ scale, bulk Laplacian estimate at the centre).
fn disk(form: &str) -> (f64, DVec2) {
    let scene = Scene::from_str(
        include_str!("../cases/taylor-green.toml"),
        "taylor-green.toml",
        &[format!("fluid.viscosity_form=\"{form}\"")],
    )
    .unwrap();
    let prm = Params::new(&scene);
    let geo = seed::geometry(&scene);
    let dx = scene.dx();
    let c = dvec2(0.5, 0.5);
    let mut pos = Vec::new();
    for i in -12i32..=12 {
        for j in -12i32..=12 {
            let p = dvec2(c[0] + (i as f64 + 0.5) * dx, c[1] + (j as f64 + 0.5) * dx);
            if ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() < 12.0 * dx {
                pos.push(p);
            }
        }
    }
    let g = grid::Grid::new(&geo, 2.0 * prm.h);
    let (keys, order) = grid::sort(&g, &pos);
    let pos = grid::gather(&order, &pos);
    let kind = vec![Kind::Plasma as u32; pos.len()];
    let rho = vec![prm.rho0; pos.len()];
    let nb = Neighbors::build(&g, &grid::cell_ranges(&g, &keys), &pos, prm.h);
    let accel = |vel: &[DVec2]| {
        let mut a = vec![DVec2::ZERO; pos.len()];
        viscosity::viscosity(&nb, &pos, vel, &rho, &kind, &prm, &mut a);
        a
    };
    // Rigid rotation: torque Σ m (x a_y - y a_x) about the centre.
    let rot: Vec<DVec2> = pos
        .iter()
        .map(|p| dvec2(-(p[1] - c[1]), p[0] - c[0]))
        .collect();
    let a = accel(&rot);
    let (mut torque, mut inertia) = (0.0, 0.0);
    for (p, a) in pos.iter().zip(&a) {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        torque += prm.mass * (x * a[1] - y * a[0]);
        inertia += prm.mass * (x * x + y * y);
    }
    let nu = prm.mu_plasma / prm.rho0;
    // Quadratic shear: the particle nearest the centre sees a full neighbourhood.
    let shear: Vec<DVec2> = pos
        .iter()
        .map(|p| dvec2((p[1] - c[1]).powi(2), 0.0))
        .collect();
    let a = accel(&shear);
    let k = (0..pos.len())
        .min_by(|&i, &j| {
            let d = |p: DVec2| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
            d(pos[i]).total_cmp(&d(pos[j]))
        })
        .unwrap();
    (torque / (inertia * nu), dvec2(a[k][0] / nu, a[k][1] / nu))
}

#[test]
fn central_viscosity_exerts_no_torque_and_morris_resists_rotation() {
    let (t_morris, lap_morris) = disk("morris");
    let (t_central, lap_central) = disk("central");
    eprintln!("torque/(I ν ω): morris {t_morris:e}, central {t_central:e}; ∇²u: {lap_morris:?}, {lap_central:?}");
    // Rigid rotation has no viscous stress: the central form's pair forces,
    // being along r_ij, sum to zero torque (round-off).
    assert!(t_central.abs() < 1e-9, "central form: torque {t_central:e}");
    // Morris' forces along v_ij brake the turning disk (a torque against ω)
    // that is not round-off: a boundary effect of the kernel's width.
    assert!(
        t_morris < -1.0,
        "Morris form: torque {t_morris:e} should oppose the rotation"
    );
    // Morris' form needs only the lattice's second moment, which a square
    // lattice has exactly: ∇²u = (2, 0) to 3 % (the 0.01 h² regularisation and
    // the kernel's lattice sum; measured 1.9 %).
    assert!(
        (lap_morris[0] / 2.0 - 1.0).abs() < 0.03 && lap_morris[1].abs() < 1e-9,
        "morris: ∇²u = {lap_morris:?}, expected (2, 0)"
    );
    // The central form needs the fourth moment, which a square lattice does
    // not have isotropically: for a shear along a lattice axis it reads low
    // (measured 21 %), which is why it is an option, not the default.
    assert!(
        lap_central[0] < 0.9 * 2.0 && lap_central[0] > 0.7 * 2.0 && lap_central[1].abs() < 1e-9,
        "central: ∇²u = {lap_central:?}; expected 10-30 % under (2, 0) on a square lattice"
    );
}
