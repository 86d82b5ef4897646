//! `resolution.sort_every > 1`: the neighbour grid sorted once every few
//! steps on cells widened by a skin. Between sorts every pair within `2h`
//! must still be found, the run must match one that sorts before every
//! evaluation to round-off on both backends, a particle that outruns the skin
//! must make the call be done again (not a wrong answer), and a resumed run
//! must go on exactly as one that was not stopped.

use rbc_sph::backend::Backend;
use rbc_sph::cpu::grid::{self, Neighbors};
use rbc_sph::cpu::CpuBackend;
use rbc_sph::gpu::{GpuBackend, GpuContext};
use rbc_sph::params::Params;
use rbc_sph::plan::Plan;
use rbc_sph::scene::{seed, Scene};
use rbc_sph::state::{dvec2, DVec2};
use rbc_sph::state::{Geometry, State};
use std::collections::BTreeSet;
use std::process::Command;

fn coarse_shear(extra: &[&str]) -> Scene {
    let ov: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scene::from_str(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
        &ov,
    )
    .unwrap()
}

/// Every `j` within `2h` of each particle, by brute force over all pairs.
fn brute_pairs(geo: &Geometry, pos: &[DVec2], h: f64) -> Vec<BTreeSet<u32>> {
    pos.iter()
        .map(|&p| {
            (0..pos.len() as u32)
                .filter(|&j| {
                    let d = geo.delta(p, pos[j as usize]);
                    d[0] * d[0] + d[1] * d[1] < 4.0 * h * h
                })
                .collect()
        })
        .collect()
}

/// A deterministic displacement of length `len` in a direction that varies
/// from particle to particle.
fn nudge(i: usize, len: f64) -> DVec2 {
    let a = (i as f64 * 2.399_963).rem_euclid(std::f64::consts::TAU);
    dvec2(len * a.cos(), len * a.sin())
}

#[test]
fn pairs_between_sorts_are_all_found_while_the_skin_holds() {
    // A ring across the periodic seam, so particles leave the box between
    // sorts (positions are wrapped only by the next sort).
    let scene = coarse_shear(&["cell.0.center=[0.3, 2.0]"]);
    let (st, _) = seed::seed(&scene);
    let geo = seed::geometry(&scene);
    let prm = Params::new(&scene);
    let h = prm.h;
    let g = grid::Grid::new(&geo, 2.0 * h + 0.2 * h);
    let mut pos = st.pos.clone();
    grid::wrap_all(&geo, &mut pos);
    // A few plasma particles right at the seam, on either side.
    let seam: Vec<usize> = (0..pos.len())
        .filter(|&i| st.kind[i] == rbc_sph::state::Kind::Plasma as u32 && pos[i][1] > 3.0)
        .take(8)
        .collect();
    for (k, &i) in seam.iter().enumerate() {
        pos[i][0] = if k % 2 == 0 { 1e-4 } else { geo.length - 1e-4 };
    }
    let (keys, order) = grid::sort(&g, &pos);
    let pos = grid::gather(&order, &pos);
    let ranges = grid::cell_ranges(&g, &keys);
    let allowed = g.allowed_move(h);
    assert!(allowed >= 0.1 * h, "the skin is {allowed:e}");
    // The candidates kept at the sort, within the cells' side (what the CPU
    // backend keeps between sorts).
    let mut kept = Neighbors::default();
    kept.rebuild_at_cells(&g, &ranges, &keys, &pos, None, h, 2.0 * h + 2.0 * allowed);
    let found = |moved: &[DVec2]| -> Vec<BTreeSet<u32>> {
        (0..moved.len())
            .map(|i| {
                let mut set = BTreeSet::new();
                kept.for_each(i, moved, |q| {
                    set.insert(q.j);
                });
                set
            })
            .collect()
    };
    let moved_by = |len: f64| -> Vec<DVec2> {
        pos.iter()
            .enumerate()
            .map(|(i, p)| {
                let d = nudge(i, len);
                dvec2(p[0] + d[0], p[1] + d[1])
            })
            .collect()
    };
    // Every particle moved by just under what the skin allows, in directions
    // that vary: the pairs found among the candidates of the sort are exactly
    // the pairs within 2h now.
    let moved = moved_by(0.999 * allowed);
    let crossed = moved
        .iter()
        .filter(|p| p[0] < 0.0 || p[0] >= geo.length)
        .count();
    assert!(crossed > 0, "some particle must have left the box");
    assert!(
        found(&moved) == brute_pairs(&geo, &moved, h),
        "pairs lost within the skin"
    );
    // In the order of a walk of the sort's cells at the moved positions, to
    // the bit.
    let table = |nb: &Neighbors| -> Vec<(u32, [u64; 2], u64, u64)> {
        let mut out = Vec::new();
        for i in 0..moved.len() {
            nb.for_each(i, &moved, |q| {
                out.push((
                    q.j,
                    q.r.to_array().map(f64::to_bits),
                    q.w.to_bits(),
                    q.dwdr.to_bits(),
                ))
            });
        }
        out
    };
    let mut walked = Neighbors::default();
    walked.rebuild_at_cells(&g, &ranges, &keys, &moved, None, h, 2.0 * h);
    assert!(
        table(&kept) == table(&walked),
        "the candidates' pairs differ from the walk's"
    );
    // Moved by three times as much, pairs go missing: what the skin guard
    // (and the call done again) is there for.
    let far = moved_by(3.0 * allowed);
    let (got, want) = (found(&far), brute_pairs(&geo, &far, h));
    let missing: usize = got
        .iter()
        .zip(&want)
        .map(|(a, b)| b.difference(a).count())
        .sum();
    assert!(missing > 0, "beyond the skin some pair must be missed");
}

