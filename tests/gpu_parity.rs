//! The GPU stages against their CPU twins, stage by stage, on the same input
//! (the software adapter in CI: these tests fail, never skip, without one).
//!
//! The input is hostile on purpose: a particle count that is not a multiple
//! of the workgroup size, a hole that leaves grid cells empty, particles on
//! cell edges and on the periodic seam, and a membrane ring across the seam.

use rbc_sph::backend::Backend;
use rbc_sph::cpu::grid::Neighbors;
use rbc_sph::cpu::Scratch;
use rbc_sph::cpu::{
    bending, body_force, continuity, density, edac, eos, grid, integrate, pressure, shift, skalak,
    transport, viscosity, wall,
};
use rbc_sph::gpu::{GpuBackend, GpuContext};
use rbc_sph::params::Params;
use rbc_sph::plan::Plan;
use rbc_sph::scene::{seed, Scene};
use rbc_sph::state::{dvec2, DVec2};
use rbc_sph::state::{Geometry, Kind, Ring, State};

/// Relative tolerance of the float stages: f32 sums of ~20 neighbours carry
/// ~1e-6 relative error; 1e-4 of the field's largest magnitude leaves room for
/// the cancellation in viscosity and pressure sums (compared normwise).
const TOL: f64 = 1e-4;

/// The stage-by-stage comparisons sort before every evaluation (the scenes'
/// default sorts every 16, on cells widened by a skin; the whole runs below
/// keep it).
const SORT_EACH_EVALUATION: &str = "resolution.sort_every=1";

fn hostile_scene() -> (Scene, State, Vec<Ring>) {
    hostile_scene_with(&[])
}

fn hostile_scene_with(extra: &[&str]) -> (Scene, State, Vec<Ring>) {
    let text = include_str!("../cases/shear-coarse.toml");
    // A ring across the seam with its own shear modulus; the artificial
    // stress on both signs of pressure;
    // stage by stage on the grid of a sort before every evaluation (cells of
    // side 2h, no skin), the grid the CPU twins below are given.
    let mut overrides: Vec<String> = vec![
        "cell.0.center=[0.0, 2.0]".into(),
        "fluid.artificial_stress_positive=0.2".into(),
        // The ring's own shear modulus, as stiffened cells carry it.
        "cell.0.shear_scale=2.5".into(),
        SORT_EACH_EVALUATION.into(),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let scene = Scene::from_str(text, "shear-coarse.toml", &overrides).unwrap();
    let (st, rings) = seed::seed(&scene);
    let geo = seed::geometry(&scene);
    let g = grid::Grid::new(&geo, 2.0 * scene.h);
    // A hole of plasma removed: empty cells. Ids stay 0..n, rings first.
    let keep: Vec<usize> = (0..st.len())
        .filter(|&i| {
            !(st.kind[i] == Kind::Plasma as u32
                && st.pos[i][0] > 3.0
                && st.pos[i][0] < 4.2
                && st.pos[i][1] > 1.0
                && st.pos[i][1] < 2.6)
        })
        .collect();
    let mut s = State {
        pos: keep.iter().map(|&i| st.pos[i]).collect(),
        vel: keep.iter().map(|&i| st.vel[i]).collect(),
        rho: keep.iter().map(|&i| st.rho[i]).collect(),
        p: keep.iter().map(|&i| st.p[i]).collect(),
        kind: keep.iter().map(|&i| st.kind[i]).collect(),
        id: (0..keep.len() as u32).collect(),
        time: 0.0,
        step: 0,
    };
    // Plasma on the seam and on cell edges (exactly representable in f32).
    let mut moved = 0;
    for i in 0..s.len() {
        if s.kind[i] == Kind::Plasma as u32 && s.pos[i][1] > 3.0 && moved < 6 {
            s.pos[i][0] = if moved % 2 == 0 {
                0.0
            } else {
                g.side[0] as f32 as f64 * 3.0
            };
            moved += 1;
        }
    }
    // Into the periodic box, as every sort leaves them (the seeded ring
    // across the seam has nodes at x < 0); round everything to f32 so both
    // paths see the same numbers; a little velocity noise so viscosity is not
    // all cancellation.
    for i in 0..s.len() {
        let t = i as f64;
        s.pos[i] = in_box_f32(&geo, s.pos[i]);
        let v = [
            s.vel[i][0] + 0.01 * (1.7 * t).sin(),
            s.vel[i][1] + 0.01 * (2.3 * t).cos(),
        ];
        s.vel[i] = dvec2(v[0] as f32 as f64, v[1] as f32 as f64);
    }
    assert_ne!(
        s.len() % 64,
        0,
        "the count must not be a multiple of the workgroup size"
    );
    (scene, s, rings)
}

/// `p` wrapped into the periodic box and rounded to f32, as both paths see it
/// (a node just below 0 wraps to just below L, which f32 rounds to L).
fn in_box_f32(geo: &Geometry, p: DVec2) -> DVec2 {
    let q = geo.wrap(p);
    geo.wrap(dvec2(q[0] as f32 as f64, q[1] as f32 as f64))
}

/// The scene's geometry, parameters and a GPU backend holding `s0`.
fn gpu_of(scene: &Scene, s0: &State, rings: &[Ring]) -> (Geometry, Params, GpuBackend) {
    let geo = seed::geometry(scene);
    let prm = Params::new(scene);
    let plan = Plan::new(scene, rings, s0, &geo);
    let gpu = gpu_backend(geo, prm, plan, rings, s0);
    (geo, prm, gpu)
}

/// A GPU backend on the adapter CI must have (the software one at least).
fn gpu_backend(geo: Geometry, prm: Params, plan: Plan, rings: &[Ring], s0: &State) -> GpuBackend {
    let ctx = GpuContext::new().expect("CI must have a GPU adapter (the software one at least)");
    GpuBackend::new(ctx, geo, prm, plan, rings, s0).unwrap()
}

/// Largest difference over the largest magnitude.
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-30);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn flat2(v: &[[f32; 2]]) -> Vec<f64> {
    v.iter().flat_map(|a| [a[0] as f64, a[1] as f64]).collect()
}

fn flat2d(v: &[DVec2]) -> Vec<f64> {
    v.iter().flat_map(|a| [a[0], a[1]]).collect()
}

