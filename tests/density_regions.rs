//! Where the shear cell's density error comes from (README "Where the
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
