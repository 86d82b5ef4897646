//! The Plan simulates only the effects a scene calls for, and its Δt comes
//! from the limits of exactly those effects.

use rbc_sph::plan::{Plan, Stage};
use rbc_sph::scene::{seed, Scene};
use std::process::Command;

fn plan_of(text: &str, ov: &[&str]) -> Plan {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    let s = Scene::from_str(text, "case.toml", &ov).unwrap();
    let geo = seed::geometry(&s);
    let (st, rings) = seed::seed(&s);
    Plan::new(&s, &rings, &st, &geo)
}

fn names(p: &Plan) -> Vec<&'static str> {
    p.limits.iter().map(|l| l.name).collect()
}

#[test]
fn stages_follow_the_effects() {
    let channel = include_str!("../cases/channel-coarse.toml");
    let with = plan_of(channel, &[]);
    assert!(with.stages.contains(&Stage::Skalak) && with.stages.contains(&Stage::Bending));
    assert!(with.stages.contains(&Stage::BodyForce) && with.stages.contains(&Stage::WallPressure));
    assert_eq!(
        names(&with),
        ["viscous", "acoustic", "body_force", "springs", "bending"]
    );
    // No bending modulus: no bending stage and no bending limit.
    let no_bend = plan_of(channel, &["membrane.EB=0"]);
    assert!(no_bend.stages.contains(&Stage::Skalak) && !no_bend.stages.contains(&Stage::Bending));
    assert!(!names(&no_bend).contains(&"bending"));
    // Taylor-Green: no walls, no body force, no membrane.
    let tg = plan_of(include_str!("../cases/taylor-green.toml"), &[]);
    for s in [
        Stage::WallVelocity,
        Stage::WallPressure,
        Stage::BodyForce,
        Stage::Skalak,
        Stage::Bending,
    ] {
        assert!(!tg.stages.contains(&s), "{s:?} in a doubly periodic fluid");
    }
    assert_eq!(names(&tg), ["viscous", "acoustic"]);
    // Shear: walls but no body force.
    let shear = plan_of(include_str!("../cases/shear-coarse.toml"), &[]);
    assert!(
        !shear.stages.contains(&Stage::BodyForce) && shear.stages.contains(&Stage::WallVelocity)
    );
    // Particle shifting only when a scene asks for it, right before the corrector.
    assert!(!shear.stages.contains(&Stage::Shift) && !shear.shifting);
    let shifted = plan_of(
        include_str!("../cases/shear-coarse.toml"),
        &["fluid.shifting=5"],
    );
    let n = shifted.stages.len();
    assert_eq!(shifted.stages[n - 2..], [Stage::Shift, Stage::Correct]);
}

