//! Membrane forces on known shapes: the rest shape is force-free, each
//! bending group exerts zero net force and torque, a displaced node is
//! pushed back, and the seeded ring has the Evans-Fung geometry.

use rbc_sph::cpu::Scratch;
use rbc_sph::cpu::{bending::bending, skalak::skalak};
use rbc_sph::params::Params;
use rbc_sph::scene::seed::{perimeter_area, rest_ring, ring_nodes};
use rbc_sph::scene::{CellSpec, Scene, Shape};
use rbc_sph::state::{dvec2, DVec2};
use rbc_sph::state::{Geometry, Ring};

fn spec(nodes: u32) -> CellSpec {
    CellSpec {
        center: [4.0, 2.0],
        angle_deg: 30.0,
        nodes,
        shape: Shape::Biconcave,
        radius: 1.0,
        aspect: 0.5,
        stiffness_scale: 1.0,
        shear_scale: 1.0,
    }
}

fn geo() -> Geometry {
    Geometry {
        length: 8.0,
        height: 4.0,
        periodic_x: true,
        periodic_y: false,
        lo: [0.0, -0.2],
        hi: [8.0, 4.2],
    }
}

/// The shear scene at the paper's resolution (96 nodes, l0 ≈ dx), which the
/// 96-node rings of these tests assume.
fn params() -> Params {
    let s = Scene::from_str(
        include_str!("../cases/shear.toml"),
        "shear.toml",
        &rbc_sph::validate::SHEAR_PAPER_RESOLUTION.map(String::from),
    )
    .unwrap();
    Params::new(&s)
}

/// Spring and bending accelerations (times mass = forces) of a ring at `pos`.
fn forces(ring: &Ring, pos: &[DVec2], prm: &Params) -> (Vec<DVec2>, Vec<DVec2>) {
    let slots: Vec<u32> = (0..pos.len() as u32).collect();
    let mut fs = vec![DVec2::ZERO; pos.len()];
    let mut fb = vec![DVec2::ZERO; pos.len()];
    skalak(
        &geo(),
        std::slice::from_ref(ring),
        &slots,
        pos,
        prm,
        &mut fs,
    );
    bending(
        &geo(),
        std::slice::from_ref(ring),
        &slots,
        pos,
        prm.mass_membrane,
        &mut fb,
    );
    let m = prm.mass_membrane;
    (
        fs.iter().map(|a| dvec2(a[0] * m, a[1] * m)).collect(),
        fb.iter().map(|a| dvec2(a[0] * m, a[1] * m)).collect(),
    )
}

#[test]
fn seeded_ring_has_evans_fung_geometry() {
    // The contour itself matches P0 = 4.9285 a and A0 = 0.8910 a² to 0.1 %
    // (physics::tests::evans_fung_geometry). The 96-node polygon inscribed in
    // it loses the circular segments cut off by its chords, Σ l0³ κ / 12 ≈
    // 0.15 % of the area at the rim curvature κ ≈ -12 / a, and O(l0² κ²) of
    // the perimeter: it must be within 0.2 % and 0.1 %, and below the contour.
    let nodes = ring_nodes(&spec(96));
    let (p, a) = perimeter_area(&nodes);
    assert!((p / 4.9285 - 1.0).abs() < 1e-3, "perimeter {p}");
    assert!((a / 0.8910 - 1.0).abs() < 2e-3 && a < 0.8910, "area {a}");
    // Equal arc length: chords agree to 1 %.
    let r = rest_ring(&nodes, 0.0, 0);
    let (lo, hi) =
        r.l0.iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
    assert!(hi / lo < 1.01, "chords {lo}..{hi}");
}

#[test]
fn rest_shape_is_force_free() {
    let prm = params();
    let nodes = ring_nodes(&spec(96));
    let ring = rest_ring(&nodes, 0.0112, 0);
    let (fs, fb) = forces(&ring, &nodes, &prm);
    let scale = prm.es; // force scale
    for k in 0..nodes.len() {
        for f in [fs[k], fb[k]] {
            assert!(f[0].abs() + f[1].abs() < 1e-9 * scale, "node {k}: {f:?}");
        }
    }
}

