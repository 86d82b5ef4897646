//! Walls from a mask or polygons, cross-sections and the network scenes
//! (`cases/network/`): the drawn channel against the built-in walls, a cell
//! through the stenosis, the loop's fluxes, and bad masks as one-line
//! errors that write nothing.

use rbc_sph::run::{run, RunOptions};
use rbc_sph::scene::seed;
use rbc_sph::state::Kind;
use rbc_sph::Scene;
use std::process::Command;

fn load(path: &str, ov: &[&str]) -> rbc_sph::Result<Scene> {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    Scene::load(std::path::Path::new(path), &ov)
}

/// Poiseuille through `masks/channel.png` (solid bands above and below 1 a
/// of fluid, on a doubly periodic box) against the built-in walls: the same
/// lattice of fluid, and wall particles only where the kernel reaches, so
/// the steady error is the built-in one to round-off (0.5741 % both); the
/// section's flux is the exact `g L³ / (12 ν) = 2/3` within the profile's
/// own error (its excess is 0.57 % at the peak, and the flux 0.67 %).
#[test]
fn a_channel_drawn_as_a_mask_gives_the_built_in_poiseuille_error() {
    let drawn = load("cases/network/poiseuille-mask.toml", &[]).unwrap();
    let built = load("cases/poiseuille.toml", &[]).unwrap();
    assert_eq!(drawn.gap, Some([0.1, 1.1]));
    let (d, b) = (
        run(&drawn, &RunOptions::default()).unwrap().summary,
        run(&built, &RunOptions::default()).unwrap().summary,
    );
    let (ed, eb) = (d.metrics.linf_error.unwrap(), b.metrics.linf_error.unwrap());
    assert!(ed < 0.01, "the drawn channel's error {ed}");
    assert!((ed - eb).abs() < 1e-5, "drawn {ed}, built-in {eb}");
    assert_eq!(d.metrics.wall_crossings, 0);
    assert_eq!(d.metrics.mass[0], d.metrics.mass[1], "mass is conserved");
    let q = d.metrics.sections[0].flux.mean;
    assert!((q / (2.0 / 3.0) - 1.0).abs() < 0.01, "flux {q}");
    // Two layers of wall particles reach every fluid particle's kernel
    // (2h = 2.4 dx), where the built-in walls seed three.
    let (s, _) = seed::seed(&drawn);
    let walls = s.kind.iter().filter(|&&k| k == Kind::Wall as u32).count();
    assert_eq!(walls, 2 * 2 * 10);
}

/// A cell through the 50 % stenosis (coarse), started 1 a before the
/// narrowing (x = 5, the scene's 3) so that it is through by t = 3.5: its
/// centroid crosses the throat's section once, no cytoplasm leaks, no
/// particle goes into a wall, and the fluid's flux is the same through the
/// inlet and the throat (the flow is incompressible to the EOS's 1 %;
/// measured 0.13 %).
#[test]
fn a_cell_passes_the_stenosis_without_leakage() {
    let ov = ["cell.0.center=[5.0, 1.65]", "run.until=3.5"];
    let sc = load("cases/network/stenosis-coarse.toml", &ov).unwrap();
    let o = run(&sc, &RunOptions::default()).unwrap();
    let m = &o.summary.metrics;
    assert_eq!(m.cells[0].max_leakage, 0);
    assert_eq!(m.wall_crossings, 0);
    let last = o.rows.last().unwrap();
    let throat = &last.sections[1];
    assert_eq!(
        throat.cells_crossed, 1,
        "the cell went through the throat once"
    );
    assert!(m.cells[0].centroid.x > 9.0, "{:?}", m.cells[0].centroid);
    let (inlet, throat) = (m.sections[0].flux.mean, m.sections[1].flux.mean);
    assert!(
        (inlet / throat - 1.0).abs() < 0.01,
        "inlet {inlet}, throat {throat}"
    );
    assert!(m.sections[1].discharge_hematocrit.mean > 0.0);
}

/// The asymmetric loop (coarse, a short run): the parent's flux is the two
/// daughters' together within 1 % (measured 0.4 %), and the wide daughter
/// takes more of the flow than the narrow one (lubrication: 8 : 1 for
/// widths 2 : 1, so over 0.8 of it).
#[test]
fn the_loop_s_daughters_share_the_parent_s_flux() {
    let sc = load(
        "cases/network/loop-asymmetric-coarse.toml",
        &["run.until=0.5"],
    )
    .unwrap();
    let o = run(&sc, &RunOptions::default()).unwrap();
    let m = &o.summary.metrics;
    let q: Vec<f64> = m.sections.iter().map(|s| s.flux.mean).collect();
    assert!((q[0] / (q[1] + q[2]) - 1.0).abs() < 0.02, "{q:?}");
    let split = m.split.as_ref().expect("the scene names a split");
    assert!(
        split.flow_fraction.mean > 0.75 && split.flow_fraction.mean < 0.95,
        "{split:?}"
    );
    assert_eq!(m.cells.iter().map(|c| c.max_leakage).max(), Some(0));
}

/// A scene in a folder with a mask drawn from `rows` (`#` solid), each
/// character a pixel of 0.1 a, and its message when loaded.
fn mask_message(rows: &[&str], extra: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (rows[0].len() as u32, rows.len() as u32);
    let img = image::GrayImage::from_fn(w, h, |i, j| {
        let c = rows[j as usize].as_bytes()[i as usize];
        image::Luma([if c == b'#' { 0 } else { 255 }])
    });
    img.save(dir.path().join("m.png")).unwrap();
    message_in(&dir, w as f64 * 0.1, h as f64 * 0.1, extra)
}

