//! The CPU reference path: one function per stage, each the twin of the
//! shader of the same name; [`CpuBackend::step`] reads like the algorithm.

pub mod bending;
pub mod body_force;
pub mod density;
pub mod eos;
pub mod grid;
pub mod integrate;
pub mod pressure;
pub mod shift;
pub mod skalak;
pub mod viscosity;
pub mod wall;

use crate::backend::Backend;
use crate::error::{Error, Result};
use crate::params::Params;
use crate::plan::{Plan, Stage};
use crate::state::{Geometry, Ring, State};
use grid::{CellRanges, Grid, Neighbors};
use std::time::Instant;

/// Run `f` on one of rayon's worker threads. The CPU stages' parallel loops
/// (a dozen a step) are then shared out among the workers directly, rather
/// than each handed to the pool from outside it and waited for on a lock,
/// which costs a sleep and a wake-up per loop. The arithmetic is the same;
/// runs and benches time their steps inside it (README "Speed").
pub fn in_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| f())
}

/// The CPU reference backend (f64, threads through rayon).
pub struct CpuBackend {
    geo: Geometry,
    grid: Grid,
    prm: Params,
    plan: Plan,
    rings: Vec<Ring>,
    dt: f64,
    /// State in sorted order.
    s: State,
    ranges: CellRanges,
    /// Neighbour pairs at the current positions, rebuilt at every evaluation.
    nb: Neighbors,
    slots: Vec<u32>,
    acc: Vec<[f64; 2]>,
    ghost: Vec<[f64; 2]>,
    pos0: Vec<[f64; 2]>,
    vel0: Vec<[f64; 2]>,
    /// Particle shifts of the step (stage `shift`, when on).
    shift: Vec<[f64; 2]>,
    seconds: Vec<f64>,
    /// Wall seconds building the neighbour table (the CPU's grid walk).
    nb_seconds: f64,
    /// Per membrane id, the ids of its ring neighbours whose pressure pair is excluded.
    bonds: Vec<[u32; 4]>,
    /// Each slot's cell at the last sort (the sorted keys).
    keys: Vec<u32>,
    /// Evaluations per sort in this `advance`: the Plan's, or 1 when it is
    /// done again after the grid outran its skin.
    sort_every: u32,
    /// Steps left on the last sort; 0: sort next.
    steps_left: u32,
    /// Calls of `advance` done again with a sort before every evaluation.
    redone: u64,
    /// Positions at the last sort (only when sorting less than every evaluation).
    pos_sorted: Vec<[f64; 2]>,
}

const ALL_STAGES: [Stage; 14] = [
    Stage::Sort,
    Stage::CellRanges,
    Stage::Density,
    Stage::WallVelocity,
    Stage::Viscosity,
    Stage::BodyForce,
    Stage::Skalak,
    Stage::Bending,
    Stage::Predict,
    Stage::Eos,
    Stage::WallPressure,
    Stage::Pressure,
    Stage::Shift,
    Stage::Correct,
];

impl CpuBackend {
    /// Set up from the initial state.
    pub fn new(
        geo: Geometry,
        prm: Params,
        plan: Plan,
        rings: Vec<Ring>,
        state: State,
    ) -> CpuBackend {
        let n = state.len();
        let grid = Grid::new(&geo, 2.0 * prm.h + plan.skin);
        let rings_for_bonds = rings.clone();
        CpuBackend {
            geo,
            grid,
            prm,
            dt: plan.dt,
            plan,
            rings,
            s: state,
            ranges: CellRanges::default(),
            nb: Neighbors::default(),
            slots: vec![0; n],
            acc: vec![[0.0; 2]; n],
            ghost: vec![[0.0; 2]; n],
            pos0: vec![[0.0; 2]; n],
            vel0: vec![[0.0; 2]; n],
            shift: vec![[0.0; 2]; n],
            seconds: vec![0.0; ALL_STAGES.len()],
            nb_seconds: 0.0,
            bonds: bonds_of(&rings_for_bonds, prm.bond_exclusion),
            keys: Vec::new(),
            sort_every: 1,
            steps_left: 0,
            redone: 0,
            pos_sorted: Vec::new(),
        }
    }

    /// Sorting less than every evaluation: that no particle has moved
    /// farther than the grid allows since the sort, checked after each
    /// `predict` and `correct` as the GPU's `guard_skin` does (the last
    /// `correct` before a sort too, which is one evaluation more than the
    /// pairs need).
    fn check_skin(&self) -> Result<()> {
        if self.sort_every <= 1 {
            return Ok(());
        }
        let moved2 = self
            .s
            .pos
            .iter()
            .zip(&self.pos_sorted)
            .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
            .fold(0.0, f64::max);
        let allowed = self.grid.allowed_move(self.prm.h);
        if moved2 > allowed * allowed {
            return Err(Error::Skin {
                sort_every: self.sort_every,
                moved: moved2.sqrt(),
                allowed,
                step: self.s.step,
                time: self.s.time,
            });
        }
        Ok(())
    }