#[test]
fn pairs_are_all_found_while_the_band_test_holds() {
    // The flow carries every row along x by its own amount (a shear of
    // strength `rate`, far beyond what the absolute test allows at the top
    // and bottom), each particle nudged a little besides: the band test of
    // `rbc_sph::skin` passes, and then every pair within 2h is among the
    // sort's candidates and in its 3 × 3 cells, on a periodic seam too.
    let scene = coarse_shear(&[]);
    let (st, _) = seed::seed(&scene);
    let geo = seed::geometry(&scene);
    let h = Params::new(&scene).h;
    let g = grid::Grid::new(&geo, 2.0 * h + 0.2 * h);
    let mut pos = st.pos.clone();
    grid::wrap_all(&geo, &mut pos);
    let (keys, order) = grid::sort(&g, &pos);
    let pos = grid::gather(&order, &pos);
    let ranges = grid::cell_ranges(&g, &keys);
    let room = 2.0 * g.allowed_move(h);
    let mid = 0.5 * (geo.lo[1] + geo.hi[1]);
    let moved_by = |rate: f64| -> (Vec<DVec2>, rbc_sph::skin::Spread) {
        let mut spread = rbc_sph::skin::Spread::new(g.n[1] as usize, 1.0);
        let moved = pos
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let d = dvec2(rate * (p[1] - mid), 0.0) + nudge(i, 0.05 * room);
                spread.add((keys[i] / g.n[0]) as usize, d, 1.0);
                *p + d
            })
            .collect();
        (moved, spread)
    };
    let mut kept = Neighbors::default();
    kept.rebuild_at_cells(&g, &ranges, &keys, &pos, None, h, 2.0 * h + room);
    let missing = |moved: &[DVec2]| -> [usize; 2] {
        let want = brute_pairs(&geo, moved, h);
        let mut walked = Neighbors::default();
        walked.rebuild_at_cells(&g, &ranges, &keys, moved, None, h, 2.0 * h);
        [&kept, &walked].map(|nb| {
            (0..moved.len())
                .map(|i| {
                    let mut got = BTreeSet::new();
                    nb.for_each(i, moved, |q| {
                        got.insert(q.j);
                    });
                    want[i].difference(&got).count()
                })
                .sum()
        })
    };
    // The largest shear the band test passes, found by halving.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let rate = 0.5 * (lo + hi);
        if moved_by(rate).1.holds(room, g.periodic[1]) {
            lo = rate;
        } else {
            hi = rate;
        }
    }
    let (moved, spread) = moved_by(lo);
    let carried = spread.moved2.sqrt();
    eprintln!("shear {lo:.4e}: moved {:.2} of the room", carried / room);
    assert!(
        carried > 2.0 * room,
        "the shear must carry particles well beyond the absolute test ({:.2} of the room)",
        carried / room
    );
    assert_eq!(
        missing(&moved),
        [0, 0],
        "pairs lost while the band test holds"
    );
    // Ten times that shear fails the band test, and the candidates lose
    // pairs. (A shear moves a pair apart along x by what their y gap
    // allows, so the 3 × 3 cells may still hold them: the test above shows
    // pairs leaving the cells when particles move beyond the room.)
    let (far, spread) = moved_by(10.0 * lo);
    assert!(!spread.holds(room, g.periodic[1]));
    let lost = missing(&far);
    eprintln!("at ten times: {lost:?} pairs lost (candidates, cells)");
    assert!(
        lost[0] > 0,
        "beyond the room some candidate pair must be missed"
    );
}