/// A cell's `shear_scale` multiplies its springs' force and nothing else:
/// the tension is linear in `E_S`, so the scaled ring's force is the plain
/// one times the factor to round-off, and its bending is unchanged.
#[test]
fn shear_scale_multiplies_the_springs_only() {
    let prm = params();
    let rest = ring_nodes(&spec(96));
    let plain = rest_ring(&rest, 0.0112, 0);
    let mut stiff = plain.clone();
    stiff.shear_scale = 5.0;
    let pos: Vec<DVec2> = rest
        .iter()
        .enumerate()
        .map(|(k, p)| dvec2(p[0] * 1.02 + 0.003 * (0.7 * k as f64).sin(), p[1]))
        .collect();
    let (fs1, fb1) = forces(&plain, &pos, &prm);
    let (fs5, fb5) = forces(&stiff, &pos, &prm);
    let mag: f64 = fs1.iter().map(|f| f.length()).sum();
    assert!(mag > 0.0, "a stretched ring must feel its springs");
    for k in 0..pos.len() {
        assert!((fs5[k] - 5.0 * fs1[k]).length() < 1e-12 * mag, "node {k}");
        assert_eq!(fb5[k], fb1[k], "node {k}: bending does not read E_S");
    }
}

#[test]
fn bending_groups_have_zero_net_force_and_torque() {
    let prm = params();
    let rest = ring_nodes(&spec(96));
    let ring = rest_ring(&rest, 0.0112, 0);
    // A deformed ring: every node displaced by a smooth and a rough field.
    let pos: Vec<DVec2> = rest
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let t = k as f64;
            dvec2(
                p[0] + 0.01 * (0.3 * t).sin() + 0.002 * (2.1 * t).cos(),
                p[1] + 0.015 * (0.2 * t).cos(),
            )
        })
        .collect();
    let (fs, fb) = forces(&ring, &pos, &prm);
    for (name, f) in [("springs", &fs), ("bending", &fb)] {
        let (mut sx, mut sy, mut tq, mut mag) = (0.0, 0.0, 0.0, 0.0);
        for (p, f) in pos.iter().zip(f.iter()) {
            sx += f[0];
            sy += f[1];
            tq += (p[0] - 4.0) * f[1] - (p[1] - 2.0) * f[0];
            mag += f[0].abs() + f[1].abs();
        }
        assert!(mag > 0.0, "{name}: a deformed ring must feel a force");
        // Every group's couples cancel, so the sums vanish to round-off.
        assert!(
            sx.abs() < 1e-10 * mag && sy.abs() < 1e-10 * mag,
            "{name}: net force {sx}, {sy} (of {mag})"
        );
        assert!(tq.abs() < 1e-10 * mag, "{name}: net torque {tq} (of {mag})");
    }
}

#[test]
fn displaced_node_is_pushed_back() {
    let prm = params();
    let rest = ring_nodes(&spec(96));
    let ring = rest_ring(&rest, 0.0112, 0);
    let n = rest.len();
    // Node 0 is a rim tip, node n/4 is in the dimple: push each along the
    // outward normal and inward, and check both forces point back.
    for k in [0usize, n / 4, n / 8] {
        let (a, b) = (rest[(k + n - 1) % n], rest[(k + 1) % n]);
        let t = [b[0] - a[0], b[1] - a[1]];
        let len = (t[0] * t[0] + t[1] * t[1]).sqrt();
        let outward = [t[1] / len, -t[0] / len]; // right normal of a CCW ring
        for sign in [1.0, -1.0] {
            let d = 0.1 * ring.l0[k] * sign;
            let mut pos = rest.clone();
            pos[k] = dvec2(pos[k][0] + d * outward[0], pos[k][1] + d * outward[1]);
            let (fs, fb) = forces(&ring, &pos, &prm);
            let along = |f: DVec2| (f[0] * outward[0] + f[1] * outward[1]) * sign;
            assert!(
                along(fb[k]) < 0.0,
                "bending at node {k}, sign {sign}: {:?}",
                fb[k]
            );
            assert!(
                along(dvec2(fs[k][0] + fb[k][0], fs[k][1] + fb[k][1])) < 0.0,
                "total at node {k}, sign {sign}"
            );
        }
    }
}

