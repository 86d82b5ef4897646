//! Bad scenes: each is rejected with a one-line message naming the file and
//! the key, the CLI exits non-zero, and nothing is written.

use rbc_sph::Scene;
use std::process::Command;

const GOOD: &str = include_str!("../cases/poiseuille.toml");

/// The error message for the Poiseuille case with these overrides.
fn messages(ov: &[&str]) -> String {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    match Scene::from_str(GOOD, "cases/poiseuille.toml", &ov) {
        Ok(_) => panic!("`{ov:?}` was accepted"),
        Err(e) => e.to_string(),
    }
}

fn assert_names(ov: &str, key: &str, why: &str) {
    assert_all_name(&[ov], key, why)
}

fn assert_all_name(ov: &[&str], key: &str, why: &str) {
    let m = messages(ov);
    assert!(
        m.starts_with("cases/poiseuille.toml: "),
        "{ov:?}: no file in `{m}`"
    );
    assert!(m.contains(key), "{ov:?}: key `{key}` not named in `{m}`");
    assert!(m.contains(why), "{ov:?}: reason `{why}` not in `{m}`");
    assert!(!m.contains('\n'), "{ov:?}: message is not one line: `{m}`");
}

#[test]
fn good_case_loads() {
    Scene::from_str(GOOD, "cases/poiseuille.toml", &[]).expect("the shipped case is valid");
}

#[test]
fn unknown_key() {
    assert_names("resolution.dxx=0.1", "dxx", "unknown field");
    assert_names("fluid.viscosty=1", "viscosty", "unknown field");
}

#[test]
fn wrong_type() {
    assert_names("resolution.dx=\"small\"", "resolution.dx", "invalid type");
    assert_names("domain.periodic_x=3", "domain.periodic_x", "invalid type");
    // Inside the `type`-tagged flow table too (serde's path stops at the tag).
    assert_names(
        "flow.body_force=\"strong\"",
        "flow.body_force",
        "invalid type",
    );
}

#[test]
fn scheme_keys_go_with_their_scheme() {
    // Keys of one scheme in another, and two ways of moving the fluid off
    // its velocity at once.
    assert_names(
        "fluid.transport_pressure=10",
        "fluid.transport_pressure",
        "needs a transport velocity",
    );
    assert_names(
        "fluid.pressure_diffusion=0.5",
        "fluid.pressure_diffusion",
        "is EDAC's",
    );
    let edac = "fluid.scheme=\"edac\"";
    assert_all_name(
        &[edac, "fluid.shifting=4"],
        "fluid.shifting",
        "already moves the fluid off its velocity",
    );
    assert_all_name(
        &[edac, "fluid.transport_pressure=-1"],
        "fluid.transport_pressure",
        "positive",
    );
    assert_names(
        "fluid.transport_kernel=0.5",
        "fluid.transport_kernel",
        "needs a transport velocity",
    );
    for k in ["0", "1.5", "nan"] {
        assert_all_name(
            &[edac, &format!("fluid.transport_kernel={k}")],
            "fluid.transport_kernel",
            "must be in (0, 1]",
        );
    }
    assert_names(
        "fluid.transport_volume=\"rest\"",
        "fluid.transport_volume",
        "needs a transport velocity",
    );
    assert_all_name(
        &[edac, "fluid.transport_volume=\"mean\""],
        "fluid.transport_volume",
        "unknown variant",
    );
    assert_names(
        "fluid.pressure_diffusion_across=false",
        "fluid.pressure_diffusion_across",
        "is EDAC's",
    );
    assert_all_name(
        &[edac, "fluid.pressure_diffusion=-0.5"],
        "fluid.pressure_diffusion",
        "must be >= 0",
    );
    assert_names(
        "fluid.edac_relaxation=0.1",
        "fluid.edac_relaxation",
        "is EDAC's",
    );
    for tau in ["0", "-0.1", "inf"] {
        assert_all_name(
            &[edac, &format!("fluid.edac_relaxation={tau}")],
            "fluid.edac_relaxation",
            "positive",
        );
    }
    assert_names(
        "fluid.density_diffusion=0.1",
        "fluid.density_diffusion",
        "is δ-SPH's",
    );
    for d in ["-0.1", "nan"] {
        assert_all_name(
            &[
                "fluid.scheme=\"delta-sph\"",
                &format!("fluid.density_diffusion={d}"),
            ],
            "fluid.density_diffusion",
            "must be >= 0",
        );
    }
    assert_names(
        "fluid.shift_near_membrane=false",
        "fluid.shift_near_membrane",
        "needs fluid.shifting > 0",
    );
    assert_all_name(
        &[edac, "fluid.tensile_control=true"],
        "fluid.tensile_control",
        "the transport-velocity schemes have their own",
    );
    assert_names("fluid.scheme=\"sph2\"", "fluid.scheme", "unknown variant");
}