#[test]
fn every_stage_matches_its_cpu_twin() {
    let (scene, s0, rings) = hostile_scene();
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);

    // --- integer stages: keys, sorted order, cell ranges, id → slot: exactly equal.
    let g = grid::Grid::new(&geo, 2.0 * prm.h);
    let (keys, order) = grid::sort(&g, &s0.pos);
    let ranges = grid::cell_ranges(&g, &keys);
    gpu.run_stages(&["sort"]);
    assert_eq!(gpu.read_u32("keys"), keys, "sorted keys");
    assert_eq!(gpu.read_u32("order"), order, "sorted order");
    assert_eq!(gpu.read_u32("cell_start"), ranges.start, "cell starts");
    assert_eq!(gpu.read_u32("cell_end"), ranges.end, "cell ends");
    assert!(
        ranges.start.iter().zip(&ranges.end).any(|(a, b)| a == b),
        "the input must leave some cells empty"
    );
    let pos: Vec<DVec2> = grid::gather(&order, &s0.pos);
    let vel: Vec<DVec2> = grid::gather(&order, &s0.vel);
    let kind: Vec<u32> = grid::gather(&order, &s0.kind);
    let id: Vec<u32> = grid::gather(&order, &s0.id);
    assert_eq!(gpu.read_u32("pid"), id, "gathered ids");
    let mut slots = vec![0u32; id.len()];
    for (k, &i) in id.iter().enumerate() {
        slots[i as usize] = k as u32;
    }
    assert_eq!(gpu.read_u32("slots"), slots, "id → slot table");
    // Each slot's neighbour candidates (`candidates`, which the pair stages
    // walk): the CPU's, as a set (the CPU puts the later neighbours first
    // for its sweep of each pair once, the GPU keeps its walk's order).
    let mut cpu_nb = Neighbors::default();
    cpu_nb.rebuild(&g, &ranges, &pos, Some(&kind), prm.h);
    let cand = [gpu.read_u32("cand"), gpu.read_u32("cand_more")].concat();
    let n = pos.len();
    for i in 0..n {
        let mut got: Vec<u32> = (0..cand[i] as usize)
            .map(|k| cand[(k + 1) * n + i])
            .collect();
        let mut want = cpu_nb.candidates_of(i).to_vec();
        got.sort_unstable();
        want.sort_unstable();
        assert_eq!(got, want, "slot {i}'s neighbour candidates");
    }

    // --- float stages, in step order, each against the same input.
    let mut rho = grid::gather(&order, &s0.rho);
    let nb = Neighbors::build(&g, &ranges, &pos, prm.h);
    density::density(&nb, &pos, &kind, &prm, &mut rho);
    gpu.run_stages(&["density"]);
    let (_, _, grho, _) = gpu.read_fields();
    let e = rel_err(&grho.iter().map(|&x| x as f64).collect::<Vec<_>>(), &rho);
    assert!(e < TOL, "density: {e:e}");

    let mut ghost = vec![DVec2::ZERO; pos.len()];
    wall::wall_velocity(&nb, &pos, &vel, &kind, &mut ghost);
    gpu.run_stages(&["wall_velocity"]);
    let (_, gghost, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gghost), &flat2d(&ghost));
    assert!(e < TOL, "wall_velocity: {e:e}");

    // The GPU continues from its own f32 density; the CPU from its f64 one.
    let mut acc = vec![DVec2::ZERO; pos.len()];
    viscosity::viscosity(&nb, &pos, &ghost, &rho, &kind, &prm, &mut acc);
    gpu.run_stages(&["viscosity"]);
    let (gacc_v, _, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gacc_v), &flat2d(&acc));
    assert!(e < TOL, "viscosity: {e:e}");

    let added = |before: &[[f32; 2]], after: &[[f32; 2]]| -> Vec<f64> {
        before
            .iter()
            .zip(after)
            .flat_map(|(a, b)| [(b[0] - a[0]) as f64, (b[1] - a[1]) as f64])
            .collect()
    };
    // Springs and bending: the seeded ring is force-free by construction, so
    // both paths get the same deformed ring, already in sorted order.
    let mut pos_d = pos.clone();
    for (k, &slot) in slots.iter().enumerate().take(rings[0].len()) {
        let sl = slot as usize;
        pos_d[sl][0] += 0.01 * (0.9 * k as f64).sin();
        pos_d[sl][1] += 0.01 * (1.3 * k as f64).cos();
    }
    let gpu_d = {
        // A second device state with the deformed ring, already in sorted order.
        let mut s = State {
            pos: pos_d.clone(),
            vel: vel.clone(),
            rho: rho.clone(),
            p: vec![0.0; pos.len()],
            kind: kind.clone(),
            id: id.clone(),
            time: 0.0,
            step: 0,
        };
        for p in s.pos.iter_mut() {
            *p = dvec2(p[0] as f32 as f64, p[1] as f32 as f64);
        }
        pos_d = s.pos.clone();
        let b = gpu_backend(geo, prm, Plan::new(&scene, &rings, &s, &geo), &rings, &s);
        // The sort builds the id → slot table; it may reorder a node the
        // deformation moved across a cell edge, so read back by id.
        b.run_stages(&["sort", "skalak"]);
        let (a1, _, _, _) = b.read_fields();
        b.run_stages(&["bending"]);
        let (a2, _, _, _) = b.read_fields();
        let slot = b.read_u32("slots");
        let in_cpu_order = |a: &[[f32; 2]]| -> Vec<[f32; 2]> {
            id.iter().map(|&i| a[slot[i as usize] as usize]).collect()
        };
        (in_cpu_order(&a1), in_cpu_order(&a2))
    };
    let mut fs = vec![DVec2::ZERO; pos.len()];
    skalak::skalak(&geo, &rings, &slots, &pos_d, &prm, &mut fs);
    let e = rel_err(&flat2(&gpu_d.0), &flat2d(&fs));
    assert!(
        fs.iter().any(|f| f[0] != 0.0),
        "skalak must act on the deformed ring"
    );
    assert!(e < TOL, "skalak: {e:e}");
    let mut fb = vec![DVec2::ZERO; pos.len()];
    bending::bending(&geo, &rings, &slots, &pos_d, prm.mass_membrane, &mut fb);
    let e = rel_err(&added(&gpu_d.0, &gpu_d.1), &flat2d(&fb));
    assert!(
        fb.iter().any(|f| f[0] != 0.0),
        "bending must act on the deformed ring"
    );
    // Bending differences the curvatures of nearly straight triples: f32
    // cancellation there is ~1e-7 · κ l0 / Δκ ≈ 1e-5 of the largest force.
    assert!(e < TOL, "bending: {e:e}");

    // Pressure path: EOS, walls, pressure acceleration (with artificial stress).
    let mut p = vec![0.0; pos.len()];
    eos::eos(&rho, &kind, &prm, &mut p);
    let mut rho_w = rho.clone();
    wall::wall_pressure(
        &nb,
        &pos,
        &kind,
        &prm,
        &mut Scratch::default(),
        &mut rho_w,
        &mut p,
    );
    gpu.run_stages(&["eos", "wall_pressure"]);
    let (_, _, grho2, gp) = gpu.read_fields();
    let e = rel_err(&gp.iter().map(|&x| x as f64).collect::<Vec<_>>(), &p);
    assert!(e < 10.0 * TOL, "eos + wall_pressure: {e:e} (p = p0[(ρ/ρ0)^7 - 1] amplifies the f32 density error 7·c²/p-scale)");
    let e = rel_err(&grho2.iter().map(|&x| x as f64).collect::<Vec<_>>(), &rho_w);
    assert!(e < TOL, "wall densities: {e:e}");
    let mut accp = vec![DVec2::ZERO; pos.len()];
    pressure::pressure(
        &nb,
        &pos,
        &rho_w,
        &p,
        &kind,
        &id,
        &rbc_sph::cpu::bonds_of(&rings, prm.bond_exclusion),
        &prm,
        None,
        &mut Scratch::default(),
        &mut accp,
    );
    gpu.run_stages(&["pressure"]);
    let (gaccp, _, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gaccp), &flat2d(&accp));
    assert!(e < 10.0 * TOL, "pressure: {e:e}");
}

/// The CPU side of a stage check: `s0` sorted into the grid, its neighbour
/// table, and its densities.
fn sorted_with_density(geo: &Geometry, prm: &Params, s0: &State) -> (State, Neighbors) {
    let g = grid::Grid::new(geo, 2.0 * prm.h);
    let (keys, order) = grid::sort(&g, &s0.pos);
    let ranges = grid::cell_ranges(&g, &keys);
    let mut s = s0.clone();
    grid::gather_state(&order, &mut s);
    let nb = Neighbors::build(&g, &ranges, &s.pos, prm.h);
    density::density(&nb, &s.pos, &s.kind, prm, &mut s.rho);
    (s, nb)
}

/// [`sorted_with_density`], then the EOS and the walls' pressure, as the
/// GPU's `eos` and `wall_pressure` leave the state.
fn sorted_with_pressure(geo: &Geometry, prm: &Params, s0: &State) -> (State, Neighbors) {
    let (mut s, nb) = sorted_with_density(geo, prm, s0);
    eos::eos(&s.rho, &s.kind, prm, &mut s.p);
    let scratch = &mut Scratch::default();
    wall::wall_pressure(&nb, &s.pos, &s.kind, prm, scratch, &mut s.rho, &mut s.p);
    (s, nb)
}

/// The CPU's pressure stage on the sorted state `s` (its positions,
/// densities, pressures, kinds and ids) with the rings' bonds, into `acc`
/// as the stage leaves it (EDAC's transported form adds to it).
fn cpu_pressure(
    nb: &Neighbors,
    s: &State,
    rings: &[Ring],
    prm: &Params,
    transported: Option<pressure::Transported>,
    acc: &mut [DVec2],
) {
    let bonds = rbc_sph::cpu::bonds_of(rings, prm.bond_exclusion);
    let scratch = &mut Scratch::default();
    let t = transported;
    pressure::pressure(
        nb, &s.pos, &s.rho, &s.p, &s.kind, &s.id, &bonds, prm, t, scratch, acc,
    );
}

#[test]
fn central_viscosity_matches_its_cpu_twin() {
    // fluid.viscosity_form = "central": the same hostile input, viscosity stage.
    let (scene, s0, rings) = hostile_scene_with(&["fluid.viscosity_form=\"central\""]);
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(prm.viscosity_central);
    let (s, nb) = sorted_with_density(&geo, &prm, &s0);
    let mut ghost = vec![DVec2::ZERO; s.len()];
    wall::wall_velocity(&nb, &s.pos, &s.vel, &s.kind, &mut ghost);
    let mut acc = vec![DVec2::ZERO; s.len()];
    viscosity::viscosity(&nb, &s.pos, &ghost, &s.rho, &s.kind, &prm, &mut acc);
    gpu.run_stages(&["sort", "density", "wall_velocity", "viscosity"]);
    let (gacc, _, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gacc), &flat2d(&acc));
    assert!(e < TOL, "central viscosity: {e:e}");
}

#[test]
fn background_pressure_matches_its_cpu_twin() {
    // fluid.background_pressure, here below zero (it takes the mean level
    // away): the same hostile input through eos, wall_pressure and pressure,
    // where p_b enters the EOS and the walls' inverse EOS.
    let (scene, s0, rings) = hostile_scene_with(&["fluid.background_pressure=-20"]);
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(prm.background_pressure == -20.0);
    let (s, nb) = sorted_with_pressure(&geo, &prm, &s0);
    assert!(
        s.p.iter().any(|&p| p < 0.0),
        "p_b = -20 must leave negative pressures for the artificial stress"
    );
    let mut acc = vec![DVec2::ZERO; s.len()];
    cpu_pressure(&nb, &s, &rings, &prm, None, &mut acc);
    gpu.run_stages(&["sort", "density", "eos", "wall_pressure", "pressure"]);
    let (gacc, _, grho, gp) = gpu.read_fields();
    let e = rel_err(&gp.iter().map(|&x| x as f64).collect::<Vec<_>>(), &s.p);
    assert!(
        e < 10.0 * TOL,
        "eos + wall_pressure with p_b: {e:e} (as in every_stage_matches_its_cpu_twin)"
    );
    let e = rel_err(&grho.iter().map(|&x| x as f64).collect::<Vec<_>>(), &s.rho);
    assert!(e < TOL, "wall densities with p_b: {e:e}");
    let e = rel_err(&flat2(&gacc), &flat2d(&acc));
    assert!(e < 10.0 * TOL, "pressure with p_b: {e:e}");
}

