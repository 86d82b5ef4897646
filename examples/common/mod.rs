//! What the budget examples (`torque`, `tension`) share: a scene from the
//! command line (`CASE key=value...`) run on the CPU path, and the mean of a
//! per-cell budget over samples in the later half of its run.

// Each example is its own crate and reads only part of a sample.
#![allow(dead_code)]

use rbc_sph::backend::Backend;
use rbc_sph::cpu::CpuBackend;
use rbc_sph::params::Params;
use rbc_sph::scene::seed;
use rbc_sph::state::DVec2;
use rbc_sph::state::{Geometry, Ring, State};
use rbc_sph::Scene;

/// What a sample's budget sees.
pub struct Sample<'a> {
    pub geo: &'a Geometry,
    pub rings: &'a [Ring],
    pub prm: &'a Params,
    pub dt: f64,
    /// The state one step before `state`.
    pub before: &'a State,
    pub state: &'a State,
}

/// The scene's parameters and the mean budget of each cell.
pub type Means<const N: usize> = (Params, Vec<[f64; N]>);

/// Run the scene named on the command line to half its `run.until`, then
/// take `samples` evenly spaced samples of `budget` (one array per cell) to
/// its end, and return their mean per cell.
pub fn later_half_mean<const N: usize>(
    samples: usize,
    mut budget: impl FnMut(&Sample) -> Vec<[f64; N]>,
) -> Result<Means<N>, Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let case = args.first().ok_or("usage: CASE [key=value...]")?;
    let scene = Scene::load(std::path::Path::new(case), &args[1..])?;
    let geo = seed::geometry(&scene);
    let (initial, rings) = seed::seed(&scene);
    let plan = rbc_sph::Plan::new(&scene, &rings, &initial, &geo);
    let prm = Params::new(&scene);
    let dt = plan.dt;
    let mut b = CpuBackend::new(geo, prm, plan, rings.clone(), initial);
    let half = 0.5 * scene.file.run.until / dt;
    b.advance(half as u64)?;
    let every = (half / samples as f64).max(2.0) as u64;
    let mut sum: Vec<[f64; N]> = Vec::new();
    for _ in 0..samples {
        b.advance(every - 1)?;
        let before = b.state();
        b.advance(1)?;
        let state = b.state();
        let x = budget(&Sample {
            geo: &geo,
            rings: &rings,
            prm: &prm,
            dt,
            before: &before,
            state: &state,
        });
        if sum.is_empty() {
            sum = vec![[0.0; N]; x.len()];
        }
        for (acc, v) in sum.iter_mut().zip(&x) {
            for k in 0..N {
                acc[k] += v[k] / samples as f64;
            }
        }
    }
    Ok((prm, sum))
}

/// A sample's state sorted into the grid, with its neighbour table, the
/// id → slot table and the walls' ghost velocities (Adami et al. 2012).
pub struct Sorted {
    pub s: State,
    pub nb: rbc_sph::cpu::grid::Neighbors,
    pub slots: Vec<u32>,
    pub ghost: Vec<DVec2>,
}

/// Sort `state` as the stages see it.
pub fn sorted(geo: &Geometry, prm: &Params, state: &State) -> Sorted {
    use rbc_sph::cpu::{grid, wall};
    let g = grid::Grid::new(geo, 2.0 * prm.h);
    let mut s = state.clone();
    let ranges = grid::sort_state(&g, &mut s);
    let nb = grid::Neighbors::build(&g, &ranges, &s.pos, prm.h);
    let slots = s.slots();
    let mut ghost = vec![DVec2::ZERO; s.len()];
    wall::wall_velocity(&nb, &s.pos, &s.vel, &s.kind, &mut ghost);
    Sorted {
        s,
        nb,
        slots,
        ghost,
    }
}

/// The mean pressure of the moving particles: a level whose pair sums vanish
/// only on a symmetric arrangement.
pub fn mean_pressure(s: &State) -> f64 {
    let wall = rbc_sph::state::Kind::Wall as u32;
    let (sum, moving) = (0..s.len())
        .filter(|&i| s.kind[i] != wall)
        .fold((0.0, 0usize), |(sum, m), i| (sum + s.p[i], m + 1));
    sum / moving as f64
}
