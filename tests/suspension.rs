//! `[suspension]`: cells placed at a hematocrit, reproducibly, clear of one
//! another and of the walls; bad keys are one-line errors naming them.

use rbc_sph::scene::seed::{self, distance_to_polygon, perimeter_area};
use rbc_sph::scene::suspension::fluid_area;
use rbc_sph::{Error, Scene};

const CASE: &str = include_str!("../cases/suspension/channel-coarse.toml");

fn scene(ov: &[&str]) -> rbc_sph::Result<Scene> {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    Scene::from_str(CASE, "cases/suspension/channel-coarse.toml", &ov)
}

/// The placed cells' rest area over the fluid's area is the hematocrit
/// asked, to within one cell (the count is rounded), and every membrane keeps
/// `gap` = 2 dx from every other and from the walls, measured here on the
/// seeded rings.
#[test]
fn lattice_placement_reaches_the_hematocrit_with_the_gap() {
    let sc = scene(&[]).unwrap();
    let (state, rings) = seed::seed(&sc);
    let cell_area = rings[0].area0;
    let h_t = rings.iter().map(|r| r.area0).sum::<f64>() / fluid_area(&sc.file, sc.raster.as_ref());
    assert_eq!(rings.len(), 25, "round(0.3 × 72 / {cell_area:.4})");
    assert!(
        (h_t - 0.3).abs() <= cell_area / fluid_area(&sc.file, sc.raster.as_ref()),
        "H_T = {h_t}"
    );
    let polys = gaps_kept(&sc, &state, &rings, 2.0);
    // The mass balance of the seeding holds for every cell.
    let per = perimeter_area(&polys[0]).1;
    assert!((per / cell_area - 1.0).abs() < 1e-9);
}

/// The seeded membranes as polygons, after checking that each keeps `gap`
/// dx from the walls and from every other membrane.
fn gaps_kept(
    sc: &Scene,
    state: &rbc_sph::state::State,
    rings: &[rbc_sph::state::Ring],
    gap: f64,
) -> Vec<Vec<rbc_sph::state::DVec2>> {
    let geo = seed::geometry(sc);
    let slots = state.slots();
    let polys: Vec<_> = rings
        .iter()
        .map(|r| rbc_sph::analysis::ring_polygon(&geo, r, &slots, state))
        .collect();
    let g = gap * sc.dx();
    for (i, a) in polys.iter().enumerate() {
        for p in a {
            assert!(p.y >= g * (1.0 - 1e-9) && p.y <= sc.file.domain.height - g * (1.0 - 1e-9));
        }
        for b in polys.iter().skip(i + 1) {
            let c = b[0];
            let local = |q: rbc_sph::state::DVec2| c + geo.delta(q, c);
            let (a, b): (Vec<_>, Vec<_>) = (
                a.iter().map(|&q| local(q)).collect(),
                b.iter().map(|&q| local(q)).collect(),
            );
            let d = a
                .iter()
                .map(|&q| distance_to_polygon(&b, q))
                .fold(f64::MAX, f64::min);
            assert!(d >= g * (1.0 - 1e-9), "membranes {d:.4} apart, gap {g}");
        }
    }
    polys
}