/// Sun et al.'s tensile-instability control (`fluid.tensile_control`), with a
/// negative background pressure so that most particles are in tension: the
/// GPU's `pressure` stage in that form matches its CPU twin, and the control changes the
/// acceleration by far more than the parity bound (a shader that ignored it,
/// or the CPU's form without it, would fail).
#[test]
fn tensile_control_matches_its_cpu_twin() {
    let (scene, s0, rings) = hostile_scene_with(&[
        "fluid.background_pressure=-20",
        "fluid.tensile_control=true",
    ]);
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(prm.tensile_control && prm.epsilon == 0.0);
    let (s, nb) = sorted_with_pressure(&geo, &prm, &s0);
    let tension = s.p.iter().filter(|&&p| p < 0.0).count();
    assert!(
        tension > s.len() / 2,
        "only {tension} of {} particles in tension",
        s.len()
    );
    let mut acc = vec![DVec2::ZERO; s.len()];
    cpu_pressure(&nb, &s, &rings, &prm, None, &mut acc);
    gpu.run_stages(&["sort", "density", "eos", "wall_pressure", "pressure"]);
    let (gacc, ..) = gpu.read_fields();
    let e = rel_err(&flat2(&gacc), &flat2d(&acc));
    eprintln!("tensile control: gpu vs cpu {e:e}");
    assert!(e < 10.0 * TOL, "pressure with tensile control: {e:e}");
    let plain = Params {
        tensile_control: false,
        ..prm
    };
    let mut without = vec![DVec2::ZERO; s.len()];
    cpu_pressure(&nb, &s, &rings, &plain, None, &mut without);
    let d = rel_err(&flat2d(&without), &flat2d(&acc));
    assert!(
        d > 100.0 * TOL,
        "the control changes the pressure by only {d:e}"
    );
}

/// EDAC's pressure diffusion over every neighbour, unlike kinds too
/// (`fluid.pressure_diffusion_across = true`; within kinds is the default,
/// which `transport_edac_and_their_pressure_match_their_cpu_twins` checks):
/// ṗ on the GPU matches its CPU twin, and the hostile input's membrane,
/// cytoplasm and plasma sit close enough that the choice changes it (a
/// shader that ignored the flag would fail the first check).
#[test]
fn edac_diffusion_across_kinds_matches_its_cpu_twin() {
    let (scene, mut s0, rings) = hostile_scene_with(&[
        "fluid.scheme=\"edac\"",
        "fluid.pressure_diffusion_across=true",
    ]);
    for (i, p) in s0.p.iter_mut().enumerate() {
        *p = (0.4 * (0.9 * i as f64).sin() + 0.1) as f32 as f64;
    }
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(prm.edac && prm.pressure_diffusion_across);
    let (mut s, nb) = sorted_with_density(&geo, &prm, &s0);
    wall::wall_pressure(
        &nb,
        &s.pos,
        &s.kind,
        &prm,
        &mut Scratch::default(),
        &mut s.rho,
        &mut s.p,
    );
    let n = s.len();
    let rate_with = |prm: &Params| {
        let (mut rate, mut avg) = (vec![0.0; n], vec![0.0; n]);
        edac::edac(
            &nb,
            &s.pos,
            &s.vel,
            &s.rho,
            &s.p,
            &s.kind,
            prm,
            &mut Scratch::default(),
            &mut rate,
            &mut avg,
        );
        rate
    };
    let across = rate_with(&prm);
    let within = rate_with(&Params {
        pressure_diffusion_across: false,
        ..prm
    });
    gpu.run_stages(&["sort", "density", "wall_pressure", "edac"]);
    let (grate, _) = gpu.read_pressure_rates();
    let grate: Vec<f64> = grate.iter().map(|&x| x as f64).collect();
    let e = rel_err(&grate, &across);
    assert!(e < 10.0 * TOL, "edac ṗ across kinds: {e:e}");
    // The pairs across the membrane carry part of ṗ: well above the parity bound.
    let d = rel_err(&across, &within);
    assert!(d > 100.0 * TOL, "the flag changes ṗ by only {d:e}");
}

#[test]
fn continuity_and_its_step_match_their_cpu_twins() {
    // δ-SPH's density from ρ(t), the summed density (uneven next to the
    // membrane, the hole and the walls, so the diffusion has work): after
    // the viscous predictor, at the same positions with each particle's mean
    // velocity over the step (`continuity_step`) and with ṽ (`continuity`).
    // Δt is made large so that the change stands well above f32's rounding
    // of ρ; the rates (ρ - ρ(t))/Δt are compared.
    let (scene, mut s0, rings) = hostile_scene_with(&["fluid.scheme=\"delta-sph\"", "run.dt=0.02"]);
    let geo = seed::geometry(&scene);
    let prm = Params::new(&scene);
    assert!(prm.density_diffusion > 0.0);
    // ρ(t): the summed density, in f32 as the GPU holds it.
    let (mut s, nb) = sorted_with_density(&geo, &prm, &s0);
    for (k, r) in s.rho.iter_mut().enumerate() {
        *r = *r as f32 as f64;
        s0.rho[s.id[k] as usize] = *r;
    }
    let (_, _, gpu) = gpu_of(&scene, &s0, &rings);
    let dt = Plan::new(&scene, &rings, &s0, &geo).dt;
    let n = s.len();
    let mut ghost = vec![DVec2::ZERO; n];
    wall::wall_velocity(&nb, &s.pos, &s.vel, &s.kind, &mut ghost);
    let mut acc = vec![DVec2::ZERO; n];
    viscosity::viscosity(&nb, &s.pos, &ghost, &s.rho, &s.kind, &prm, &mut acc);
    let mut v_tilde = s.vel.clone();
    let mut moved = s.pos.clone();
    integrate::predict(&s.kind, &acc, dt, &mut moved, &mut v_tilde);
    let mut mean = vec![DVec2::ZERO; n];
    integrate::mean_velocity(&s.vel, &v_tilde, None, dt, &mut mean);
    let rate = |prm: &Params, vel: &[DVec2]| -> Vec<f64> {
        let mut rho = s.rho.clone();
        let mut memory = Vec::new();
        continuity::continuity(
            &nb,
            &s.pos,
            vel,
            &s.kind,
            prm,
            dt,
            &mut memory,
            &s.rho,
            &mut rho,
        );
        rho.iter().zip(&s.rho).map(|(a, b)| (a - b) / dt).collect()
    };
    let gpu_rho = || -> Vec<f64> { gpu.read_fields().2.iter().map(|&x| x as f64).collect() };
    gpu.run_stages(&["sort"]);
    let rho_t = gpu_rho();
    let gpu_rate =
        |rho: Vec<f64>| -> Vec<f64> { rho.iter().zip(&rho_t).map(|(a, b)| (a - b) / dt).collect() };
    gpu.run_stages(&[
        "wall_velocity",
        "viscosity",
        "predict_save",
        "predict_velocity",
        "continuity_step",
    ]);
    let step = gpu_rate(gpu_rho());
    gpu.run_stages(&["continuity"]);
    let predicted = gpu_rate(gpu_rho());
    let (want_step, want_predicted) = (rate(&prm, &mean), rate(&prm, &v_tilde));
    let e = rel_err(&step, &want_step);
    assert!(e < 10.0 * TOL, "continuity_step: {e:e}");
    let e = rel_err(&predicted, &want_predicted);
    assert!(e < 10.0 * TOL, "continuity: {e:e}");
    // Each input carries part of the rate, well above the parity bound: the
    // diffusion, and the mean velocity against ṽ.
    let plain = Params {
        density_diffusion: 0.0,
        ..prm
    };
    let d = rel_err(&want_predicted, &rate(&plain, &v_tilde));
    assert!(
        d > 100.0 * TOL,
        "the diffusion changes the rate by only {d:e}"
    );
    let d = rel_err(&want_step, &want_predicted);
    assert!(
        d > 100.0 * TOL,
        "the mean velocity changes the rate by only {d:e}"
    );
}

/// The hostile input for a scheme with a transport velocity: the pressure
/// of both signs (EDAC carries it from step to step; the EOS recomputes it).
fn transported_scene(scheme: &str) -> (Scene, State, Vec<Ring>) {
    let key = format!("fluid.scheme=\"{scheme}\"");
    // EDAC with its pull of the cytoplasm's pressure to the EOS too.
    let mut keys = vec![key.as_str()];
    if scheme == "edac" {
        keys.push("fluid.edac_relaxation=0.05");
    }
    let (scene, mut s0, rings) = hostile_scene_with(&keys);
    for (i, p) in s0.p.iter_mut().enumerate() {
        *p = (0.4 * (0.9 * i as f64).sin() + 0.1) as f32 as f64;
    }
    (scene, s0, rings)
}