    /// The CPU's neighbour table at the current positions, from the cells of
    /// the last sort (at a sort, the positions' own): the grid walk each GPU
    /// kernel does for itself, done once for the stages of an evaluation.
    /// Sorting less than every evaluation, the sort also keeps each
    /// particle's candidates within the cells' reach, and the evaluations
    /// between sorts take the pairs from them (the same table, bitwise,
    /// without walking the cells).
    fn rebuild_pairs(&mut self, at_sort: bool) {
        let t0 = Instant::now();
        if at_sort || !self.nb.rebuild_from_candidates(&self.s.pos) {
            self.nb.rebuild_at_cells(
                &self.grid,
                &self.ranges,
                &self.keys,
                &self.s.pos,
                Some(&self.s.kind),
                self.prm.h,
            );
        }
        if at_sort && self.sort_every > 1 {
            let reach = 2.0 * self.prm.h + 2.0 * self.grid.allowed_move(self.prm.h);
            self.nb
                .keep_candidates(&self.s.pos, Some(&self.s.kind), reach);
        }
        self.nb_seconds += t0.elapsed().as_secs_f64();
    }

    fn timed<T>(&mut self, stage: Stage, f: impl FnOnce(&mut Self) -> T) -> T {
        let t0 = Instant::now();
        let out = f(self);
        let k = ALL_STAGES.iter().position(|&s| s == stage).unwrap_or(0);
        self.seconds[k] += t0.elapsed().as_secs_f64();
        out
    }

    /// Stages `sort` and `cell_ranges`: reorder every per-particle array.
    fn sort_and_ranges(&mut self, carry_old: bool) {
        let sorted_keys = self.timed(Stage::Sort, |b| {
            grid::wrap_all(&b.geo, &mut b.s.pos);
            let (keys, order) = grid::sort(&b.grid, &b.s.pos);
            grid::gather_state(&order, &mut b.s);
            if carry_old {
                b.pos0 = grid::gather(&order, &b.pos0);
                b.vel0 = grid::gather(&order, &b.vel0);
            }
            for (slot, &id) in b.s.id.iter().enumerate() {
                b.slots[id as usize] = slot as u32;
            }
            keys
        });
        self.timed(Stage::CellRanges, |b| {
            b.ranges = grid::cell_ranges(&b.grid, &sorted_keys);
        });
        self.keys = sorted_keys;
        if self.sort_every > 1 {
            self.pos_sorted.clone_from(&self.s.pos);
        }
        self.rebuild_pairs(true);
    }

    /// One step of the two-step scheme (PHYSICS.md §3).
    fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        // Evaluation at r(t): viscosity, body force, membrane → predictor.
        if self.steps_left == 0 {
            self.sort_and_ranges(false);
            // With one sort per evaluation the step's second is `sort_and_ranges(true)`.
            self.steps_left = crate::plan::steps_per_sort(self.sort_every);
        } else {
            self.rebuild_pairs(false);
        }
        self.steps_left -= 1;
        self.timed(Stage::Density, |b| {
            density::density(&b.nb, &b.s.pos, &b.s.kind, &b.prm, &mut b.s.rho)
        });
        if self.plan.walls {
            self.timed(Stage::WallVelocity, |b| {
                wall::wall_velocity(&b.nb, &b.s.pos, &b.s.vel, &b.s.kind, &mut b.ghost)
            });
        } else {
            self.ghost.copy_from_slice(&self.s.vel);
        }
        self.timed(Stage::Viscosity, |b| {
            viscosity::viscosity(
                &b.nb, &b.s.pos, &b.ghost, &b.s.rho, &b.s.kind, &b.prm, &mut b.acc,
            )
        });
        if self.plan.stages.contains(&Stage::BodyForce) {
            self.timed(Stage::BodyForce, |b| {
                body_force::body_force(&b.s.kind, &b.prm, &mut b.acc)
            });
        }
        if self.plan.membrane {
            self.timed(Stage::Skalak, |b| {
                skalak::skalak(&b.geo, &b.rings, &b.slots, &b.s.pos, &b.prm, &mut b.acc)
            });
        }
        if self.plan.bending {
            self.timed(Stage::Bending, |b| {
                bending::bending(
                    &b.geo,
                    &b.rings,
                    &b.slots,
                    &b.s.pos,
                    b.prm.mass_membrane,
                    &mut b.acc,
                )
            });
        }
        self.timed(Stage::Predict, |b| {
            b.pos0.copy_from_slice(&b.s.pos);
            b.vel0.copy_from_slice(&b.s.vel);
            integrate::predict(&b.s.kind, &b.acc, dt, &mut b.s.pos, &mut b.s.vel)
        });
        // Evaluation at r̃: density, pressure → corrector.
        self.check_skin()?;
        if self.sort_every <= 1 {
            self.sort_and_ranges(true);
        } else {
            self.rebuild_pairs(false);
        }
        self.timed(Stage::Density, |b| {
            density::density(&b.nb, &b.s.pos, &b.s.kind, &b.prm, &mut b.s.rho)
        });
        self.timed(Stage::Eos, |b| {
            eos::eos(&b.s.rho, &b.s.kind, &b.prm, &mut b.s.p)
        });
        if self.plan.walls {
            self.timed(Stage::WallPressure, |b| {
                wall::wall_pressure(&b.nb, &b.s.pos, &b.s.kind, &b.prm, &mut b.s.rho, &mut b.s.p)
            });
        }
        self.timed(Stage::Pressure, |b| {
            pressure::pressure(
                &b.nb, &b.s.pos, &b.s.rho, &b.s.p, &b.s.kind, &b.s.id, &b.bonds, &b.prm, &mut b.acc,
            )
        });
        if self.plan.shifting {
            self.timed(Stage::Shift, |b| {
                shift::shift(
                    &b.nb,
                    &b.s.pos,
                    &b.s.vel,
                    &b.s.rho,
                    &b.s.kind,
                    &b.prm,
                    dt,
                    &mut b.shift,
                    &mut b.acc,
                )
            });
        }
        self.timed(Stage::Correct, |b| {
            integrate::correct(
                &b.s.kind,
                &b.acc,
                &b.pos0,
                &b.vel0,
                dt,
                b.plan.shifting.then_some(&b.shift[..]),
                &mut b.s.pos,
                &mut b.s.vel,
            )
        });
        self.s.time += dt;
        self.s.step += 1;
        self.check_skin()
    }
}