#[test]
fn a_scheme_builds_only_its_own_stages() {
    let shear = include_str!("../cases/shear-coarse.toml");
    let count = |p: &Plan, s: Stage| p.stages.iter().filter(|&&x| x == s).count();
    // The paper's scheme: neither the transport nor EDAC's pressure.
    let paper = plan_of(shear, &[]);
    assert!(!paper.transport && !paper.edac);
    assert_eq!(
        count(&paper, Stage::Transport) + count(&paper, Stage::Edac),
        0
    );
    // The transport velocity in the paper's two-step scheme: once, before
    // the pressure at r̃; the EOS kept; no artificial stress.
    let tvf = plan_of(shear, &["fluid.scheme=\"transport-velocity\""]);
    let at = |p: &Plan, s: Stage| p.stages.iter().position(|&x| x == s).unwrap();
    assert_eq!(count(&tvf, Stage::Transport), 1);
    assert_eq!(at(&tvf, Stage::Transport) + 1, at(&tvf, Stage::Pressure));
    assert!(count(&tvf, Stage::Eos) == 1 && count(&tvf, Stage::Edac) == 0);
    assert!(!tvf.artificial_stress);
    // EDAC: the midpoint step evaluates every rate twice, with EDAC's
    // pressure in place of the EOS.
    let edac = plan_of(shear, &["fluid.scheme=\"edac\""]);
    for s in [
        Stage::Viscosity,
        Stage::Skalak,
        Stage::Edac,
        Stage::Transport,
        Stage::Pressure,
    ] {
        assert_eq!(
            count(&edac, s),
            2,
            "{s:?} in each half of the midpoint step"
        );
    }
    assert_eq!(count(&edac, Stage::Eos), 0);
    assert_eq!(edac.stages.last(), Some(&Stage::Correct));
    // δ-SPH: the paper's step with no summation; the density evolved at r̃
    // for the pressure and again after the corrector for the step's own.
    let delta = plan_of(shear, &["fluid.scheme=\"delta-sph\""]);
    assert!(delta.continuity && !delta.transport && !delta.edac);
    assert_eq!(count(&delta, Stage::Density), 0);
    assert_eq!(count(&delta, Stage::Continuity), 1);
    assert_eq!(at(&delta, Stage::Continuity) + 1, at(&delta, Stage::Eos));
    assert_eq!(delta.stages.last(), Some(&Stage::ContinuityStep));
    assert!(names(&delta).contains(&"density_diffusion"));
    assert_eq!(
        count(&paper, Stage::Continuity) + count(&paper, Stage::ContinuityStep),
        0
    );
    assert!(!paper.continuity && !names(&paper).contains(&"density_diffusion"));
    // Its pressure diffusion has a limit of its own, and only there.
    assert!(names(&edac).contains(&"pressure_diffusion"));
    assert!(
        !names(&paper).contains(&"pressure_diffusion")
            && !names(&tvf).contains(&"pressure_diffusion")
    );
}

#[test]
fn dt_is_the_smallest_limit_times_the_safety_factor() {
    let p = plan_of(
        include_str!("../cases/channel-coarse.toml"),
        &["run.dt_safety=0.5"],
    );
    let min = p.limits.iter().map(|l| l.dt).fold(f64::INFINITY, f64::min);
    assert!(
        (p.dt - 0.5 * min).abs() < 1e-15 * min,
        "{} vs {}",
        p.dt,
        min
    );
    let lim = p.limits.iter().find(|l| l.dt == min).unwrap();
    assert_eq!(p.dt_from, lim.name);
}

#[test]
fn a_fixed_dt_above_a_limit_warns_and_names_it() {
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            "cases/poiseuille.toml",
            "--backend",
            "cpu",
            "--until",
            "0.001",
            "--frames",
            "0",
            "--set",
            "run.dt=2e-4",
            "--out",
        ])
        .arg(tempfile::tempdir().unwrap().path().join("o"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(
        err.contains("warning: Δt = 2.0000e-4 exceeds the viscous limit 1.1250e-4"),
        "{err}"
    );
}

/// The CPU path times stage `s` in slot `s as usize` of a table laid out as
/// `Stage::ALL`: the list must be the enum's order.
#[test]
fn stage_all_is_the_enums_order() {
    for (k, s) in Stage::ALL.iter().enumerate() {
        assert_eq!(*s as usize, k, "{} is listed out of order", s.name());
    }
}

/// δ-SPH takes the positive-pressure artificial stress `ε₊ = 0.2` where a
/// scene with cells sets none (its diffusion lets cytoplasm through the
/// membrane without it), and nowhere else: a fluid alone keeps 0, another
/// scheme keeps 0, and a scene's own value wins.
#[test]
fn delta_sph_takes_its_epsilon_positive_only_with_cells() {
    let eps = |text: &str, ov: &[&str]| {
        let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
        let s = Scene::from_str(text, "case.toml", &ov).unwrap();
        rbc_sph::params::Params::new(&s).epsilon_positive
    };
    let shear = include_str!("../cases/shear-coarse.toml");
    let channel = include_str!("../cases/poiseuille.toml");
    let delta = "fluid.scheme=\"delta-sph\"";
    assert_eq!(eps(shear, &[delta]), 0.2);
    assert_eq!(
        eps(shear, &[delta, "fluid.artificial_stress_positive=0.05"]),
        0.05
    );
    assert_eq!(eps(shear, &[]), 0.0);
    assert_eq!(eps(channel, &[delta]), 0.0);
}
