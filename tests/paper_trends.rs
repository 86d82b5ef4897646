//! The paper's Fig. 8b on the channel's coarse twin, in `cargo test`: a
//! quarter of the bending modulus gives a more pointed rim and a thicker
//! centre (the paper-resolution check is `validate --cells --group
//! channel-variants`, docs/cell.md "The channel's variants").

use rbc_sph::run::{run, RunOptions};
use rbc_sph::Scene;

/// Cell 0's final rim curvature and centre thickness on the coarse channel
/// to U_m t/a = 2, with `overrides`.
fn rim_and_centre(overrides: &[&str]) -> (f64, f64) {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_str(
        include_str!("../cases/channel-coarse.toml"),
        "channel-coarse.toml",
        &ov,
    )
    .unwrap();
    let o = run(
        &scene,
        &RunOptions {
            until: Some(2.0),
            ..Default::default()
        },
    )
    .unwrap();
    let c = &o.summary.metrics.cells[0];
    assert_eq!(c.max_leakage, 0, "{overrides:?} leaked");
    (c.rim_curvature, c.axial_thickness)
}

#[test]
fn a_quarter_of_the_bending_modulus_sharpens_the_rim_and_thickens_the_centre() {
    // Measured at U_m t/a = 2: rim |κ| 8.34 against 6.41 /a (+30 %), centre
    // 0.478 against 0.433 a (+10 %). A 1e-7 a start moved this twin's
    // final-instant figures by up to 1.7 % (README, "The GPU against its CPU
    // twin"), so the bounds ask for half of each change.
    let (rim, centre) = rim_and_centre(&[]);
    let (rim_soft, centre_soft) = rim_and_centre(&["membrane.EB=4.9e-4"]);
    eprintln!(
        "rim {rim_soft:.3} against {rim:.3} /a, centre {centre_soft:.4} against {centre:.4} a"
    );
    assert!(rim_soft > 1.15 * rim, "rim {rim_soft} against {rim}");
    assert!(
        centre_soft > 1.05 * centre,
        "centre {centre_soft} against {centre}"
    );
}