#[test]
fn impossible_values() {
    assert_names("resolution.dx=0", "resolution.dx", "positive");
    assert_names("resolution.dx=-0.1", "resolution.dx", "positive");
    assert_names("fluid.shifting=-1", "fluid.shifting", "must be >= 0");
    assert_names(
        "fluid.background_pressure=nan",
        "fluid.background_pressure",
        "must be a finite number",
    );
    assert_names(
        "fluid.shift_velocity=true",
        "fluid.shift_velocity",
        "needs fluid.shifting > 0",
    );
    assert_names(
        "domain.length=0.2505",
        "domain.length",
        "whole number of dx",
    );
    assert_names(
        "walls.layers=2",
        "walls.layers",
        "thinner than the kernel support",
    );
    assert_names(
        "resolution.h_over_dx=3",
        "resolution.h_over_dx",
        "sane range",
    );
    assert_names(
        "resolution.h_over_dx=0.5",
        "resolution.h_over_dx",
        "sane range",
    );
    assert_names("fluid.viscosity=-1", "fluid.viscosity", "positive");
    assert_names("domain.height=0", "domain.height", "positive");
    assert_names("domain.length=0.05", "domain.length", "kernel supports");
    assert_names("flow.type=\"vortex\"", "flow", "unknown variant");
    assert_names("run.until=-1", "run.until", "positive");
    assert_names("fluid.delta=0.5", "fluid.delta", "outside");
    assert_names(
        "resolution.relax_steps=200000",
        "resolution.relax_steps",
        "more than 100000",
    );
    assert_names("resolution.relax_steps=-1", "resolution.relax_steps", "");
    assert_names(
        "resolution.sort_every=0",
        "resolution.sort_every",
        "outside 1-1000",
    );
    assert_names("resolution.sort_every=3", "resolution.sort_every", "odd");
}

#[test]
fn malformed_toml() {
    let e = Scene::from_str("name = \"x\"\n[domain\nlength = 1", "bad.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("bad.toml: key `(syntax)`"), "{e}");
    assert!(!e.contains('\n'), "{e}");
}

#[test]
fn cli_rejects_bad_scene_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("typo.toml");
    std::fs::write(&scene, GOOD.replace("h_over_dx", "h_over_dxx")).unwrap();
    let out = dir.path().join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--backend",
            "cpu",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(
        err.contains("h_over_dxx") && err.contains("typo.toml"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!out.exists(), "output directory was created");
}

#[test]
fn cli_rejects_a_run_shorter_than_half_a_step_and_writes_nothing() {
    // No step would be taken, so there would be no observation to report.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args(["run", "cases/poiseuille.toml", "--backend", "cpu"])
        .args(["--until", "1e-9", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(
        err.contains("poiseuille.toml")
            && err.contains("run.until")
            && err.contains("half a time step"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!out.exists(), "output directory was created");
}

#[test]
fn cli_refuses_non_empty_output_dir() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("keep.txt"), "x").unwrap();
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            "cases/poiseuille.toml",
            "--backend",
            "cpu",
            "--until",
            "0.001",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("not empty"));
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "something was written"
    );
}