#[test]
fn transport_edac_and_their_pressure_match_their_cpu_twins() {
    // Both schemes with a transport velocity: the background acceleration,
    // EDAC's ṗ and mean pressure, and the pressure stage's Adami form (with
    // the mean taken out in EDAC, added to what is in `a`), at the state's
    // own velocities, on the hostile input.
    for (scheme, stages) in [
        (
            "transport-velocity",
            [
                "sort",
                "density",
                "eos",
                "wall_pressure",
                "transport",
                "pressure",
            ],
        ),
        (
            "edac",
            [
                "sort",
                "density",
                "wall_pressure",
                "edac",
                "transport",
                "pressure",
            ],
        ),
    ] {
        let (scene, s0, rings) = transported_scene(scheme);
        let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
        let plan = Plan::new(&scene, &rings, &s0, &geo);
        assert!(plan.transport && prm.transport_pressure > 0.0 && prm.epsilon == 0.0);
        // Both forms of the push: Adami's kernel (h) and EDAC's narrower one.
        let hb = if plan.edac { 0.75 } else { 1.0 };
        assert_eq!(prm.transport_h, hb * prm.h, "{scheme}: the push's h_b");
        // Both volumes of the push: Adami's summed m/ρ and EDAC's rest m/ρ0
        // (the hostile input's densities are far from ρ0, so they differ).
        assert_eq!(
            prm.transport_rest_volume, plan.edac,
            "{scheme}: the push's volumes"
        );
        let (mut s, nb) = sorted_with_density(&geo, &prm, &s0);
        if !plan.edac {
            eos::eos(&s.rho, &s.kind, &prm, &mut s.p);
        }
        wall::wall_pressure(
            &nb,
            &s.pos,
            &s.kind,
            &prm,
            &mut Scratch::default(),
            &mut s.rho,
            &mut s.p,
        );
        let n = s.len();
        // EDAC's ṗ and mean pressure with the parameters given.
        let edac_with = |prm: &Params| {
            let (mut rate, mut avg) = (vec![0.0; n], vec![0.0; n]);
            edac::edac(
                &nb,
                &s.pos,
                &s.vel,
                &s.rho,
                &s.p,
                &s.kind,
                prm,
                &mut Scratch::default(),
                &mut rate,
                &mut avg,
            );
            (rate, avg)
        };
        let (rate, avg) = if plan.edac {
            edac_with(&prm)
        } else {
            (vec![0.0; n], vec![0.0; n])
        };
        let mut ab = vec![DVec2::ZERO; n];
        transport::transport(
            &nb,
            &s.pos,
            &s.rho,
            &s.kind,
            &prm,
            &mut Scratch::default(),
            &mut ab,
        );
        let t = pressure::Transported {
            vel: &s.vel,
            background: &ab,
            dt: plan.dt,
            p_avg: plan.edac.then_some(&avg[..]),
        };
        // The pressure stage's transported form with the parameters given.
        let pressure_with = |prm: &Params| {
            let mut acc = vec![DVec2::ZERO; n];
            cpu_pressure(&nb, &s, &rings, prm, Some(t), &mut acc);
            acc
        };
        let acc = pressure_with(&prm);
        gpu.run_stages(&stages);
        let (gacc, gab, _, gp) = gpu.read_fields();
        let e = rel_err(&gp.iter().map(|&x| x as f64).collect::<Vec<_>>(), &s.p);
        assert!(e < 10.0 * TOL, "{scheme}: pressures: {e:e}");
        // a^b sums ~20 terms of either sign to a small remainder, as the shift's ∇C.
        let e = rel_err(&flat2(&gab), &flat2d(&ab));
        assert!(e < 10.0 * TOL, "{scheme}: transport: {e:e}");
        let moved = |k: Kind| (0..n).any(|i| s.kind[i] == k as u32 && ab[i] != DVec2::ZERO);
        assert!(
            moved(Kind::Plasma),
            "{scheme}: plasma round the hole must be pushed"
        );
        assert!(
            !moved(Kind::Membrane) && !moved(Kind::Wall),
            "{scheme}: membrane nodes and walls move with their own velocity"
        );
        let e = rel_err(&flat2(&gacc), &flat2d(&acc));
        assert!(e < 10.0 * TOL, "{scheme}: pressure: {e:e}");
        // The hostile scene sets ε₊, which these schemes take too: without
        // it the CPU's pressure moves well beyond the parity bound, so a
        // shader that left the term out would fail the check above.
        assert!(
            prm.epsilon_positive > 0.0,
            "{scheme}: ε₊ of the hostile scene"
        );
        let without = pressure_with(&Params {
            epsilon_positive: 0.0,
            ..prm
        });
        let d = rel_err(&flat2d(&without), &flat2d(&acc));
        assert!(
            d > 100.0 * TOL,
            "{scheme}: ε₊ changes the pressure by only {d:e}"
        );
        if plan.edac {
            let (grate, gavg) = gpu.read_pressure_rates();
            let f = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<_>>();
            // ṗ is c² times a divergence: the same cancellation as the pressure sum.
            let e = rel_err(&f(&grate), &rate);
            assert!(e < 10.0 * TOL, "edac ṗ: {e:e}");
            // The pull of the cytoplasm's pressure moves ṗ well beyond the
            // parity bound, so a shader without it would fail the check above.
            assert!(prm.edac_relaxation_rate > 0.0);
            let (unpulled, _) = edac_with(&Params {
                edac_relaxation_rate: 0.0,
                ..prm
            });
            let d = rel_err(&unpulled, &rate);
            assert!(d > 100.0 * TOL, "the pull changes ṗ by only {d:e}");
            let e = rel_err(&f(&gavg), &avg);
            assert!(e < TOL, "edac mean pressure: {e:e}");
        }
    }
}

#[test]
fn midpoint_step_matches_its_cpu_twin() {
    // The EDAC scheme's predict (τ = Δt/2) and correct (τ = Δt) from the
    // same start with the same rates (a, a^b, ṗ): positions, velocities and
    // pressures, walls moving rigidly.
    let (scene, s0, rings) = transported_scene("edac");
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let dt = plan.dt;
    let (mut s, nb) = sorted_with_density(&geo, &prm, &s0);
    wall::wall_pressure(
        &nb,
        &s.pos,
        &s.kind,
        &prm,
        &mut Scratch::default(),
        &mut s.rho,
        &mut s.p,
    );
    let n = s.len();
    let (mut rate, mut avg) = (vec![0.0; n], vec![0.0; n]);
    edac::edac(
        &nb,
        &s.pos,
        &s.vel,
        &s.rho,
        &s.p,
        &s.kind,
        &prm,
        &mut Scratch::default(),
        &mut rate,
        &mut avg,
    );
    let mut ab = vec![DVec2::ZERO; n];
    transport::transport(
        &nb,
        &s.pos,
        &s.rho,
        &s.kind,
        &prm,
        &mut Scratch::default(),
        &mut ab,
    );
    let mut ghost = vec![DVec2::ZERO; n];
    wall::wall_velocity(&nb, &s.pos, &s.vel, &s.kind, &mut ghost);
    let mut acc = vec![DVec2::ZERO; n];
    viscosity::viscosity(&nb, &s.pos, &ghost, &s.rho, &s.kind, &prm, &mut acc);
    let t = pressure::Transported {
        vel: &s.vel,
        background: &ab,
        dt,
        p_avg: Some(&avg),
    };
    cpu_pressure(&nb, &s, &rings, &prm, Some(t), &mut acc);
    // One evaluation in the Plan's order (`transport` takes `ghost` over
    // from the wall velocities once `viscosity` has read them).
    let mut gpu = gpu;
    let stages = [
        "sort",
        "density",
        "wall_velocity",
        "wall_pressure",
        "viscosity",
        "edac",
        "transport",
        "pressure",
    ];
    let at: Vec<usize> = stages
        .iter()
        .map(|n| plan.stages.iter().position(|s| s.name() == *n).unwrap())
        .collect();
    assert!(
        at.windows(2).all(|w| w[0] < w[1]),
        "the Plan's order: {:?}",
        plan.stages
    );
    gpu.run_stages(&stages);
    let (gacc, _, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gacc), &flat2d(&acc));
    assert!(e < 10.0 * TOL, "viscosity + pressure: {e:e}");
    let start = (s.pos.clone(), s.vel.clone(), s.p.clone());
    let ulp = 4.0 * f32::EPSILON as f64 * geo.length.max(geo.height);
    for (stage, tau) in [("predict", 0.5 * dt), ("correct", dt)] {
        let k = integrate::Rates {
            acc: &acc,
            background: &ab,
            p_rate: &rate,
        };
        let from = integrate::Start {
            pos: &start.0,
            vel: &start.1,
            p: &start.2,
        };
        integrate::midpoint(&s.kind, k, from, tau, &mut s.pos, &mut s.vel, &mut s.p);
        gpu.run_stages(&[stage]);
        let st = gpu.state();
        let worst = (0..n)
            .map(|i| geo.delta(st.pos[i], s.pos[i]).length())
            .fold(0.0, f64::max);
        assert!(
            worst <= ulp,
            "{stage}: positions differ by {worst:e} (> {ulp:e})"
        );
        let e = rel_err(&flat2d(&st.vel), &flat2d(&s.vel));
        assert!(e < TOL, "{stage}: velocities: {e:e}");
        let e = rel_err(&st.p, &s.p);
        assert!(e < TOL, "{stage}: pressures: {e:e}");
    }
}

