//! Where the shear cell's density error comes from (docs/cell.md "Where the
//! density error sits"): the coarse shear twin's sheared fluid without its
//! cell keeps the density within a few hundredths of a percent, and the
//! same fluid with the cell, far from the membrane, is off by percents. So
//! the error of the bulk fluid is what the cell stirs into it, not the fluid
//! solver's in plain shear.

use rbc_sph::run::{run, Row, RunOptions};
use rbc_sph::Scene;

/// The coarse shear twin's text, without its `[[cell]]` table when `cell` is false.
fn twin(cell: bool) -> String {
    let text = include_str!("../cases/shear-coarse.toml");
    if cell {
        return text.to_string();
    }
    let mut out = String::new();
    let mut skip = false;
    for line in text.lines() {
        if line.starts_with("[[cell]]") {
            skip = true;
            continue;
        }
        if skip && line.starts_with('[') {
            skip = false;
        }
        if !skip {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn rows(cell: bool, c: f64, until: f64) -> Vec<Row> {
    let scene = Scene::from_str(
        &twin(cell),
        "shear-coarse.toml",
        &[format!("fluid.sound_speed={c}")],
    )
    .unwrap();
    assert_eq!(scene.file.cell.len(), usize::from(cell));
    run(
        &scene,
        &RunOptions {
            until: Some(until),
            ..Default::default()
        },
    )
    .unwrap()
    .rows
}

#[test]
fn the_cell_not_the_sheared_fluid_makes_the_bulk_density_error() {
    // Both at the cell scene's own sound speed (the rule's membrane term
    // sets it; without a cell the rule would give another c).
    let cell_scene = Scene::from_str(&twin(true), "shear-coarse.toml", &[]).unwrap();
    let c = cell_scene.sound_speed;
    let alone = rows(false, c, 4.0)
        .iter()
        .map(|r| r.flow.max_density_error)
        .fold(0.0, f64::max);
    assert!(
        rows(false, c, 0.1)
            .iter()
            .all(|r| r.density_regions.is_none()),
        "no membrane, no regions"
    );
    // Far from the membrane, after the start-up (kt 2-4).
    let away = rows(true, c, 4.0)
        .iter()
        .filter(|r| r.time > 2.0)
        .map(|r| r.density_regions.expect("a cell scene has regions").away)
        .fold(0.0, f64::max);
    eprintln!("sheared fluid alone {alone:.3e}; with the cell, 2h and more from it {away:.3e}");
    // Measured: 3.8e-4 alone (the same to kt = 10) against 2.2e-2 away from
    // the cell, 59 times as much. The bounds: the fluid alone well inside
    // the ~1 % the sound-speed rule aims at, and the cell's fluid at least
    // ten times worse.
    assert!(alone < 1e-3, "sheared fluid alone: {alone:.3e}");
    assert!(
        away > 10.0 * alone,
        "away {away:.3e} against alone {alone:.3e}"
    );
}

/// `resolution.relax_steps` spreads the seeded fluid toward uniform density
/// and touches nothing else: the membrane nodes and walls stay where they
/// were seeded, to the bit, every fluid particle stays on its side of the
/// membrane, and the fluid's largest density error at t = 0 falls from the
/// seeding's 36 % (sites kept as close as 0.3 dx to the contour) to under
/// 1 % (measured 0.82 % after 400 iterations).
#[test]
fn relaxing_the_seeded_lattice_moves_only_the_fluid() {
    use rbc_sph::analysis::{leakage, ring_polygon};
    use rbc_sph::scene::seed;
    use rbc_sph::state::Kind;
    let load = |ov: &[&str]| {
        let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
        Scene::from_str(&twin(true), "shear-coarse.toml", &ov).unwrap()
    };
    let (plain, relaxed) = (load(&[]), load(&["resolution.relax_steps=400"]));
    let geo = seed::geometry(&plain);
    let (a, rings) = seed::seed(&plain);
    let (b, _) = seed::seed(&relaxed);
    assert_eq!(a.kind, b.kind, "the same particles");
    let mut moved = 0;
    for i in 0..a.len() {
        let fixed = a.kind[i] == Kind::Membrane as u32 || a.kind[i] == Kind::Wall as u32;
        if fixed {
            assert_eq!(
                a.pos[i], b.pos[i],
                "particle {i} of kind {} moved",
                a.kind[i]
            );
        } else if a.pos[i] != b.pos[i] {
            moved += 1;
        }
    }
    assert!(moved > a.len() / 2, "only {moved} fluid particles moved");
    let slots = b.slots();
    let polys: Vec<_> = rings
        .iter()
        .map(|r| ring_polygon(&geo, r, &slots, &b))
        .collect();
    assert_eq!(
        leakage(&geo, &polys, &b),
        0,
        "a fluid particle crossed the membrane"
    );
    // The t = 0 densities of both (the summary's `seeded_density_error`,
    // one density pass over the initial state).
    let seeded_error = |scene: &Scene| {
        let o = run(
            scene,
            &RunOptions {
                until: Some(0.01),
                ..Default::default()
            },
        )
        .unwrap();
        o.summary.metrics.seeded_density_error
    };
    let (ea, eb) = (seeded_error(&plain), seeded_error(&relaxed));
    eprintln!("t = 0 density error: seeded {ea:.4}, relaxed {eb:.4}");
    assert!(ea > 0.2, "the seeding's own error: {ea}");
    assert!(eb < 0.01, "after relaxing: {eb}");
}

/// The coarse contraction with the paper's scheme (no positive-pressure
/// artificial stress) loses cytoplasm through the membrane by U_m t/a = 0.65
/// from the lattice as seeded, and keeps it from the relaxed lattice.
/// Measured to U_m t/a = 1 from three starts (on the axis, 1e-7 a along it,
/// 1e-5 a and -1e-4 a off it): 2 particles out each time as seeded, none
/// after 400 relaxation iterations; the area change -4.2 % against -1.5 %.
#[test]
fn a_relaxed_start_keeps_the_coarse_contractions_cytoplasm_in() {
    let go = |relax: &str| {
        let ov = vec![
            "fluid.artificial_stress_positive=0".to_string(),
            format!("resolution.relax_steps={relax}"),
        ];
        let scene = Scene::from_str(
            include_str!("../cases/contraction-coarse.toml"),
            "contraction-coarse.toml",
            &ov,
        )
        .unwrap();
        let o = run(&scene, &RunOptions::default()).unwrap();
        let c = &o.summary.metrics.cells[0];
        (c.max_leakage, c.area_change)
    };
    let (seeded, relaxed) = (go("0"), go("400"));
    eprintln!("as seeded: {seeded:?}; relaxed: {relaxed:?}");
    assert_eq!(relaxed.0, 0, "the relaxed start leaked: {relaxed:?}");
    // The control: without the relaxation this scene does leak, so the
    // check above is the relaxation's doing.
    assert!(seeded.0 > 0, "the seeded start no longer leaks: {seeded:?}");
    assert!(
        relaxed.1.abs() < seeded.1.abs(),
        "{relaxed:?} against {seeded:?}"
    );
}