#[test]
fn the_gpu_guard_keeps_the_cpu_twins_spread() {
    // After the seeded start (200 steps, which outrun the skin and are done
    // again), one call of 40 steps sorting every 16 evaluations (five
    // sorts) on each backend, in the paper's scheme (τ: whole steps at both
    // checks) and in EDAC's (half a step at the midpoint's): the guard's
    // largest displacement and the bands' room agree to the f32 state's
    // round-off (a particle near a row's edge may sit in the next row on
    // the other backend, which moves a band's range by a particle's, so 1 %
    // is allowed there).
    for scheme in ["paper", "edac"] {
        let set = format!("fluid.scheme=\"{scheme}\"");
        let scene = coarse_shear(&["resolution.sort_every=16", &set]);
        let geo = seed::geometry(&scene);
        let (s0, rings) = seed::seed(&scene);
        let plan = Plan::new(&scene, &rings, &s0, &geo);
        let prm = Params::new(&scene);
        let periodic_y = geo.periodic_y;
        let mut cpu = CpuBackend::new(geo, prm, plan.clone(), rings.clone(), s0.clone());
        cpu.advance(200).unwrap();
        let start = cpu.redone();
        cpu.advance(40).unwrap();
        let ctx =
            GpuContext::new().expect("CI must have a GPU adapter (the software one at least)");
        let mut gpu = GpuBackend::new(ctx, geo, prm, plan, &rings, &s0).unwrap();
        gpu.disable_profiling();
        gpu.advance(200).unwrap();
        assert_eq!(
            gpu.redone(),
            start,
            "{scheme}: the start is done again on both or neither"
        );
        gpu.advance(40).unwrap();
        assert!(
            cpu.redone() == start && gpu.redone() == start,
            "{scheme}: the call after the start must hold"
        );
        let (c, g) = (cpu.skin_spread().clone(), gpu.skin_spread(40));
        let moved = (c.moved2.sqrt(), g.moved2.sqrt());
        let band = (c.band_need(periodic_y), g.band_need(periodic_y));
        eprintln!(
            "{scheme}: moved cpu {:.6e} gpu {:.6e}; band room cpu {:.6e} gpu {:.6e}",
            moved.0, moved.1, band.0, band.1
        );
        assert!(
            moved.0 > 0.0 && band.0 > 0.0,
            "{scheme}: the guard saw nothing move"
        );
        assert!(
            (moved.1 / moved.0 - 1.0).abs() < 1e-4,
            "{scheme}: largest displacement {moved:?}"
        );
        assert!(
            (band.1 / band.0 - 1.0).abs() < 1e-2,
            "{scheme}: bands' room {band:?}"
        );
        let held = |s: &rbc_sph::skin::Spread| s.rows.iter().filter(|r| r[0] <= r[1]).count();
        assert_eq!(held(&c), held(&g), "{scheme}: rows holding particles");
    }
}

/// The seeded lattice's density error (35 % at the membrane) relaxes by
/// pushing fluid about; at 2.4 times the scene's sound speed (41.3) it moves faster
/// than three times the walls' speed, which the skin is sized for.
const FAST_START: &str = "fluid.sound_speed=100";

/// The coarse shear scene, [`FAST_START`], stepped `chunks` calls of `per`
/// steps, by id.
fn run(backend: &str, sort_every: u32, chunks: u32, per: u64) -> (State, u64) {
    let k = format!("resolution.sort_every={sort_every}");
    let scene = coarse_shear(&[&k, FAST_START]);
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let prm = Params::new(&scene);
    let mut b: Box<dyn Backend> = if backend == "gpu" {
        let ctx =
            GpuContext::new().expect("CI must have a GPU adapter (the software one at least)");
        let mut g = GpuBackend::new(ctx, geo, prm, plan, &rings, &s0).unwrap();
        g.disable_profiling();
        Box::new(g)
    } else {
        Box::new(CpuBackend::new(geo, prm, plan, rings, s0))
    };
    for _ in 0..chunks {
        b.advance(per).unwrap();
    }
    let mut s = b.state();
    let order: Vec<u32> = {
        let mut o: Vec<u32> = (0..s.len() as u32).collect();
        o.sort_by_key(|&i| s.id[i as usize]);
        o
    };
    s = State {
        pos: grid::gather(&order, &s.pos),
        vel: grid::gather(&order, &s.vel),
        rho: grid::gather(&order, &s.rho),
        p: grid::gather(&order, &s.p),
        kind: grid::gather(&order, &s.kind),
        id: grid::gather(&order, &s.id),
        ..s
    };
    (s, b.redone())
}