/// The CPU's stage `shift` on `s0` as the step reads it, at r̃'s densities
/// (walls' from `wall_pressure`): the sorted state, `δr`, and what it added
/// to a zero `a` (`δv/Δt` with `fluid.shift_velocity`).
#[allow(clippy::type_complexity)]
fn cpu_shift(
    geo: &Geometry,
    prm: &Params,
    plan: &Plan,
    s0: &State,
) -> (State, Vec<DVec2>, Vec<DVec2>) {
    let (s, nb) = sorted_with_pressure(geo, prm, s0);
    let mut d = vec![DVec2::ZERO; s.len()];
    let mut a = vec![DVec2::ZERO; s.len()];
    shift::shift(
        &nb, &s.pos, &s.vel, &s.rho, &s.kind, prm, plan.dt, &mut d, &mut a,
    );
    (s, d, a)
}

#[test]
fn shift_matches_its_cpu_twin_and_moves_only_fluid() {
    // fluid.shifting: the same hostile input; the shift is read at r̃'s
    // densities (walls' from wall_pressure), as the step does.
    let (scene, s0, rings) = hostile_scene_with(&["fluid.shifting=5"]);
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(prm.shift_rate > 0.0);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    assert!(plan.stages.iter().any(|s| s.name() == "shift"));
    let (s, d, _) = cpu_shift(&geo, &prm, &plan, &s0);
    gpu.run_stages(&["sort", "density", "eos", "wall_pressure", "shift"]);
    let (_, gd, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gd), &flat2d(&d));
    // ∇C sums ~20 terms of either sign to a small remainder (the hole's rim
    // and the seeded ring give it its largest values): the pressure sum's
    // cancellation, so its tolerance.
    assert!(e < 10.0 * TOL, "shift: {e:e}");
    let moved = |k: Kind| (0..s.len()).any(|i| s.kind[i] == k as u32 && d[i] != DVec2::ZERO);
    assert!(moved(Kind::Plasma), "plasma round the hole must shift");
    assert!(
        !moved(Kind::Membrane) && !moved(Kind::Wall),
        "membrane nodes and walls are material and must not shift"
    );
}

/// `fluid.shift_near_membrane = false`: no fluid particle with a membrane
/// node within `2h` shifts, on either backend, and every other particle
/// shifts as with the default; the default does shift some of those the
/// key holds (else the check would be empty).
#[test]
fn shift_away_from_the_membrane_matches_its_cpu_twin() {
    let (scene, s0, rings) =
        hostile_scene_with(&["fluid.shifting=5", "fluid.shift_near_membrane=false"]);
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(!prm.shift_near_membrane);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let (s, d, _) = cpu_shift(&geo, &prm, &plan, &s0);
    let everywhere = Params {
        shift_near_membrane: true,
        ..prm
    };
    let (_, d_all, _) = cpu_shift(&geo, &everywhere, &plan, &s0);
    gpu.run_stages(&["sort", "density", "eos", "wall_pressure", "shift"]);
    let (_, gd, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&gd), &flat2d(&d));
    assert!(e < 10.0 * TOL, "shift away from the membrane: {e:e}");
    let (_, nb) = sorted_with_pressure(&geo, &prm, &s0);
    let membrane = Kind::Membrane as u32;
    let near = |i: usize| {
        let mut any = false;
        nb.for_each(i, &s.pos, |q| {
            any |= q.r2() < prm.support2 && q.r2() > 0.0 && s.kind[q.j as usize] == membrane;
        });
        any
    };
    let fluid = |i: usize| s.kind[i] == Kind::Plasma as u32 || s.kind[i] == Kind::Cytoplasm as u32;
    let mut held = 0;
    for i in (0..s.len()).filter(|&i| fluid(i)) {
        if near(i) {
            assert_eq!(
                d[i],
                DVec2::ZERO,
                "particle {i} next to the membrane shifted"
            );
            held += usize::from(d_all[i] != DVec2::ZERO);
        } else {
            assert_eq!(d[i], d_all[i], "particle {i} away from the membrane");
        }
    }
    assert!(
        held > 0,
        "the default shifts none of the particles next to the membrane"
    );
}

#[test]
fn shift_velocity_is_exact_for_a_linear_field_and_matches_its_gpu_twin() {
    // fluid.shift_velocity: on the hostile input with its fluid jittered by up
    // to 0.15 dx (a disordered, one-sided neighbourhood at the hole, the ring
    // and the walls) and every particle but the walls moving in the linear
    // field v = J r, J = [[0, 0.7], [0, -0.4]] (y alone, so periodic in x),
    // the correction must be J δr to round-off: M⁻¹ makes the gradient exact
    // for linear fields, whatever the arrangement. Then the shader must give
    // the CPU's δv/Δt within the shift's own tolerance.
    let (scene, mut s0, rings) =
        hostile_scene_with(&["fluid.shifting=5", "fluid.shift_velocity=true"]);
    let dx = scene.dx();
    let field = |p: DVec2| dvec2(0.7 * p[1] + 0.1, -0.4 * p[1] + 0.05);
    for i in 0..s0.len() {
        let k = s0.kind[i];
        if k == Kind::Plasma as u32 || k == Kind::Cytoplasm as u32 {
            let u = |salt: u64| {
                let x = (i as u64 ^ salt).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
                x as f64 / (1u64 << 24) as f64 - 0.5
            };
            let y = (s0.pos[i][1] + 0.3 * dx * u(7)).clamp(0.0, 4.0);
            s0.pos[i] = in_box_f32(
                &seed::geometry(&scene),
                dvec2(s0.pos[i][0] + 0.3 * dx * u(3), y),
            );
        }
        if k != Kind::Wall as u32 {
            s0.vel[i] = field(s0.pos[i]);
        }
    }
    let (geo, prm, gpu) = gpu_of(&scene, &s0, &rings);
    assert!(prm.shift_velocity);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let (s, d, a) = cpu_shift(&geo, &prm, &plan, &s0);
    // The exact correction J δr (f64 velocities: round-off alone departs).
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for i in 0..s.len() {
        let exact = [0.7 * d[i][1], -0.4 * d[i][1]];
        let got = [a[i][0] * plan.dt, a[i][1] * plan.dt];
        worst = worst.max((got[0] - exact[0]).abs().max((got[1] - exact[1]).abs()));
        scale = scale.max(exact[0].abs().max(exact[1].abs()));
    }
    assert!(scale > 0.0, "the shift must move the jittered fluid");
    eprintln!("shift velocity: {worst:e} of {scale:e}");
    assert!(
        worst < 1e-9 * scale,
        "δv against J δr: {worst:e} of {scale:e}"
    );
    gpu.run_stages(&["sort", "density", "eos", "wall_pressure", "shift"]);
    let (ga, _, _, _) = gpu.read_fields();
    let e = rel_err(&flat2(&ga), &flat2d(&a));
    // δv is G M⁻¹ δr: the product of two cancelling sums (G's and ∇C's), so
    // the shift's tolerance.
    eprintln!("shift velocity gpu: {e:e}");
    assert!(e < 10.0 * TOL, "shift velocity: {e:e}");
}

/// The coarse shear scene with `overrides`, its start, and its state by id
/// after `steps` on the CPU path.
#[allow(clippy::type_complexity)]
fn coarse_shear_on_cpu(
    overrides: &[&str],
    steps: u64,
) -> (Scene, Geometry, State, Vec<Ring>, Plan, Params, State) {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_str(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
        &ov,
    )
    .unwrap();
    let (geo, s0, rings, plan, prm, c) = on_cpu(&scene, steps);
    (scene, geo, s0, rings, plan, prm, c)
}

/// A scene seeded and `steps` steps of it on the CPU: its box, initial
/// state, rings, Plan, parameters and the state reached (by id).
fn on_cpu(scene: &Scene, steps: u64) -> (Geometry, State, Vec<Ring>, Plan, Params, State) {
    let geo = seed::geometry(scene);
    let (s0, rings) = seed::seed(scene);
    let plan = Plan::new(scene, &rings, &s0, &geo);
    let prm = Params::new(scene);
    let mut cpu = rbc_sph::cpu::CpuBackend::new(geo, prm, plan.clone(), rings.clone(), s0.clone());
    cpu.advance(steps).unwrap();
    let c = cpu.state().by_id();
    (geo, s0, rings, plan, prm, c)
}