#[test]
fn bending_stiffness_per_mode_is_e_b_m2_m2_minus_1_over_r4() {
    // The scale of the bending stage, not only its sign: a circle of radius
    // R about its own rest curvature, pushed out radially by ε cos(mφ), is
    // pushed back by a load per length E_B m²(m² - 1) ε / R⁴. That is the
    // element bending groups' load, -d²M/ds² with M = E_B (κ - κ0) (eq. 2.6)
    // and δκ = (m² - 1) ε cos(mφ) / R²; the gradient of the elastica's
    // energy ½ E_B ∫ (κ - κ0)² ds would give (m² - 1)², 3/4 of it at m = 2.
    // Bound: 2 %, over the discrete operator's error, about (m Δφ)² / 6 =
    // 1.1 % at m = 4 and 96 nodes; a stage off by any factor fails.
    let prm = params();
    let (n, r, eb, eps) = (96usize, 0.9, 0.0112, 1e-6);
    let phi = |k: usize| std::f64::consts::TAU * k as f64 / n as f64;
    let circle = |m: f64, e: f64| -> Vec<DVec2> {
        (0..n)
            .map(|k| {
                let rr = r + e * (m * phi(k)).cos();
                dvec2(4.0 + rr * phi(k).cos(), 2.0 + rr * phi(k).sin())
            })
            .collect()
    };
    let ring = rest_ring(&circle(0.0, 0.0), eb, 0);
    let seg = std::f64::consts::TAU * r / n as f64;
    for m in [2u32, 3, 4] {
        let mf = m as f64;
        let (_, fb) = forces(&ring, &circle(mf, eps), &prm);
        // The mode-m amplitude of the outward load per length.
        let amp: f64 = (0..n)
            .map(|k| {
                let outward = fb[k][0] * phi(k).cos() + fb[k][1] * phi(k).sin();
                outward * (mf * phi(k)).cos()
            })
            .sum::<f64>()
            * 2.0
            / n as f64
            / seg;
        let expected = -eb * mf * mf * (mf * mf - 1.0) * eps / r.powi(4);
        assert!(
            (amp / expected - 1.0).abs() < 0.02,
            "mode {m}: load {amp:e} per length, E_B m²(m²-1) ε / R⁴ = {expected:e}"
        );
    }
}