#[test]
fn override_sets_any_key() {
    let s = Scene::from_str(
        GOOD,
        "p.toml",
        &["resolution.dx=0.05".into(), "domain.length=0.4".into()],
    )
    .unwrap();
    assert_eq!(s.dx(), 0.05);
    assert_eq!(s.file.domain.length, 0.4);
}

const CELL: &str = include_str!("../cases/shear-coarse.toml");
const CHANNEL: &str = include_str!("../cases/channel-coarse.toml");

fn cell_message(text: &str, ov: &[&str]) -> String {
    let ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
    match Scene::from_str(text, "cell.toml", &ov) {
        Ok(_) => panic!("{ov:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn impossible_cells() {
    let cases: [(&str, &[&str], &str, &str); 10] = [
        (
            CELL,
            &["cell.0.center=[100.0, 2.0]"],
            "cell[0].center",
            "outside the domain",
        ),
        (
            CELL,
            &["cell.0.center=[4.0, -2.0]"],
            "cell[0].center",
            "outside the domain",
        ),
        (
            CELL,
            &["cell.0.center=[4.0, 0.2]"],
            "cell[0].center",
            "into a wall",
        ),
        (
            CHANNEL,
            &["domain.height=1.505", "cell.0.center=[2.5, 0.75]"],
            "cell[0].center",
            "into a wall",
        ),
        (
            CELL,
            &["cell.0.nodes=16"],
            "cell[0].nodes",
            "exceeds the kernel support",
        ),
        (CELL, &["membrane.G=0"], "membrane.G", "positive"),
        (CELL, &["membrane.C=-1"], "membrane.C", "positive"),
        (CELL, &["membrane.EB=-0.1"], "membrane.EB", ">= 0"),
        (
            CELL,
            &["cell.0.shape=\"triangle\""],
            "cell",
            "unknown variant",
        ),
        (CELL, &["cell.0.radius=0"], "cell[0].radius", "positive"),
    ];
    for (text, ov, key, why) in cases {
        let m = cell_message(text, ov);
        assert!(
            m.contains(key) && m.contains(why),
            "{ov:?}: `{m}` should name `{key}` and say `{why}`"
        );
        assert!(!m.contains('\n'));
    }
}

#[test]
fn overlapping_cells() {
    let two = format!("{CELL}\n[[cell]]\ncenter = [4.5, 2.0]\nnodes = 48\n");
    let m = cell_message(&two, &[]);
    assert!(
        m.contains("cell[1].center") && m.contains("overlaps cell[0]"),
        "{m}"
    );
    let apart = format!("{CELL}\n[[cell]]\ncenter = [6.5, 2.0]\nnodes = 48\n");
    assert!(
        Scene::from_str(&apart, "cell.toml", &[]).is_ok(),
        "cells 2.5 a apart are fine"
    );
}

#[test]
fn membrane_without_moduli() {
    let text = CELL.replace("[membrane]\nG = 0.234\nEB = 2.63e-3\nC = 2.0e4\n", "");
    let m = match Scene::from_str(&text, "cell.toml", &[]) {
        Ok(_) => panic!("a cell without moduli was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(m.contains("membrane") && m.contains("cells need"), "{m}");
}

#[test]
fn domain_smaller_than_the_kernel() {
    assert_names("domain.length=0.075", "domain.length", "kernel supports");
}

#[test]
fn cli_rejects_unwritable_output_dir_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args([
            "run",
            "cases/poiseuille.toml",
            "--backend",
            "cpu",
            "--until",
            "0.001",
            "--out",
        ])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    assert_eq!(
        r.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "something was written"
    );
}

#[test]
fn cli_rejects_an_unknown_validation_group() {
    // Refused before any run starts, naming the flag, the value and the groups.
    let r = Command::new(env!("CARGO_BIN_EXE_rbc-sph"))
        .args(["validate", "--cells", "--group", "tumbling-papr"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(
        err.contains("--group") && err.contains("tumbling-papr") && err.contains("tumbling-paper"),
        "{err}"
    );
    assert!(r.stdout.is_empty(), "a run began: {:?}", r.stdout);
}