#[test]
fn shifting_run_matches_cpu() {
    // 200 whole steps of the coarse shear scene with shifting: the shift
    // reaches the positions through `correct` on both backends alike, and
    // in δ-SPH (δ+-SPH) the density through `continuity_step`'s mean
    // velocities too.
    let steps = 200;
    for scheme in ["paper", "delta-sph"] {
        let key = format!("fluid.scheme=\"{scheme}\"");
        let on = [key.as_str(), "fluid.shifting=5"];
        let (scene, geo, s0, rings, plan, prm, c) = coarse_shear_on_cpu(&on, steps);
        let (.., p) = coarse_shear_on_cpu(&on[..1], steps);
        let mut g = gpu_backend(geo, prm, plan, &rings, &s0);
        g.advance(steps).unwrap();
        let g = g.state().by_id();
        let dx = scene.dx();
        let gap = largest_pos_gap(&geo, &g, &c);
        let shifted = largest_pos_gap(&geo, &p, &c);
        let rho_gap = g
            .rho
            .iter()
            .zip(&c.rho)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // The shift must have moved particles by more than the whole-run
        // bound, 1e-3 dx, and the GPU must follow it to within that bound
        // (and the densities to within 1e-5 ρ0, f32's rounding of a sum).
        eprintln!(
            "{scheme}: shifted {:.2e} dx, gpu vs cpu {:.2e} dx, density {rho_gap:.2e}",
            shifted / dx,
            gap / dx
        );
        assert!(
            shifted > 1e-3 * dx,
            "{scheme}: shifting moved particles by only {shifted:e}"
        );
        assert!(
            gap < 1e-3 * dx,
            "{scheme}: gpu vs cpu with shifting: {:.2e} dx",
            gap / dx
        );
        assert!(rho_gap < 1e-5, "{scheme}: densities apart by {rho_gap:e}");
    }
}

#[test]
fn scheme_runs_match_cpu() {
    // 200 whole steps of the coarse shear scene in each modern scheme (and
    // δ-SPH with tensile control), the grid sorted every 16 evaluations on
    // its skin (the CPU's default) on both backends: each scheme moves the
    // fluid off the paper scheme's paths by more than the whole-run bound,
    // and the GPU follows each scheme's to within it.
    let steps = 200;
    let (.., paper) = coarse_shear_on_cpu(&[], steps);
    for (scheme, extra) in [
        ("transport-velocity", ""),
        ("edac", ""),
        ("delta-sph", ""),
        ("delta-sph", "fluid.tensile_control=true"),
    ] {
        let scheme_key = format!("fluid.scheme=\"{scheme}\"");
        let ov: Vec<&str> = [&scheme_key[..], "resolution.sort_every=16", extra]
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect();
        let (scene, geo, s0, rings, plan, prm, c) = coarse_shear_on_cpu(&ov, steps);
        let mut g = gpu_backend(geo, prm, plan, &rings, &s0);
        g.advance(steps).unwrap();
        let g = g.state().by_id();
        let dx = scene.dx();
        let (gap, moved) = (
            largest_pos_gap(&geo, &g, &c),
            largest_pos_gap(&geo, &paper, &c),
        );
        eprintln!(
            "{scheme} {extra}: off the paper's by {:.2e} dx, gpu vs cpu {:.2e} dx",
            moved / dx,
            gap / dx
        );
        assert!(
            moved > 1e-3 * dx,
            "{scheme} moved particles by only {moved:e}"
        );
        assert!(gap < 1e-3 * dx, "{scheme}: gpu vs cpu {:.2e} dx", gap / dx);
    }
}

#[test]
fn drawn_walls_run_matches_cpu() {
    // 200 steps of the coarse stenosis, its walls from a mask on a box
    // periodic in both directions, with a cell: the wall stages read the
    // drawn walls' particles as they read the channel's own.
    let steps = 200;
    let scene = Scene::load(
        std::path::Path::new("cases/network/stenosis-coarse.toml"),
        &[],
    )
    .unwrap();
    let (geo, s0, rings, plan, prm, c) = on_cpu(&scene, steps);
    let mut g = gpu_backend(geo, prm, plan, &rings, &s0);
    g.advance(steps).unwrap();
    let g = g.state().by_id();
    let moved = largest_pos_gap(&geo, &s0.by_id(), &c);
    let gap = largest_pos_gap(&geo, &g, &c);
    let dx = scene.dx();
    eprintln!(
        "moved {:.2e} dx, gpu vs cpu {:.2e} dx",
        moved / dx,
        gap / dx
    );
    assert!(moved > 1e-2 * dx, "the flow moved particles by {moved:e}");
    assert!(gap < 1e-3 * dx, "gpu vs cpu {:.2e} dx", gap / dx);
}

#[test]
fn shift_velocity_run_matches_cpu() {
    // The same 200 steps with the velocity correction too. It acts on the
    // velocities (it moves positions by under 1e-3 dx here, so they cannot
    // tell), so the check is there: the GPU's velocities must part from the
    // CPU's by under a tenth of what the correction changed, and within the
    // whole-run position bound.
    let steps = 200;
    let (.., shifted_only) = coarse_shear_on_cpu(&["fluid.shifting=5"], steps);
    let (scene, geo, s0, rings, plan, prm, c) =
        coarse_shear_on_cpu(&["fluid.shifting=5", "fluid.shift_velocity=true"], steps);
    let mut g = gpu_backend(geo, prm, plan, &rings, &s0);
    g.advance(steps).unwrap();
    let g = g.state().by_id();
    let gap_v = largest_vel_gap(&g, &c);
    let corrected_v = largest_vel_gap(&shifted_only, &c);
    let gap = largest_pos_gap(&geo, &g, &c) / scene.dx();
    eprintln!(
        "velocity: corrected by {corrected_v:.2e}, gpu vs cpu {gap_v:.2e}; positions {gap:.2e} dx"
    );
    assert!(corrected_v > 0.0, "the correction changed no velocity");
    assert!(
        gap_v < 0.1 * corrected_v,
        "gpu vs cpu velocities {gap_v:e} against the correction's {corrected_v:e}"
    );
    assert!(gap < 1e-3, "gpu vs cpu with the correction: {gap:.2e} dx");
}

/// The largest distance between two states' positions (minimum image).
fn largest_pos_gap(geo: &Geometry, a: &State, b: &State) -> f64 {
    (0..a.len()).fold(0.0f64, |m, i| {
        let d = geo.delta(a.pos[i], b.pos[i]);
        m.max((d[0] * d[0] + d[1] * d[1]).sqrt())
    })
}

/// The largest difference between two states' velocities.
fn largest_vel_gap(a: &State, b: &State) -> f64 {
    (0..a.len()).fold(0.0f64, |m, i| {
        let d = [a.vel[i][0] - b.vel[i][0], a.vel[i][1] - b.vel[i][1]];
        m.max((d[0] * d[0] + d[1] * d[1]).sqrt())
    })
}

#[test]
fn whole_run_matches_cpu_and_is_deterministic() {
    // The coarse shear scene for 2,000 steps on GPU and CPU.
    let steps = 2000;
    let (scene, geo, s0, rings, plan, prm, c) = coarse_shear_on_cpu(&[], steps);
    let run_gpu = || {
        let mut g = gpu_backend(geo, prm, plan.clone(), &rings, &s0);
        g.advance(steps).unwrap();
        (g.state().by_id(), g.candidate_room())
    };
    let (g1, (most, depth)) = run_gpu();
    let (g2, _) = run_gpu();
    // The pair stages' candidate lists hold what the sheared cell needs with
    // room to spare: a run that came within a quarter of the depth would be
    // near the error a fuller one raises (`check_candidates`).
    assert!(
        most > 0 && 4 * most <= 3 * depth,
        "most neighbour candidates {most}, the list's depth {depth}"
    );
    // Bitwise identical on one device: no float atomics, fixed order.
    assert!(
        g1.pos == g2.pos && g1.vel == g2.vel && g1.rho == g2.rho,
        "two GPU runs differ"
    );
    let dx = scene.dx();
    let mut worst: f64 = 0.0;
    let mut at = 0;
    let mut all = Vec::new();
    for i in 0..c.len() {
        let d = geo.delta(g1.pos[i], c.pos[i]);
        let e = (d[0] * d[0] + d[1] * d[1]).sqrt();
        all.push(e);
        if e > worst {
            worst = e;
            at = i;
        }
    }
    all.sort_by(f64::total_cmp);
    let median = all[all.len() / 2];
    assert!(
        worst < 1e-3 * dx,
        "largest position difference {worst:e} = {:.2e} dx at id {at} (kind {}); median {median:e}",
        worst / dx,
        c.kind[at],
    );
    // The median particle far closer: positions are two f32 words on the
    // GPU (shaders/lib/buffers.wgsl, `pos`); plain f32 coordinates of order the box
    // round every step's displacement to ~5e-7 a (5e-6 dx). Measured: 7e-7 dx
    // with the lo word, 4.8e-5 dx with it dropped.
    assert!(
        median < 1e-5 * dx,
        "median position difference {median:e} = {:.2e} dx",
        median / dx
    );
    // Cell metrics within 0.5 %.
    let mc = rbc_sph::analysis::cell_shape(
        &rings[0],
        &rbc_sph::analysis::ring_polygon(&geo, &rings[0], &c.slots(), &c),
    );
    let mg = rbc_sph::analysis::cell_shape(
        &rings[0],
        &rbc_sph::analysis::ring_polygon(&geo, &rings[0], &g1.slots(), &g1),
    );
    for (name, a, b) in [
        ("aspect ratio", mg.aspect_ratio, mc.aspect_ratio),
        ("perimeter", mg.perimeter, mc.perimeter),
        ("area", mg.area, mc.area),
    ] {
        assert!((a / b - 1.0).abs() < 5e-3, "{name}: gpu {a} cpu {b}");
    }
    assert!(
        (mg.inclination_deg - mc.inclination_deg).abs() < 0.005 * mc.inclination_deg.abs().max(1.0)
    );
}