#[test]
fn ring_across_the_seam_feels_the_same_forces() {
    // The same deformed ring centred on the periodic seam x = 0 gives the same
    // forces as one in the middle: forces use minimum-image differences.
    let prm = params();
    let rest = ring_nodes(&spec(48));
    let ring = rest_ring(&rest, 0.0112, 0);
    let pos: Vec<DVec2> = rest
        .iter()
        .enumerate()
        .map(|(k, p)| dvec2(p[0] + 0.01 * (0.7 * k as f64).sin(), p[1]))
        .collect();
    let shifted: Vec<DVec2> = pos
        .iter()
        .map(|p| geo().wrap(dvec2(p[0] - 4.0, p[1])))
        .collect();
    let (fs, fb) = forces(&ring, &pos, &prm);
    let (gs, gb) = forces(&ring, &shifted, &prm);
    for k in 0..pos.len() {
        for (a, b) in [(fs[k], gs[k]), (fb[k], gb[k])] {
            assert!(
                (a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-9 * (1.0 + a[0].abs() + a[1].abs()),
                "node {k}"
            );
        }
    }
}

#[test]
fn bonded_neighbours_exert_no_pressure_and_so_do_not_prestretch_the_ring() {
    // A ring alone under a uniform positive pressure. Its nodes repel their
    // ring neighbours through the SPH pressure term; on a closed ring those
    // pushes add up to an outward force on every node, which the springs can
    // only balance by stretching (a tension proportional to c² times the
    // density excess). With its ring neighbours excluded (fluid.bond_exclusion)
    // that force goes away.
    use rbc_sph::cpu::grid::{cell_ranges, gather, sort, Grid, Neighbors};
    use rbc_sph::cpu::{bonds_of, pressure::pressure};
    use rbc_sph::state::Kind;
    let nodes = ring_nodes(&spec(96));
    let ring = rest_ring(&nodes, 0.0, 0);
    let prm = params();
    let g = Grid::new(&geo(), 2.0 * prm.h);
    let (keys, order) = sort(&g, &nodes);
    let pos = gather(&order, &nodes);
    let id: Vec<u32> = order.clone();
    let kind = vec![Kind::Membrane as u32; pos.len()];
    let nb = Neighbors::build(&g, &cell_ranges(&g, &keys), &pos, prm.h);
    let rho = vec![prm.rho0; pos.len()];
    let p = vec![0.01 * prm.rho0 * prm.c * prm.c; pos.len()]; // a 1 % density excess
    let centre = [4.0, 2.0];
    let outward = |k: u32| -> (f64, f64) {
        let mut acc = vec![DVec2::ZERO; pos.len()];
        pressure(
            &nb,
            &pos,
            &rho,
            &p,
            &kind,
            &id,
            &bonds_of(std::slice::from_ref(&ring), k),
            &prm,
            None,
            &mut Scratch::default(),
            &mut acc,
        );
        let f: Vec<f64> = (0..pos.len())
            .map(|i| {
                let d = [pos[i][0] - centre[0], pos[i][1] - centre[1]];
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                prm.mass_membrane * (acc[i][0] * d[0] + acc[i][1] * d[1]) / r
            })
            .collect();
        (
            f.iter().sum::<f64>() / f.len() as f64,
            f.iter().map(|x| x.abs()).fold(0.0, f64::max),
        )
    };
    let (mean0, _) = outward(0);
    let (mean1, _) = outward(1);
    let (_, max2) = outward(2);
    // Literal model: every node pushed outward; the tension that balances a
    // mean outward force F per node on a ring of radius ~a is about F·a/l0.
    let tension0 = mean0 * 1.0 / (ring.perimeter0 / 96.0);
    let es = prm.es;
    eprintln!("mean outward force per node: {mean0:.4e} (k = 0), {mean1:.4e} (k = 1); tension {tension0:.4} vs E_S {es:.4}");
    assert!(mean0 > 0.0, "outward push expected, got {mean0}");
    assert!(
        tension0 > 0.05 * es,
        "the literal model's pre-tension {tension0:.3} should be a visible fraction of E_S = {es:.3}"
    );
    // Excluding the spring-bonded pair removes most of it; excluding the
    // second neighbours too (the only other nodes within 2h) removes all.
    assert!(
        mean1.abs() < 0.25 * mean0,
        "one neighbour excluded: {mean1} vs {mean0}"
    );
    assert!(
        max2 == 0.0,
        "two neighbours excluded: a node still felt {max2}"
    );
}

#[test]
fn in_fluid_the_bonded_pairs_balance_a_uniform_pressure_that_their_exclusion_leaves() {
    // The same question for the seeded shear cell, with plasma and cytoplasm
    // on both sides of the ring: a uniform pressure (a 1 % excess, ρ = ρ0
    // everywhere) should exert no force on the membrane. Its virial over the
    // perimeter, Σ d·F / P, is the mean tension it would add (docs/cell.md, "What
    // stretches the membrane"). With every pair kept the fluid's pushes
    // nearly cancel the ring neighbours'; excluding the bonded pair leaves
    // the fluid's inward push, a line tension that shortens the membrane.
    // Measured at the seeded state: -0.020 E_S with every pair, -0.121 with
    // the bonded pair excluded (+0.019 and -0.079 at kt = 1 of the run).
    use rbc_sph::cpu::grid::{sort_state, Grid, Neighbors};
    use rbc_sph::cpu::{bonds_of, pressure::pressure};
    use rbc_sph::state::Kind;
    let scene = Scene::load(std::path::Path::new("cases/shear-coarse.toml"), &[]).unwrap();
    let geo = rbc_sph::scene::seed::geometry(&scene);
    let (mut s, rings) = rbc_sph::scene::seed::seed(&scene);
    let mut prm = Params::new(&scene);
    prm.epsilon = 0.0; // the artificial stress is not a uniform pressure's
    let g = Grid::new(&geo, 2.0 * prm.h);
    let ranges = sort_state(&g, &mut s);
    let nb = Neighbors::build(&g, &ranges, &s.pos, prm.h);
    let slots = s.slots();
    let n = s.len();
    let rho = vec![prm.rho0; n];
    let p = vec![0.01 * prm.rho0 * prm.c * prm.c; n];
    let ring = &rings[0];
    let poly = rbc_sph::analysis::ring_polygon(&geo, ring, &slots, &s);
    let (per, _) = perimeter_area(&poly);
    let m = poly.len() as f64;
    let c = poly
        .iter()
        .fold([0.0, 0.0], |a, q| [a[0] + q[0] / m, a[1] + q[1] / m]);
    let level_tension = |k: u32| {
        let mut acc = vec![DVec2::ZERO; n];
        let bonds = bonds_of(&rings, k);
        pressure(
            &nb,
            &s.pos,
            &rho,
            &p,
            &s.kind,
            &s.id,
            &bonds,
            &prm,
            None,
            &mut Scratch::default(),
            &mut acc,
        );
        let virial: f64 = poly
            .iter()
            .enumerate()
            .map(|(k, q)| {
                let i = slots[ring.first_id as usize + k] as usize;
                assert_eq!(s.kind[i], Kind::Membrane as u32);
                ((q[0] - c[0]) * acc[i][0] + (q[1] - c[1]) * acc[i][1]) * prm.mass_membrane
            })
            .sum();
        virial / per / prm.es
    };
    let (kept, excluded) = (level_tension(0), level_tension(1));
    eprintln!("uniform pressure's tension share: {kept:+.4} E_S (all pairs), {excluded:+.4} E_S (bonded pair excluded)");
    assert!(
        excluded < -0.05,
        "excluding the bonded pair should leave an inward pull of several % of E_S, got {excluded}"
    );
    assert!(
        kept.abs() < 0.5 * excluded.abs(),
        "with every pair kept a uniform pressure should pull far less: {kept} against {excluded}"
    );
}
