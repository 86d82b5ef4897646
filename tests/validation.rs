//! The fluid solver against exact flows (docs/physics.md §7), fast versions of
//! `rbc-sph validate`.

use rbc_sph::run::BackendChoice::Cpu;
use rbc_sph::validate::run_case;

fn steady(name: &str, ov: &[&str]) -> f64 {
    run_case(name, ov, Cpu)
        .unwrap()
        .summary
        .metrics
        .linf_error
        .unwrap()
}

#[test]
fn poiseuille_steady_and_startup_within_bounds() {
    let o = run_case("poiseuille", &[], Cpu).unwrap();
    let m = &o.summary.metrics;
    // Issue bound: steady L∞ ≤ 1 % of the peak with 40 particles across.
    let e = m.linf_error.unwrap();
    assert!(e <= 0.01, "steady error {e}");
    // Start-up profiles at 0.0225, 0.045, 0.1125 L²/ν within 2 % of the peak.
    assert_eq!(m.profile_errors.len(), 3);
    for &(t, e) in &m.profile_errors {
        assert!(e <= 0.02, "profile error {e} at t = {t}");
    }
    // Mass exactly conserved, no particle through a wall.
    assert_eq!(m.mass[0], m.mass[1]);
    assert_eq!(m.wall_crossings, 0);
}

#[test]
fn poiseuille_error_falls_with_resolution() {
    let e10 = steady("poiseuille", &["resolution.dx=0.1", "domain.length=0.8"]);
    let e20 = steady("poiseuille", &["resolution.dx=0.05", "domain.length=0.4"]);
    let e40 = steady("poiseuille", &[]);
    assert!(
        e20 < e10 && e40 < e20,
        "errors {e10} {e20} {e40} do not fall"
    );
}

#[test]
fn couette_steady_within_bound_at_three_resolutions() {
    // The Couette error does not fall with dx at fixed h/dx (docs/validation.md: it is the
    // lattice-sum error, set by h/dx); it must stay under 1 % at every level.
    for (dx, len) in [("0.1", "0.8"), ("0.05", "0.4"), ("0.025", "0.25")] {
        let e = steady(
            "couette",
            &[
                &format!("resolution.dx={dx}"),
                &format!("domain.length={len}"),
            ],
        );
        assert!(e <= 0.01, "dx = {dx}: steady error {e}");
    }
}

#[test]
fn couette_converges_in_dx_at_a_wide_kernel() {
    // At h/dx = 2.0 the walls' lattice-sum floor lies below 0.05 % and the
    // steady error is first order in dx (docs/validation.md: 0.366 % and
    // 0.179 % at 10 and 20 across). First order halves it per halving of dx;
    // 0.6 leaves room for the floor's share. At the scenes' h/dx = 1.2 the
    // same halving raises it by 10 %, so this is the kernel width's doing.
    let ov = |dx: &str, len: &str| {
        steady(
            "couette",
            &[
                &format!("resolution.dx={dx}"),
                &format!("domain.length={len}"),
                "resolution.h_over_dx=2.0",
            ],
        )
    };
    let (e10, e20) = (ov("0.1", "1.3"), ov("0.05", "0.65"));
    assert!(e20 < 0.6 * e10, "errors {e10} → {e20}: not first order");
}

#[test]
fn fluid_at_rest_stays_at_rest() {
    let o = run_case("rest", &[], Cpu).unwrap();
    let m = &o.summary.metrics;
    assert!(o.summary.steps >= 10_000, "{} steps", o.summary.steps);
    assert!(
        m.max_speed_over_c < 1e-3,
        "spurious speed {} c",
        m.max_speed_over_c
    );
    assert!(
        m.max_density_error < 0.01,
        "density error {}",
        m.max_density_error
    );
    assert_eq!(m.mass[0], m.mass[1]);
    assert_eq!(m.wall_crossings, 0);
}

#[test]
fn edac_keeps_the_taylor_green_vortex_that_the_paper_scheme_loses() {
    // Re = 100 at 50 × 50 to t = 1 (about 3 s here). The paper's scheme
    // breaks the vortex up by t ≈ 0.15 and misses the decay by 91 % at
    // t = 1 (docs/validation.md); EDAC with its transport velocity measured
    // a decay error of 0.7 % and a largest velocity error of 1.5 % here
    // (0.8 % at 100 × 100, docs/schemes.md). Bounds: the 2 % on the
    // decay, and twice the 100 × 100 field bound of 5 % at half its
    // resolution.
    let o = run_case(
        "taylor-green",
        &["resolution.dx=0.02", "fluid.scheme=\"edac\""],
        Cpu,
    )
    .unwrap();
    let m = &o.summary.metrics;
    let (decay, field) = (m.decay_error.unwrap(), m.linf_error.unwrap());
    assert!(decay <= 0.02, "decay error {decay} at t = 1");
    assert!(field <= 0.10, "largest velocity error {field} at t = 1");
    // Without an EOS nothing but the push's rest volumes undoes a slow
    // compression (docs/schemes.md, "The push's volumes"): at t = 1 the
    // root-mean-square density error measured 0.75 % here (2.45 % with the
    // summed volumes m/ρ, which leave it). Bound: the 1 %.
    let rms = o.rows.last().unwrap().flow.rms_density_error;
    assert!(rms <= 0.01, "root-mean-square density error {rms} at t = 1");
}

#[test]
fn edac_channel_flows_no_worse_than_the_paper_scheme() {
    // The steady errors at 40 across (about 15 s here): the issue asks the
    // modern scheme to be no worse than the paper's. Measured: Poiseuille
    // 0.542 % with EDAC's push (kernel 0.75 h, rest volumes), 0.574 % with
    // the paper's scheme (0.824 % with Adami's push kernel h); Couette
    // 0.197 % and 0.236 % (docs/schemes.md).
    for flow in ["poiseuille", "couette"] {
        let paper = steady(flow, &[]);
        let edac = steady(flow, &["fluid.scheme=\"edac\""]);
        assert!(
            edac <= paper,
            "{flow}: EDAC's steady error {edac} above the paper scheme's {paper}"
        );
    }
}