#[test]
fn body_force_predict_and_correct_match() {
    // Poiseuille has the body force; one whole step, stage by stage.
    let scene = Scene::from_str(
        include_str!("../cases/poiseuille.toml"),
        "poiseuille.toml",
        &[SORT_EACH_EVALUATION.into()],
    )
    .unwrap();
    let geo = seed::geometry(&scene);
    let (mut s0, rings) = seed::seed(&scene);
    for (i, v) in s0.vel.iter_mut().enumerate() {
        if s0.kind[i] != Kind::Wall as u32 {
            *v = dvec2((0.3 * (i as f64 * 0.7).sin()) as f32 as f64, 0.0);
        }
    }
    let prm = Params::new(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let dt = plan.dt;
    let gpu = gpu_backend(geo, prm, plan, &rings, &s0);
    let g = grid::Grid::new(&geo, 2.0 * prm.h);
    let (keys, order) = grid::sort(&g, &s0.pos);
    let ranges = grid::cell_ranges(&g, &keys);
    let mut pos = grid::gather(&order, &s0.pos);
    let mut vel = grid::gather(&order, &s0.vel);
    let kind = grid::gather(&order, &s0.kind);
    let mut rho = grid::gather(&order, &s0.rho);
    let nb = Neighbors::build(&g, &ranges, &pos, prm.h);
    density::density(&nb, &pos, &kind, &prm, &mut rho);
    let mut ghost = vec![DVec2::ZERO; pos.len()];
    wall::wall_velocity(&nb, &pos, &vel, &kind, &mut ghost);
    let mut acc = vec![DVec2::ZERO; pos.len()];
    viscosity::viscosity(&nb, &pos, &ghost, &rho, &kind, &prm, &mut acc);
    let before = acc.clone();
    body_force::body_force(&kind, &prm, &mut acc);
    gpu.run_stages(&["sort", "density", "wall_velocity", "viscosity"]);
    let (a0, _, _, _) = gpu.read_fields();
    gpu.run_stages(&["body_force"]);
    let (a1, _, _, _) = gpu.read_fields();
    let gadd: Vec<f64> = a0
        .iter()
        .zip(&a1)
        .flat_map(|(x, y)| [(y[0] - x[0]) as f64, (y[1] - x[1]) as f64])
        .collect();
    let cadd: Vec<f64> = before
        .iter()
        .zip(&acc)
        .flat_map(|(x, y)| [y[0] - x[0], y[1] - x[1]])
        .collect();
    assert!(rel_err(&gadd, &cadd) < TOL, "body_force");
    let e = rel_err(&flat2(&a1), &flat2d(&acc));
    assert!(e < TOL, "viscosity + body force: {e:e}");
    let pos0 = pos.clone();
    let vel0 = vel.clone();
    integrate::predict(&kind, &acc, dt, &mut pos, &mut vel);
    gpu.run_stages(&["predict"]);
    let mut gpu_b = gpu;
    let st = gpu_b.state();
    // Positions are stored in f32: agreement to a few units in the last place
    // of the largest coordinate is all that can be asked.
    let ulp = 4.0
        * f32::EPSILON as f64
        * pos
            .iter()
            .fold(0.0f64, |m, p| m.max(p[0].abs()).max(p[1].abs()));
    let close = |a: &[DVec2], b: &[DVec2]| {
        a.iter().zip(b).all(|(x, y)| {
            let d = geo.delta(*x, *y);
            d[0].abs() <= ulp && d[1].abs() <= ulp
        })
    };
    assert!(
        close(&st.pos, &pos),
        "predict positions differ by more than {ulp:e}"
    );
    let e = rel_err(&flat2d(&st.vel), &flat2d(&vel));
    assert!(e < TOL, "predict velocities: {e:e}");
    // Corrector, fed the acceleration both sides hold (viscosity + body force).
    integrate::correct(&kind, &acc, &pos0, &vel0, dt, None, &mut pos, &mut vel);
    gpu_b.run_stages(&["correct"]);
    let st = gpu_b.state();
    assert!(
        close(&st.pos, &pos),
        "correct positions differ by more than {ulp:e}"
    );
    let e = rel_err(&flat2d(&st.vel), &flat2d(&vel));
    assert!(e < TOL, "correct velocities: {e:e}");
}

/// Two GPU backends on the same scene's initial state, with its Plan and rings.
fn two_backends(file: &str, text: &str, set: &[&str]) -> ([GpuBackend; 2], Plan, Vec<Ring>) {
    let scene = scene_with(file, text, set);
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let prm = Params::new(&scene);
    let new = || gpu_backend(geo, prm, plan.clone(), &rings, &s0);
    ([new(), new()], plan, rings)
}

/// The scene sorting before each evaluation, with the settings `set`.
fn scene_with(file: &str, text: &str, set: &[&str]) -> Scene {
    let mut over = vec![SORT_EACH_EVALUATION.to_string()];
    over.extend(set.iter().map(|s| s.to_string()));
    Scene::from_str(text, file, &over).unwrap()
}

/// `bench`'s device clock: timestamps round the timed batch. The device
/// works between the submit and the wait that ends the batch, so its time
/// is positive and no longer than the host's (1 % for the clocks' grain);
/// an adapter without timestamp queries reports none.
#[test]
fn bench_device_time_is_within_the_host_time() {
    let scene = Scene::from_str(
        include_str!("../cases/poiseuille.toml"),
        "poiseuille.toml",
        &[],
    )
    .unwrap();
    let row =
        rbc_sph::bench::time_backend(&scene, true, rbc_sph::bench::Steps::Exactly(20)).unwrap();
    let timestamps = GpuContext::new().unwrap().timestamps;
    match row.device_seconds {
        Some(d) => {
            assert!(timestamps, "a device time without timestamp queries");
            assert!(
                d > 0.0 && d <= 1.01 * row.seconds,
                "device {d} s against host {} s",
                row.seconds
            );
        }
        None => assert!(!timestamps, "no device time on {}", row.adapter),
    }
    assert!(row.driver.is_some_and(|d| !d.is_empty()), "no driver named");
}

/// `bench --dispatch-gap`: 1,000 dependent empty dispatches all run, in
/// order (each adds 1 to what the one before wrote), and their device time
/// is within their host time (1 % for the clocks' grain).
#[test]
fn dependent_dispatches_all_run_in_order() {
    let gap = rbc_sph::bench::dispatch_gap(1000).unwrap();
    assert!(gap.host_us_each > 0.0);
    if let Some(d) = gap.device_us_each {
        assert!(
            d > 0.0 && d <= 1.01 * gap.host_us_each,
            "device {d} µs against host {} µs",
            gap.host_us_each
        );
    }
}

#[test]
fn timestamp_profile_changes_nothing_and_names_the_plan_stages() {
    // Stage timing splits one step per `advance` into a timed pass per stage.
    // That must not change a bit of the result, and the profile must list the
    // Plan's stages only (no membrane stage in a scene without cells).
    for (file, text) in [
        (
            "shear-coarse.toml",
            include_str!("../cases/shear-coarse.toml"),
        ),
        (
            "taylor-green.toml",
            include_str!("../cases/taylor-green.toml"),
        ),
    ] {
        let ([mut timed, mut plain], plan, rings) = two_backends(file, text, &[]);
        plain.disable_profiling();
        for _ in 0..20 {
            timed.advance(3).unwrap(); // the first of each 3 is timed
            plain.advance(3).unwrap();
        }
        let (a, b) = (timed.state(), plain.state());
        assert!(
            a.pos == b.pos && a.vel == b.vel && a.rho == b.rho,
            "{file}: timing changed the result"
        );
        let ctx_has_timestamps = GpuContext::new().unwrap().timestamps;
        let Some(profile) = timed.stage_profile() else {
            assert!(
                !ctx_has_timestamps,
                "{file}: the adapter has timestamps but no profile"
            );
            continue;
        };
        let names: Vec<&str> = profile.iter().map(|p| p.0).collect();
        let has_cells = !rings.is_empty();
        for st in ["skalak", "bending"] {
            assert_eq!(
                names.contains(&st),
                has_cells,
                "{file}: {st} in the profile: {names:?}"
            );
        }
        assert_eq!(
            names.contains(&"wall_pressure"),
            plan.walls,
            "{file}: {names:?}"
        );
        for st in [
            "sort",
            "density",
            "viscosity",
            "pressure",
            "predict",
            "correct",
        ] {
            let t = profile.iter().find(|p| p.0 == st).map(|p| p.1);
            assert!(
                t.is_some_and(|t| t > 0.0),
                "{file}: {st} untimed: {profile:?}"
            );
        }
    }
}

#[test]
fn fused_dispatches_match_their_parts_bitwise() {
    // A composite dispatch (`layout::composites`) runs its stages' per-item
    // work in turn within one invocation; where the data flow allows that,
    // the state after many steps must equal, to the bit, that of the stages
    // dispatched one by one, and the step must save one dispatch per part
    // joined. The shear twin saves 16 a step (in both sorts the gather's
    // three parts and the ranges, the keys with both moves, density with
    // eos and with the wall velocities, the two membrane forces and those
    // with the viscosity, and the four parts each of predict and correct);
    // the channel twin 17 (its body force joins the viscosity);
    // Taylor-Green, with no cell, wall or body force, 13; the shear twin in
    // the EDAC scheme 22 (both sorts' 4, in each evaluation density with
    // the wall velocities, the membrane forces and those with the
    // viscosity, and the transport with the pressure's two per-particle
    // terms: 5, and predict and correct with their keys 4 each); in δ-SPH
    // 14 (no density to join the wall velocities, `continuity` with eos
    // instead of density, and the corrector's keys apart after
    // `continuity_step`, which reads the positions they wrap). A device opened
    // with wgpu::Limits::default()'s storage buffers (WebGPU's 8) builds
    // every stage, runs the split ones as their parts, and gives the same
    // bits too.
    let webgpu = wgpu::Limits::default().max_storage_buffers_per_shader_stage;
    let shear = include_str!("../cases/shear-coarse.toml");
    for (file, text, set, saved) in [
        ("shear-coarse.toml", shear, &[][..], 16),
        (
            "channel-coarse.toml",
            include_str!("../cases/channel-coarse.toml"),
            &[],
            17,
        ),
        (
            "taylor-green.toml",
            include_str!("../cases/taylor-green.toml"),
            &[],
            13,
        ),
        ("shear-coarse.toml", shear, &["fluid.scheme=edac"], 22),
        (
            "shear-coarse.toml",
            shear,
            &["fluid.scheme=\"delta-sph\""],
            14,
        ),
    ] {
        let ([mut fused, mut apart], _, _) = two_backends(file, text, set);
        let mut small = backend_within(file, text, set, webgpu);
        for b in [&mut fused, &mut apart, &mut small] {
            b.disable_profiling();
        }
        apart.disable_fusion();
        // Counted as they are encoded, over two steps of each.
        let (a, f, w) = (
            apart.operations_per_step(2).unwrap(),
            fused.operations_per_step(2).unwrap(),
            small.operations_per_step(2).unwrap(),
        );
        assert_eq!(
            a[0] - f[0],
            saved as f64,
            "{file} {set:?}: dispatches saved by fusion"
        );
        assert_eq!(a[1..], f[1..], "{file}: fusion changes no clear or copy");
        assert!(
            w[0] > f[0] && w[0] <= a[0],
            "{file}: within {webgpu} buffers {} dispatches a step, fused {}, apart {}",
            w[0],
            f[0],
            a[0]
        );
        for b in [&mut fused, &mut apart, &mut small] {
            b.advance(60).unwrap();
        }
        let (a, b, c) = (fused.state(), apart.state(), small.state());
        assert!(
            a.pos == b.pos && a.vel == b.vel && a.rho == b.rho && a.p == b.p,
            "{file}: the fused dispatches changed the result"
        );
        assert!(
            a.pos == c.pos && a.vel == c.vel && a.rho == c.rho && a.p == c.p,
            "{file}: the device with {webgpu} storage buffers changed the result"
        );
    }
}

/// The candidate lists split over their two buffers, as on a device that
/// binds 128 MiB a buffer at a million particles, give bitwise the run the
/// lists in one buffer give: the coarse shear at its default sort interval
/// (candidates within the cells' side), 200 steps, the busier lists running
/// on from `cand` into `cand_more`.
#[test]
fn candidate_lists_split_over_two_buffers_give_the_same_run() {
    let scene = Scene::from_str(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
        &[],
    )
    .unwrap();
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    assert!(
        plan.sort_every > 1,
        "the scene sorts less than every evaluation"
    );
    let run = |max_binding: Option<u64>| {
        let mut ctx = GpuContext::new().expect("a GPU adapter");
        if let Some(b) = max_binding {
            ctx.max_binding = b;
        }
        let mut g =
            GpuBackend::new(ctx, geo, Params::new(&scene), plan.clone(), &rings, &s0).unwrap();
        g.advance(200).unwrap();
        let (most, depth) = g.candidate_room();
        (
            g.state().by_id(),
            most,
            depth,
            g.read_u32("cand_more").len(),
        )
    };
    let (whole, most, depth, more_words) = run(None);
    assert!(
        more_words <= 4,
        "one buffer holds every row: cand_more {more_words} words"
    );
    // Buffers that bind about 3/4 of a mean list's rows (the least the
    // backend takes: lists of 1.5 times the mean over two of them), so that
    // the busier lists run on into the second.
    let mean = (depth - 16) as u64 / 2;
    let rows = 3 * mean / 4 + 2;
    let (split, most_split, depth_split, more_words) = run(Some(4 * s0.len() as u64 * rows));
    assert!(
        rows < most as u64 && depth_split >= most,
        "the busiest list ({most}) runs past the first buffer's {rows} rows into a list of {depth_split}"
    );
    assert!(
        more_words >= s0.len() * (depth_split as usize + 1 - rows as usize),
        "cand_more holds the rows past the first {rows}: {more_words} words"
    );
    assert_eq!(most_split, most);
    assert!(
        whole.pos == split.pos && whole.vel == split.vel && whole.rho == split.rho,
        "the split lists changed the run"
    );
}

/// A GPU backend of the scene on a device opened with at most `storage`
/// storage buffers per stage.
fn backend_within(file: &str, text: &str, set: &[&str], storage: u32) -> GpuBackend {
    let scene = scene_with(file, text, set);
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let ctx = GpuContext::with_storage_limit(Some(storage)).expect("a GPU adapter");
    assert_eq!(
        ctx.max_storage, storage,
        "{file}: the device's storage buffers"
    );
    GpuBackend::new(ctx, geo, Params::new(&scene), plan, &rings, &s0)
        .unwrap_or_else(|e| panic!("{file} within {storage} storage buffers: {e}"))
}

/// The radix sort at 1 to 5 passes, against the CPU's stable counting sort:
/// the Poiseuille case (its channel narrowed to 16 cells or fewer, then as shipped) and
/// the scaled shear scenes (2,275 cells take 3 passes, the result copied
/// back from the ping-pong buffers; 8,710 take 4 and 172,575 take 5; the
/// last, 994,032 keys, is the one whose scan takes several tiles, one
/// workgroup each, where the others take one workgroup). The
/// seeding order is not the cells' order (lattice rows cross many cells), so
/// the sort moves most particles. The sorted keys and the order (which, for
/// equal keys, must keep input order) equal exactly, with the device's
/// subgroup operations where it has them and with the portable scans.
#[test]
fn radix_sort_matches_the_cpu_at_every_pass_count() {
    let taken = radix_sort_matches_the_cpu_on(true);
    assert!(
        !radix_sort_matches_the_cpu_on(false),
        "subgroups taken where refused"
    );
    eprintln!("radix sort checked with subgroups: {taken}, and without");
}

/// The sort's check on a device opened with or without `subgroups`;
/// returns whether the device took them.
fn radix_sort_matches_the_cpu_on(subgroups: bool) -> bool {
    let mut taken = false;
    let poiseuille = |ov: &[&str]| {
        let mut ov: Vec<String> = ov.iter().map(|s| s.to_string()).collect();
        ov.push(SORT_EACH_EVALUATION.into());
        Scene::from_str(
            include_str!("../cases/poiseuille.toml"),
            "poiseuille.toml",
            &ov,
        )
        .unwrap()
    };
    let scenes = [
        (poiseuille(&["domain.height=0.1"]), 1u32),
        (poiseuille(&[]), 2),
        (rbc_sph::bench::shear_scaled(1, Some(1)).unwrap(), 3),
        (rbc_sph::bench::shear_scaled(2, Some(1)).unwrap(), 4),
        (rbc_sph::bench::shear_scaled(9, Some(1)).unwrap(), 5),
    ];
    for (scene, passes) in scenes {
        let (s0, rings) = seed::seed(&scene);
        let geo = seed::geometry(&scene);
        let prm = Params::new(&scene);
        let plan = Plan::new(&scene, &rings, &s0, &geo);
        let ctx = GpuContext::with_options(None, subgroups).expect("a GPU adapter");
        taken = ctx.subgroups;
        let gpu = GpuBackend::new(ctx, geo, prm, plan, &rings, &s0).unwrap();
        let g = grid::Grid::new(&geo, 2.0 * prm.h);
        assert_eq!(
            rbc_sph::gpu::sort_passes(g.cells() as u32),
            passes,
            "{} cells",
            g.cells()
        );
        let tiles = rbc_sph::gpu::sort_tiles((s0.len() as u32).div_ceil(rbc_sph::gpu::SORT_BLOCK));
        assert_eq!(
            tiles > 1,
            passes == 5,
            "{tiles} scan tiles for {} keys",
            s0.len()
        );
        let (keys, order) = grid::sort(&g, &s0.pos);
        let moved = order
            .iter()
            .enumerate()
            .filter(|&(s, &o)| s as u32 != o)
            .count();
        assert!(2 * moved > order.len(), "{moved} of {} moved", order.len());
        gpu.run_stages(&["sort"]);
        assert_eq!(
            gpu.read_u32("keys"),
            keys,
            "sorted keys, {passes} passes, subgroups {subgroups}"
        );
        assert_eq!(
            gpu.read_u32("order"),
            order,
            "sorted order, {passes} passes, subgroups {subgroups}"
        );
    }
    taken
}