fn largest_gap(geo: &Geometry, a: &State, b: &State) -> f64 {
    a.pos
        .iter()
        .zip(&b.pos)
        .map(|(p, q)| {
            let d = geo.delta(*p, *q);
            d[0].abs().max(d[1].abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn sorting_every_eight_evaluations_matches_sorting_before_each() {
    // 20 calls of 100 steps (the run loop calls once per observation): the
    // seeded start moves fluid faster than the skin allows, so an early call
    // is done again, the later ones not.
    let scene = coarse_shear(&[FAST_START]);
    let geo = seed::geometry(&scene);
    let dx = scene.dx();
    let (every, _) = run("cpu", 1, 20, 100);
    let (cpu8, cpu_redone) = run("cpu", 8, 20, 100);
    let (gpu8, gpu_redone) = run("gpu", 8, 20, 100);
    let (gpu8b, _) = run("gpu", 8, 20, 100);
    eprintln!("redone: cpu {cpu_redone}, gpu {gpu_redone}");
    assert!(
        cpu_redone >= 1 && gpu_redone >= 1 && cpu_redone < 20 && gpu_redone < 20,
        "the start must be done again, the rest not (cpu {cpu_redone}, gpu {gpu_redone} of 20)"
    );
    // f64 on both sides: the same pairs summed in another slot order.
    let e = largest_gap(&geo, &cpu8, &every);
    eprintln!("cpu, sort every 8 against every 1: {:e} dx", e / dx);
    assert!(e < 1e-9 * dx, "cpu positions part by {:e} dx", e / dx);
    // The whole-run bound of the GPU against its CPU twin (tests/gpu_parity.rs).
    let e = largest_gap(&geo, &gpu8, &cpu8);
    eprintln!("gpu against cpu, sort every 8: {:e} dx", e / dx);
    assert!(
        e < 1e-3 * dx,
        "gpu positions part from the cpu's by {:e} dx",
        e / dx
    );
    assert!(
        gpu8.pos == gpu8b.pos && gpu8.vel == gpu8b.vel && gpu8.rho == gpu8b.rho,
        "two gpu runs sorting every 8 evaluations differ"
    );
}

#[test]
fn a_resumed_run_sorting_less_often_goes_on_identically() {
    // A run to 0.25 with checkpoints every 0.1, resumed from t = 0.2 to 0.4,
    // gives the rows of a run made to 0.4 at once: each call starts from a
    // sort and ends wrapped, so where a process stopped does not show.
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = |until: &str, dir: &std::path::Path| -> Vec<String> {
        [
            "run",
            "cases/shear-coarse.toml",
            "--backend",
            "cpu",
            "--until",
            until,
            "--checkpoint-every",
            "0.1",
            "--frames",
            "0",
            "--set",
            "resolution.sort_every=8",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.display().to_string()])
        .collect()
    };
    let bin = || Command::new(env!("CARGO_BIN_EXE_rbc-sph"));
    for (until, dir) in [("0.4", &a), ("0.25", &b)] {
        let r = bin().args(args(until, dir)).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let r = bin()
        .args(["resume", &b.display().to_string(), "--until", "0.4"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (ma, mb) = (
        std::fs::read(a.join("metrics.csv")).unwrap(),
        std::fs::read(b.join("metrics.csv")).unwrap(),
    );
    assert!(ma == mb, "metrics.csv differs after resuming");
    let plan = |d: &std::path::Path| -> serde_json::Value {
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join("summary.json")).unwrap()).unwrap();
        s["plan"]["sort_every"].clone()
    };
    assert_eq!(plan(&a), 8);
    assert_eq!(plan(&b), 8, "the resumed run keeps the setting");
}

#[test]
fn the_cpu_sorts_as_seldom_as_a_thin_skin_allows() {
    // Unset, `resolution.sort_every` on the CPU is the largest of 16, 8, 4,
    // 2 whose skin is at most 20 % of 2h: the shear twin's slow flow keeps
    // 16; Taylor-Green's, which spans every band of rows, needs 4 (its skin
    // at 16 is about 55 % of 2h, at 8 about 27 %).
    let plan_of = |text: &str, name: &str| {
        let scene = Scene::from_str(text, name, &[]).unwrap();
        let geo = seed::geometry(&scene);
        let (s0, rings) = seed::seed(&scene);
        (Plan::new(&scene, &rings, &s0, &geo), scene.h)
    };
    let (shear, h) = plan_of(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
    );
    assert_eq!(
        shear.sort_every,
        16,
        "skin {:.3} of 2h",
        shear.skin / (2.0 * h)
    );
    let (tg, h) = plan_of(
        include_str!("../cases/taylor-green.toml"),
        "taylor-green.toml",
    );
    assert_eq!(tg.sort_every, 4, "skin {:.3} of 2h", tg.skin / (2.0 * h));
    assert!(
        tg.skin <= 0.2 * 2.0 * h,
        "the chosen skin {:.3} of 2h is within the 20 % bound",
        tg.skin / (2.0 * h)
    );
}