impl CpuBackend {
    /// `steps` steps sorting every `sort_every` evaluations. Each call starts
    /// from a sort and leaves the positions wrapped, so a run read back (or
    /// checkpointed and resumed) between calls goes on exactly as one that
    /// was not.
    fn advance_sorting(&mut self, steps: u64, sort_every: u32) -> Result<()> {
        self.sort_every = sort_every;
        self.steps_left = 0;
        let out = (0..steps).try_for_each(|_| self.step());
        grid::wrap_all(&self.geo, &mut self.s.pos);
        out
    }
}

/// Per membrane id, the ids of the ring neighbours (`k` each side, 0-2) that
/// exert no pressure on it (`u32::MAX` pads); `fluid.bond_exclusion`.
pub fn bonds_of(rings: &[Ring], k: u32) -> Vec<[u32; 4]> {
    let mut out = Vec::new();
    for ring in rings {
        let n = ring.len();
        let id = |m: usize| ring.first_id + (m % n) as u32;
        for m in 0..n {
            let none = u32::MAX;
            let b = match k {
                0 => [none; 4],
                1 => [id(m + n - 1), id(m + 1), none, none],
                _ => [id(m + n - 1), id(m + 1), id(m + n - 2), id(m + 2)],
            };
            if out.len() <= id(m) as usize {
                out.resize(id(m) as usize + 1, [none; 4]);
            }
            out[id(m) as usize] = b;
        }
    }
    out
}

impl Backend for CpuBackend {
    fn name(&self) -> &'static str {
        "cpu"
    }
    fn adapter(&self) -> String {
        format!(
            "CPU reference (f64, {} threads)",
            rayon::current_num_threads()
        )
    }
    fn set_dt(&mut self, dt: f64) {
        self.dt = dt;
    }
    fn advance(&mut self, steps: u64) -> Result<()> {
        // Sorting less often, the call is done again from its start with a
        // sort before every evaluation if a particle outran the skin (the
        // start-up of a seeded scene moves fluid faster than its flow does).
        if self.plan.sort_every > 1 {
            let start = self.s.clone();
            match self.advance_sorting(steps, self.plan.sort_every) {
                Err(Error::Skin { .. }) => {
                    self.s = start;
                    self.redone += 1;
                }
                out => return out,
            }
        }
        self.advance_sorting(steps, 1)
    }
    fn state(&mut self) -> State {
        self.s.clone()
    }
    fn redone(&self) -> u64 {
        self.redone
    }
    fn stage_seconds(&self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = ALL_STAGES
            .iter()
            .zip(&self.seconds)
            .filter(|(s, _)| self.plan.stages.contains(s))
            .map(|(s, &t)| (s.name().to_string(), t))
            .collect();
        // Right after cell_ranges, where the walk belongs.
        let at = out
            .iter()
            .position(|e| e.0 == "cell_ranges")
            .map_or(0, |k| k + 1);
        out.insert(at, ("neighbor_table".to_string(), self.nb_seconds));
        out
    }
}
