//! The CPU path's step allocates nothing: every per-particle temporary
//! (the pressure's `p/ρ²`, the walls' new values, EDAC's sums, the sort's
//! keys and gathers, the sweeps' slabs) lives in memory the backend keeps,
//! so at a million particles a step does not map and fault in fresh pages
//! for each array. What `advance` itself allocates (the state it keeps to
//! redo a call whose particles outran the skin) is per call, not per step.

use rbc_sph::backend::Backend;
use rbc_sph::cpu::CpuBackend;
use rbc_sph::params::Params;
use rbc_sph::plan::Plan;
use rbc_sph::scene::{seed, Scene};

/// Allocations of `advance(16)` and of `advance(64)`, after 128 steps in
/// which the candidate lists grow to the disorder of the flow, on a scene
/// with the overrides `set`.
fn allocations(case: &str, set: &[&str]) -> (usize, usize) {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_str(case, "case", &set).unwrap();
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let mut cpu = CpuBackend::new(geo, Params::new(&scene), plan, rings, s0);
    rbc_sph::cpu::in_pool(|| {
        cpu.advance(128).unwrap();
        let few = allocation_counter::measure(|| cpu.advance(16).unwrap());
        let many = allocation_counter::measure(|| cpu.advance(64).unwrap());
        (few.count_total as usize, many.count_total as usize)
    })
}

#[test]
fn a_step_allocates_nothing() {
    let shear = include_str!("../cases/shear-coarse.toml");
    let tg = include_str!("../cases/taylor-green.toml");
    for (name, case, set) in [
        ("shear, paper", shear, &[][..]),
        ("shear, edac", shear, &["fluid.scheme=\"edac\""][..]),
        (
            "shear, transport-velocity",
            shear,
            &["fluid.scheme=\"transport-velocity\""][..],
        ),
        ("shear, shifting", shear, &["fluid.shifting=4"][..]),
        // Periodic in y: pairs across the seam are added after the sweep.
        (
            "taylor-green, edac",
            tg,
            &["resolution.dx=0.05", "fluid.scheme=\"edac\""][..],
        ),
    ] {
        let (few, many) = allocations(case, set);
        // 48 more steps, three or more sorts among them, and not one more
        // allocation; two are allowed for a candidate list that outgrows the
        // memory of every sort before it as the particles disorder (none
        // did after the warm-up when this was written: 6 in both, the state
        // `advance` keeps; 33 a step before the stages kept their memory).
        assert!(
            many <= few + 2,
            "{name}: {few} allocations in 16 steps, {many} in 64"
        );
    }
}