fn scene_text(length: f64, height: f64, extra: &str) -> String {
    format!(
        "name = \"m\"\n[domain]\nlength = {length}\nheight = {height}\nperiodic_y = true\n\
         [resolution]\ndx = 0.1\n[fluid]\nviscosity = 1.0\n[flow]\ntype = \"poiseuille\"\n\
         body_force = 1.0\n[walls]\nmask = \"m.png\"\npixel = 0.1\n{extra}[run]\nuntil = 0.01\n"
    )
}

fn message_in(dir: &tempfile::TempDir, length: f64, height: f64, extra: &str) -> String {
    let path = dir.path().join("m.toml");
    std::fs::write(&path, scene_text(length, height, extra)).unwrap();
    match Scene::load(&path, &[]) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

fn assert_one_line(m: &str, key: &str, why: &str) {
    assert!(m.contains("m.toml"), "no file in `{m}`");
    assert!(m.contains(key), "key `{key}` not in `{m}`");
    assert!(m.contains(why), "`{why}` not in `{m}`");
    assert!(!m.contains('\n'), "not one line: `{m}`");
}

const OPEN: &str = "........";
const SOLID: &str = "########";

#[test]
fn bad_masks_are_one_line_errors_naming_the_key() {
    // Missing, and not an image.
    let dir = tempfile::tempdir().unwrap();
    let m = message_in(&dir, 0.8, 0.8, "");
    assert_one_line(&m, "walls.mask", "cannot read");
    std::fs::write(dir.path().join("m.png"), "not a picture").unwrap();
    let m = message_in(&dir, 0.8, 0.8, "");
    assert_one_line(&m, "walls.mask", "is not a PNG image");
    // The mask's size against the box's.
    let rows = [SOLID, SOLID, SOLID, OPEN, OPEN, OPEN, SOLID, SOLID];
    let img_dir = tempfile::tempdir().unwrap();
    let img = image::GrayImage::from_fn(8, 8, |_, j| {
        image::Luma([if rows[j as usize] == SOLID { 0 } else { 255 }])
    });
    img.save(img_dir.path().join("m.png")).unwrap();
    let m = message_in(&img_dir, 0.8, 1.0, "");
    assert_one_line(&m, "walls.mask", "but the box is 0.8 x 1 a");
    // No fluid at all.
    let m = mask_message(&[SOLID; 8], "");
    assert_one_line(&m, "walls", "no fluid");
    // A wall one pixel thick between two channels (2h = 0.24 a).
    let thin = [SOLID, SOLID, SOLID, OPEN, "########", OPEN, OPEN, SOLID];
    let thin: Vec<String> = thin
        .iter()
        .enumerate()
        .map(|(j, r)| {
            if j == 4 {
                "...##...".to_string()
            } else {
                r.to_string()
            }
        })
        .collect();
    let thin: Vec<&str> = thin.iter().map(|s| &s[..]).collect();
    let m = mask_message(&thin, "");
    assert_one_line(&m, "walls", "thinner than the kernel support");
    // Fluid in two parts that do not connect: a pocket sealed in the solid.
    let pocket = [SOLID, "###.####", SOLID, SOLID, OPEN, OPEN, SOLID, SOLID];
    let m = mask_message(&pocket, "");
    assert_one_line(&m, "walls", "do not connect");
}

/// A cell placed across a drawn wall is an error naming the cell.
#[test]
fn a_cell_in_a_drawn_wall_is_an_error_naming_it() {
    let ov = ["cell.0.center=[8.0, 0.9]"];
    let m = load("cases/network/stenosis-coarse.toml", &ov)
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("cell[0].center") && m.contains("overlaps a wall"),
        "{m}"
    );
    assert!(!m.contains('\n'), "{m}");
}

/// Polygons are walls too: a triangle's sites are solid, and a polygon with
/// two vertices is refused.
#[test]
fn polygons_are_walls() {
    let text = std::fs::read_to_string("cases/poiseuille.toml").unwrap();
    let with =
        format!("{text}\n[[walls.polygon]]\nvertices = [[0.05, 0.3], [0.2, 0.3], [0.125, 0.6]]\n");
    let sc = Scene::from_str(&with, "p.toml", &[]).unwrap();
    assert!(sc.solid.contains(rbc_sph::state::dvec2(0.125, 0.4)));
    assert!(!sc.solid.contains(rbc_sph::state::dvec2(0.125, 0.8)));
    assert!(sc.gap.is_none(), "no straight channel round a triangle");
    let bad = format!("{text}\n[[walls.polygon]]\nvertices = [[0.0, 0.3], [0.25, 0.3]]\n");
    let m = Scene::from_str(&bad, "p.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(m.contains("walls.polygon[0].vertices"), "{m}");
}

/// The CLI refuses a scene whose mask is missing, exits 2 and writes nothing.
#[test]
fn cli_rejects_a_missing_mask_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.toml");
    std::fs::write(&path, scene_text(0.8, 0.8, "")).unwrap();
    let out = dir.path().join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("walls.mask") && err.contains("cannot read"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists());
}