/// The nested lattice packs H = 0.45 in the study's 6a channel at its 1.5
/// dx gaps, where the plain lattice reaches 0.37 (30 of 37 cells): a row's
/// rims sit in the next row's dimples. Every membrane keeps the gap, which
/// also holds cells about half a period apart, whose nodes a check node by
/// node once split across two images.
#[test]
fn nested_lattice_packs_045_with_the_gap() {
    let study = include_str!("../cases/suspension/study.toml");
    let ov: Vec<String> = [
        "domain.height=6",
        "suspension.hematocrit=0.45",
        "suspension.placement=\"nested\"",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let sc = Scene::from_str(study, "cases/suspension/study.toml", &ov).unwrap();
    let (state, rings) = seed::seed(&sc);
    let fluid = fluid_area(&sc.file, sc.raster.as_ref());
    let h_t = rings.iter().map(|r| r.area0).sum::<f64>() / fluid;
    assert!((h_t - 0.45).abs() <= rings[0].area0 / fluid, "H_T = {h_t}");
    gaps_kept(&sc, &state, &rings, 1.5);
    let plain = Scene::from_str(study, "cases/suspension/study.toml", &ov[..2]);
    assert!(plain.is_err(), "the plain lattice packs 0.45 at 6a too");
}

/// A seed gives the same placement every time; another seed another one.
#[test]
fn placement_is_reproducible_by_seed() {
    let centres = |ov: &[&str]| -> Vec<[f64; 2]> {
        scene(ov)
            .unwrap()
            .file
            .cell
            .iter()
            .map(|c| c.center)
            .collect()
    };
    assert_eq!(centres(&[]), centres(&[]));
    assert_ne!(centres(&[]), centres(&["suspension.seed=2"]));
    let random = [
        "suspension.placement=\"random\"",
        "suspension.hematocrit=0.1",
    ];
    let r1 = centres(&random);
    assert_eq!(r1.len(), 8, "round(0.1 × 72 / A)");
    assert_eq!(r1, centres(&random));
}

/// The stiffened share is the share asked, chosen by the seed.
#[test]
fn stiff_fraction_stiffens_that_share() {
    let sc = scene(&[
        "suspension.stiff_fraction=0.2",
        "suspension.stiff_bending_scale=5",
        "suspension.stiff_shear_scale=5",
    ])
    .unwrap();
    let stiff = sc
        .file
        .cell
        .iter()
        .filter(|c| c.stiffness_scale == 5.0 && c.shear_scale == 5.0)
        .count();
    assert_eq!(stiff, 5, "0.2 × 25");
    let soft = sc.file.cell.iter().filter(|c| c.shear_scale == 1.0).count();
    assert_eq!(soft, 20);
    // Spread over the distances to the walls: the two groups start as far
    // from the walls on the mean, to 10 % (random sites put them 0.92 a
    // against 1.62 a in the margination scene before this rule).
    let h = sc.file.domain.height;
    let mean_wall = |stiff: bool| {
        let d: Vec<f64> = sc
            .file
            .cell
            .iter()
            .filter(|c| (c.shear_scale == 5.0) == stiff)
            .map(|c| c.center[1].min(h - c.center[1]))
            .collect();
        d.iter().sum::<f64>() / d.len() as f64
    };
    let (s, n) = (mean_wall(true), mean_wall(false));
    assert!((s / n - 1.0).abs() < 0.1, "stiff {s:.3} a, normal {n:.3} a");
    // The rings carry the factor the springs stage reads.
    let (_, rings) = seed::seed(&sc);
    assert_eq!(rings.iter().filter(|r| r.shear_scale == 5.0).count(), 5);
}

/// Out-of-range keys, a packing that cannot be met and cells given twice
/// are one-line errors naming the key.
#[test]
fn bad_suspensions_are_one_line_errors_naming_the_key() {
    let key_of = |ov: &[&str]| match scene(ov) {
        Err(e @ Error::Scene { .. }) => {
            let text = e.to_string();
            assert_eq!(text.lines().count(), 1, "{text}");
            match e {
                Error::Scene { key, .. } => key,
                _ => unreachable!(),
            }
        }
        other => panic!("{ov:?}: {other:?}"),
    };
    assert_eq!(
        key_of(&["suspension.hematocrit=0.7"]),
        "suspension.hematocrit"
    );
    assert_eq!(
        key_of(&["suspension.hematocrit=0"]),
        "suspension.hematocrit"
    );
    assert_eq!(
        key_of(&["suspension.hematocrit=0.55"]),
        "suspension.hematocrit",
    );
    assert_eq!(
        key_of(&["suspension.placement=\"random\"", "suspension.tries=50"]),
        "suspension.hematocrit"
    );
    assert_eq!(
        key_of(&["suspension.stiff_fraction=1.5"]),
        "suspension.stiff_fraction"
    );
    assert_eq!(key_of(&["suspension.gap=0.1"]), "suspension.gap");
    assert_eq!(key_of(&["cell=[{center = [3.0, 3.0]}]"]), "suspension");
}

/// The coarse suspension runs in channel flow with no membrane leaking.
#[test]
fn the_coarse_suspension_runs_without_leakage() {
    let sc = scene(&["run.until=0.3", "run.observe_every=0.01"]).unwrap();
    let o = rbc_sph::run::run(&sc, &rbc_sph::run::RunOptions::default()).unwrap();
    let leak = o
        .summary
        .metrics
        .cells
        .iter()
        .map(|c| c.max_leakage)
        .max()
        .unwrap();
    assert_eq!(leak, 0);
    assert_eq!(o.summary.metrics.cells.len(), 25);
    // The suspension's figures over the later half: the cells keep their
    // area to the few per cent the coarse membrane allows, so H_T stays
    // near its seeded value (the rest areas over the fluid's, 25 cells);
    // the cell-free layer starts at the 2 dx gap (0.3 a) and the cells
    // cannot reach a wall in 0.3 a/U.
    let s = o.summary.metrics.suspension.expect("a suspension scene");
    let (_, rings) = seed::seed(&sc);
    let seeded =
        rings.iter().map(|r| r.area0).sum::<f64>() / fluid_area(&sc.file, sc.raster.as_ref());
    assert!((s.tube_hematocrit.mean - seeded).abs() < 0.02, "{s:?}");
    for layer in s.cell_free_layer {
        assert!(layer.mean > 0.1 && layer.mean < 1.0, "{s:?}");
        assert!(layer.standard_error.is_finite(), "{s:?}");
    }
    assert!(s.observations >= 8);
    // The profile's strips tile the box, so their mean is H_T (no blocks).
    let strips = &s.hematocrit_profile.mean;
    let mean = strips.iter().sum::<f64>() / strips.len() as f64;
    assert!((mean / s.tube_hematocrit.mean - 1.0).abs() < 1e-9, "{s:?}");
    // The lattice keeps the cells 2 dx off the walls, where the plasma is
    // slowest, so they outrun the fluid's mean: H_T/H_D < 1 (the Fåhræus
    // effect's geometric cause). The cells and their more viscous
    // cytoplasm slow the flow under the fixed body force: η_rel > 1.
    assert!(s.tube_over_discharge.mean < 1.0, "{s:?}");
    assert!(s.cell_velocity_ratio.mean > 1.0, "{s:?}");
    let eta = s.relative_viscosity.expect("a plane channel");
    assert!(eta.mean > 1.0, "{s:?}");
    assert!(o.rows.iter().all(|r| r.crossing.is_none()));
    assert!(s.margination.is_none(), "no stiffened cells");
}

/// With a stiffened share the summary sets the two groups' distances to
/// the nearer wall side by side: each within the half-width, and at the
/// start (0.2 a/U, before the cells can migrate) the groups sit where the
/// random choice of sites put them, so only their sanity is asserted here;
/// the study's margination run measures the difference.
#[test]
fn stiffened_cells_get_their_own_wall_distance() {
    let sc = scene(&[
        "run.until=0.2",
        "run.observe_every=0.01",
        "suspension.stiff_fraction=0.2",
        "suspension.stiff_shear_scale=5",
    ])
    .unwrap();
    let o = rbc_sph::run::run(&sc, &rbc_sph::run::RunOptions::default()).unwrap();
    let m = o
        .summary
        .metrics
        .suspension
        .unwrap()
        .margination
        .expect("two groups");
    let half = 0.5 * sc.file.domain.height;
    for g in [m.normal, m.stiff] {
        assert!(g.mean > 0.5 && g.mean < half, "{m:?}");
        assert!(g.standard_error.is_finite(), "{m:?}");
    }
    assert!(m.z.is_finite());
}

/// The crossing detector finds a membrane node inside another cell, across
/// the periodic seam too, and nothing in cells apart.
#[test]
fn membrane_crossings_are_found() {
    use rbc_sph::analysis::{membrane_crossing, Crossing};
    use rbc_sph::state::DVec2;
    let sc = scene(&[]).unwrap();
    let geo = seed::geometry(&sc);
    let square = |x: f64, y: f64| -> Vec<DVec2> {
        [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5)]
            .iter()
            .map(|&(a, b)| DVec2::new(x + a, y + b))
            .collect()
    };
    assert_eq!(
        membrane_crossing(&geo, &[square(1.0, 1.0), square(2.0, 1.0)]),
        None
    );
    assert_eq!(
        membrane_crossing(&geo, &[square(1.0, 1.0), square(1.4, 1.2)]),
        Some(Crossing {
            cell: 0,
            node: 2,
            inside: 1
        }),
        "the first square's corner (1.5, 1.5), its node 2, is the first inside the second"
    );
    let length = sc.file.domain.length;
    assert!(
        membrane_crossing(&geo, &[square(length - 0.2, 1.0), square(0.1, 1.1)]).is_some(),
        "the periodic seam"
    );
}
