//! The CPU path gives bitwise the same run on any number of threads: every
//! parallel loop writes one particle's own entry, and no sum is split across
//! threads, so a figure made on a 2-core machine is the one a 64-core machine
//! makes.

use rbc_sph::backend::Backend;
use rbc_sph::cpu::CpuBackend;
use rbc_sph::params::Params;
use rbc_sph::plan::Plan;
use rbc_sph::scene::{seed, Scene};

/// The coarse shear scene, its cell across the periodic seam and the
/// artificial stress on both signs, `steps` steps on a pool of `threads`.
fn run_on(threads: usize, steps: u64) -> rbc_sph::state::State {
    let scene = Scene::from_str(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
        &[
            "cell.0.center=[0.2, 2.0]".into(),
            "fluid.artificial_stress_positive=0.2".into(),
        ],
    )
    .unwrap();
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let prm = Params::new(&scene);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut cpu = CpuBackend::new(geo, prm, plan, rings, s0);
        cpu.advance(steps).unwrap();
        cpu.state().by_id()
    })
}

#[test]
fn one_thread_and_three_give_the_same_bits() {
    let (a, b) = (run_on(1, 300), run_on(3, 300));
    assert_eq!(a.pos, b.pos, "positions");
    assert_eq!(a.vel, b.vel, "velocities");
    assert_eq!(a.rho, b.rho, "densities");
    // The run moved: the comparison is not of two untouched states.
    let s0 = run_on(1, 0);
    assert_ne!(a.pos, s0.pos, "300 steps moved nothing");
}
