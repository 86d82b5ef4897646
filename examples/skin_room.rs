//! The room the skin guard's two tests need, call by call: the bench's
//! shear scene at scale `S` (1: 13,104 particles) sorting every `K`
//! evaluations, `CALLS` calls of one interval between sorts each on the CPU
//! path, each line the absolute test's `2 max |d|` and the band test's
//! need (`rbc_sph::skin`) beside the skin, and whether the call was done
//! again.
//!
//! `cargo run --release --example skin_room -- S K CALLS`
use rbc_sph::backend::Backend;
use rbc_sph::cpu::CpuBackend;
use rbc_sph::params::Params;
use rbc_sph::plan::Plan;
use rbc_sph::scene::seed;

fn main() {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("usage: skin_room S K CALLS"))
        .collect();
    let [scale, k, calls] = args[..] else {
        panic!("usage: skin_room S K CALLS");
    };
    let scene = rbc_sph::bench::shear_scaled(scale, Some(k)).unwrap();
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = Plan::new(&scene, &rings, &s0, &geo);
    let per = u64::from(rbc_sph::plan::steps_per_sort(k));
    println!(
        "{} particles, skin {:.4e} ({:.1} % of 2h)",
        s0.len(),
        plan.skin,
        50.0 * plan.skin / scene.h
    );
    let mut cpu = CpuBackend::new(geo, Params::new(&scene), plan, rings, s0);
    rbc_sph::cpu::in_pool(|| {
        for c in 0..calls {
            let before = cpu.redone();
            cpu.advance(per).unwrap();
            let s = cpu.skin_spread();
            println!(
                "call {c}: absolute {:.4e}, bands {:.4e}, done again {}",
                2.0 * s.moved2.sqrt(),
                s.band_need(geo.periodic_y),
                cpu.redone() - before
            );
        }
    });
}
