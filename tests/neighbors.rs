//! The CPU path's ways to visit neighbour pairs, a stored table (small
//! scenes, with or without the wall-wall pairs) and a grid walk in every
//! stage (large ones), give bitwise the same densities, ghost velocities,
//! viscous and pressure accelerations.

use rbc_sph::cpu::grid::{self, Neighbors};
use rbc_sph::cpu::{density, eos, pressure, viscosity, wall};
use rbc_sph::params::Params;
use rbc_sph::scene::{seed, Scene};

#[test]
fn table_and_walk_give_the_same_sums() {
    let scene = Scene::from_str(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
        // A ring across the periodic seam, so seam-crossing rows are walked too.
        &["cell.0.center=[0.3, 2.0]".into()],
    )
    .unwrap();
    let (st, _) = seed::seed(&scene);
    let geo = seed::geometry(&scene);
    let prm = Params::new(&scene);
    let g = grid::Grid::new(&geo, 2.0 * prm.h);
    let (keys, order) = grid::sort(&g, &st.pos);
    let pos = grid::gather(&order, &st.pos);
    let kind = grid::gather(&order, &st.kind);
    let ids = grid::gather(&order, &st.id);
    // A velocity field with some shape, so viscosity is not trivially zero.
    let vel: Vec<[f64; 2]> = pos.iter().map(|p| [p[1].sin(), 0.3 * p[0].cos()]).collect();
    let ranges = grid::cell_ranges(&g, &keys);
    let table = Neighbors::build(&g, &ranges, &pos, prm.h);
    let walk = Neighbors::walking(&g, &ranges, &pos, prm.h);
    assert!(table.stored() && !walk.stored());
    // The table the CPU backend builds: no pairs between two wall particles.
    let mut no_walls = Neighbors::default();
    no_walls.rebuild(&g, &ranges, &pos, Some(&kind), prm.h);
    let (all, kept) = (table.stored_pairs(), no_walls.stored_pairs());
    eprintln!("pairs stored: {all} with the wall-wall pairs, {kept} without");
    assert!(
        kept < all * 95 / 100,
        "the wall-wall pairs are dropped: {kept} of {all} kept"
    );
    let run = |nb: &Neighbors| {
        let n = pos.len();
        let mut rho = vec![prm.rho0; n];
        density::density(nb, &pos, &kind, &prm, &mut rho);
        let mut ghost = vec![[0.0; 2]; n];
        wall::wall_velocity(nb, &pos, &vel, &kind, &mut ghost);
        let mut visc = vec![[0.0; 2]; n];
        viscosity::viscosity(nb, &pos, &ghost, &rho, &kind, &prm, &mut visc);
        let mut p = vec![0.0; n];
        eos::eos(&rho, &kind, &prm, &mut p);
        wall::wall_pressure(nb, &pos, &kind, &prm, &mut rho, &mut p);
        let mut acc = vec![[0.0; 2]; n];
        pressure::pressure(nb, &pos, &rho, &p, &kind, &ids, &[], &prm, &mut acc);
        (rho, ghost, visc, p, acc)
    };
    let (a, b) = (run(&table), run(&walk));
    let c = run(&no_walls);
    assert!(a == c, "the table without wall-wall pairs gives other sums");
    assert!(a.0 == b.0, "densities differ");
    assert!(a.1 == b.1, "ghost velocities differ");
    assert!(a.2 == b.2, "viscous accelerations differ");
    assert!(a.3 == b.3, "pressures differ");
    assert!(a.4 == b.4, "pressure accelerations differ");
    // And they are not all zero (the comparison means something).
    assert!(a.2.iter().any(|v| v[0] != 0.0) && a.4.iter().any(|v| v[1] != 0.0));
}
