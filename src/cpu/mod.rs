//! The CPU reference path: one function per stage, each the twin of the
//! shader of the same name; `CpuBackend::step` reads like the algorithm.

pub mod bending;
pub mod body_force;
pub mod continuity;
pub mod density;
pub mod edac;
pub mod eos;
pub mod grid;
pub mod integrate;
pub mod pressure;
pub mod shift;
pub mod skalak;
pub mod transport;
pub mod viscosity;
pub mod wall;

use crate::backend::Backend;
use crate::error::{Error, Result};
use crate::params::Params;
use crate::plan::{Plan, Stage};
use crate::skin::Spread;
use crate::state::DVec2;
use crate::state::{Geometry, Ring, State};
use grid::{CellRanges, Grid, Neighbors};
use rayon::prelude::*;
use std::time::Instant;

/// Run `f` on one of rayon's worker threads. The CPU stages' parallel loops
/// (a dozen a step) are then shared out among the workers directly, rather
/// than each handed to the pool from outside it and waited for on a lock,
/// which costs a sleep and a wake-up per loop. The arithmetic is the same;
/// runs and benches time their steps inside it (docs/performance.md).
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
    /// Neighbour candidates from the last sort.
    nb: Neighbors,
    slots: Vec<u32>,
    acc: Vec<DVec2>,
    ghost: Vec<DVec2>,
    pos0: Vec<DVec2>,
    vel0: Vec<DVec2>,
    /// Particle shifts of the step (stage `shift` or `transport`, when on).
    shift: Vec<DVec2>,
    /// Stage `edac`'s `ṗ` and each particle's neighbourhood mean pressure,
    /// and the midpoint step's `p(t)` (empty unless the Plan has `edac`).
    p_rate: Vec<f64>,
    p_avg: Vec<f64>,
    p0: Vec<f64>,
    /// δ-SPH's `ρ(t)` during a step and each particle's mean velocity over
    /// it (empty unless the Plan has `continuity`).
    rho0: Vec<f64>,
    vel_mean: Vec<DVec2>,
    /// The stages' per-particle temporaries.
    scratch: Scratch,
    seconds: Vec<f64>,
    /// Wall seconds building the neighbour table (the CPU's grid walk).
    nb_seconds: f64,
    /// Per membrane id, the ids of its ring neighbours whose pressure pair is excluded.
    bonds: Vec<[u32; 4]>,
    /// Stage `sort`'s memory; its keys: each slot's cell at the last sort.
    sorter: grid::Sorter,
    /// Evaluations per sort in this `advance`: the Plan's, or 1 when it is
    /// done again after the grid outran its skin.
    sort_every: u32,
    /// Steps left on the last sort; 0: sort next.
    steps_left: u32,
    /// Calls of `advance` done again with a sort before every evaluation.
    redone: u64,
    /// Positions at the last sort (only when sorting less than every evaluation).
    pos_sorted: Vec<DVec2>,
    /// The displacements since the sorts of this call, by row of the grid.
    spread: Spread,
    /// The skin's checks since the last sort.
    checks_since_sort: u32,
    /// Each row's part of the spread at a check ([`Spread::of_row`]).
    row_parts: Vec<(u32, (f64, [f64; 4]))>,
}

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
        let edac_n = if plan.edac { n } else { 0 };
        let delta_n = if plan.continuity { n } else { 0 };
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
            acc: vec![DVec2::ZERO; n],
            ghost: vec![DVec2::ZERO; n],
            pos0: vec![DVec2::ZERO; n],
            vel0: vec![DVec2::ZERO; n],
            shift: vec![DVec2::ZERO; n],
            p_rate: vec![0.0; edac_n],
            p_avg: vec![0.0; edac_n],
            p0: vec![0.0; edac_n],
            rho0: vec![0.0; delta_n],
            vel_mean: vec![DVec2::ZERO; delta_n],
            scratch: Scratch::default(),
            seconds: vec![0.0; Stage::ALL.len()],
            nb_seconds: 0.0,
            bonds: bonds_of(&rings_for_bonds, prm.bond_exclusion),
            sorter: grid::Sorter::default(),
            sort_every: 1,
            steps_left: 0,
            redone: 0,
            pos_sorted: Vec::new(),
            spread: Spread::new(0, 1.0),
            checks_since_sort: 0,
            row_parts: Vec::new(),
        }
    }

    /// Sorting less than every evaluation: that every pair within `2h` is
    /// still among the sort's candidates (`crate::skin`), from the
    /// displacements since the sort gathered over the call, checked after
    /// each `predict` and `correct` as the GPU's `guard_skin` does (the last
    /// `correct` before a sort too, which is one evaluation more than the
    /// pairs need).
    fn check_skin(&mut self) -> Result<()> {
        if self.sort_every <= 1 {
            return Ok(());
        }
        let nx = self.grid.n[0];
        self.checks_since_sort += 1;
        let tau = crate::skin::steps_since_sort(self.checks_since_sort, self.plan.edac);
        // Row by row in parallel: the particles of a row of cells at the
        // sort are a run of slots.
        let (pos, at_sort, keys) = (&self.s.pos, &self.pos_sorted, &self.sorter.keys);
        self.nb
            .row_starts()
            .par_windows(2)
            .map(|w| {
                let d = (w[0]..w[1]).map(|i| pos[i] - at_sort[i]);
                (keys[w[0]] / nx, Spread::of_row(d, tau))
            })
            .collect_into_vec(&mut self.row_parts);
        let spread = &mut self.spread;
        for &(row, part) in &self.row_parts {
            spread.merge(row as usize, part);
        }
        let allowed = self.grid.allowed_move(self.prm.h);
        if !spread.holds(2.0 * allowed, self.grid.periodic[1]) {
            return Err(Error::Skin {
                sort_every: self.sort_every,
                moved: spread.moved2.sqrt(),
                allowed,
                parted: spread.band_need(self.grid.periodic[1]),
                step: self.s.step,
                time: self.s.time,
            });
        }
        Ok(())
    }

    /// The skin guard's spread over the last call of `advance` sorting less
    /// than every evaluation (`crate::skin`).
    pub fn skin_spread(&self) -> &Spread {
        &self.spread
    }

    /// Stage `sort`'s neighbour lists: each particle's candidates from the
    /// cells of the sort, within `2h` when sorting before every evaluation,
    /// else within the cells' side, which holds every pair within `2h` while
    /// the skin does. The stages of every evaluation until the next sort take
    /// their pairs from them.
    fn rebuild_pairs(&mut self) {
        let t0 = Instant::now();
        let reach = if self.sort_every > 1 {
            2.0 * self.prm.h + 2.0 * self.grid.allowed_move(self.prm.h)
        } else {
            2.0 * self.prm.h
        };
        self.nb.rebuild_at_cells(
            &self.grid,
            &self.ranges,
            &self.sorter.keys,
            &self.s.pos,
            Some(&self.s.kind),
            self.prm.h,
            reach,
        );
        self.nb_seconds += t0.elapsed().as_secs_f64();
    }

    fn timed<T>(&mut self, stage: Stage, f: impl FnOnce(&mut Self) -> T) -> T {
        let t0 = Instant::now();
        let out = f(self);
        let k = stage as usize;
        self.seconds[k] += t0.elapsed().as_secs_f64();
        out
    }

    /// Stage `sort`: reorder every per-particle array by cell (`carry_old`:
    /// the predictor's saved `r(t)` and `v(t)` too).
    fn sort(&mut self, carry_old: bool) {
        self.timed(Stage::Sort, |b| {
            grid::wrap_all(&b.geo, &mut b.s.pos);
            let sorter = &mut b.sorter;
            sorter.sort(&b.grid, &b.s.pos);
            sorter.gather_state(&mut b.s);
            if carry_old {
                sorter.gather_vec2s(&mut b.pos0);
                sorter.gather_vec2s(&mut b.vel0);
                if b.plan.edac {
                    sorter.gather_floats(&mut b.p0);
                }
            }
            for (slot, &id) in b.s.id.iter().enumerate() {
                b.slots[id as usize] = slot as u32;
            }
        });
        if self.sort_every > 1 {
            self.pos_sorted.clone_from(&self.s.pos);
            self.checks_since_sort = 0;
        }
    }

    /// Whether the Plan's `sort` (and `cell_ranges`) at this point of the
    /// step is due: at `r(t)` once every `sort_every / 2` steps, at `r̃` only
    /// when sorting before every evaluation (between sorts the skin is
    /// checked there instead).
    fn sort_due(&mut self, predicted: bool) -> Result<bool> {
        if predicted {
            self.check_skin()?;
            return Ok(self.sort_every <= 1);
        }
        let due = self.steps_left == 0;
        if due {
            self.steps_left = crate::plan::steps_per_sort(self.sort_every);
        }
        self.steps_left -= 1;
        Ok(due)
    }

    /// One stage of the Plan; `predicted`: after the predictor (at `r̃`).
    fn run_stage(&mut self, stage: Stage, predicted: bool, sorting: &mut bool) -> Result<()> {
        let dt = self.dt;
        match stage {
            Stage::Sort => {
                *sorting = self.sort_due(predicted)?;
                if *sorting {
                    self.sort(predicted);
                }
            }
            Stage::CellRanges => {
                if *sorting {
                    self.timed(Stage::CellRanges, |b| {
                        grid::fill_cell_ranges(&b.grid, &b.sorter.keys, &mut b.ranges);
                    });
                    self.rebuild_pairs();
                }
            }
            Stage::Density => self.timed(stage, |b| {
                density::density(&b.nb, &b.s.pos, &b.s.kind, &b.prm, &mut b.s.rho)
            }),
            Stage::Continuity | Stage::ContinuityStep => self.evolve_density(stage),
            Stage::WallVelocity => self.timed(stage, |b| {
                wall::wall_velocity(&b.nb, &b.s.pos, &b.s.vel, &b.s.kind, &mut b.ghost)
            }),
            Stage::Viscosity => {
                if !self.plan.walls {
                    self.ghost.copy_from_slice(&self.s.vel);
                }
                self.timed(stage, |b| {
                    viscosity::viscosity(
                        &b.nb, &b.s.pos, &b.ghost, &b.s.rho, &b.s.kind, &b.prm, &mut b.acc,
                    )
                })
            }
            Stage::BodyForce => self.timed(stage, |b| {
                body_force::body_force(&b.s.kind, &b.prm, &mut b.acc)
            }),
            Stage::Skalak => self.timed(stage, |b| {
                skalak::skalak(&b.geo, &b.rings, &b.slots, &b.s.pos, &b.prm, &mut b.acc)
            }),
            Stage::Bending => self.timed(stage, |b| {
                let m = b.prm.mass_membrane;
                bending::bending(&b.geo, &b.rings, &b.slots, &b.s.pos, m, &mut b.acc)
            }),
            Stage::Predict => self.timed(stage, |b| {
                b.pos0.copy_from_slice(&b.s.pos);
                b.vel0.copy_from_slice(&b.s.vel);
                if b.plan.edac {
                    b.p0.copy_from_slice(&b.s.p);
                    b.midpoint(0.5 * dt);
                } else {
                    integrate::predict(&b.s.kind, &b.acc, dt, &mut b.s.pos, &mut b.s.vel)
                }
            }),
            Stage::Eos => self.timed(stage, |b| eos::eos(&b.s.rho, &b.s.kind, &b.prm, &mut b.s.p)),
            Stage::Edac => self.timed(stage, |b| {
                let s = &b.s;
                let (rate, avg) = (&mut b.p_rate, &mut b.p_avg);
                edac::edac(
                    &b.nb,
                    &s.pos,
                    &s.vel,
                    &s.rho,
                    &s.p,
                    &s.kind,
                    &b.prm,
                    &mut b.scratch,
                    rate,
                    avg,
                );
            }),
            Stage::WallPressure => self.timed(stage, |b| {
                let s = &mut b.s;
                let scratch = &mut b.scratch;
                wall::wall_pressure(
                    &b.nb, &s.pos, &s.kind, &b.prm, scratch, &mut s.rho, &mut s.p,
                )
            }),
            Stage::Transport => self.timed(stage, |b| {
                let s = &b.s;
                let (scratch, out) = (&mut b.scratch, &mut b.shift);
                transport::transport(&b.nb, &s.pos, &s.rho, &s.kind, &b.prm, scratch, out)
            }),
            Stage::Pressure => self.timed(stage, |b| {
                let s = &b.s;
                let transported = b.plan.transport.then_some(pressure::Transported {
                    vel: &s.vel,
                    background: &b.shift,
                    dt,
                    p_avg: b.plan.edac.then_some(&b.p_avg[..]),
                });
                pressure::pressure(
                    &b.nb,
                    &s.pos,
                    &s.rho,
                    &s.p,
                    &s.kind,
                    &s.id,
                    &b.bonds,
                    &b.prm,
                    transported,
                    &mut b.scratch,
                    &mut b.acc,
                )
            }),
            Stage::Shift => self.timed(stage, |b| {
                let s = &b.s;
                shift::shift(
                    &b.nb,
                    &s.pos,
                    &s.vel,
                    &s.rho,
                    &s.kind,
                    &b.prm,
                    dt,
                    &mut b.shift,
                    &mut b.acc,
                )
            }),
            Stage::Correct => {
                self.timed(stage, |b| {
                    if b.plan.edac {
                        return b.midpoint(dt);
                    }
                    let shift = if b.plan.shifting {
                        Some((&b.shift[..], 1.0))
                    } else {
                        b.plan.transport.then_some((&b.shift[..], 0.5 * dt * dt))
                    };
                    let s = &mut b.s;
                    integrate::correct(
                        &s.kind, &b.acc, &b.pos0, &b.vel0, dt, shift, &mut s.pos, &mut s.vel,
                    )
                });
                self.s.time += dt;
                self.s.step += 1;
                self.check_skin()?;
            }
        }
        Ok(())
    }

    /// δ-SPH's density from `ρ(t)`: stage `continuity` (at `r̃` with `ṽ`,
    /// keeping `ρ(t)` first) or `continuity_step` (after the corrector, with
    /// each particle's mean velocity over the step).
    fn evolve_density(&mut self, stage: Stage) {
        let dt = self.dt;
        self.timed(stage, |b| {
            let s = &mut b.s;
            let vel = if stage == Stage::Continuity {
                b.rho0.copy_from_slice(&s.rho);
                &s.vel
            } else {
                let shift = b.plan.shifting.then_some(&b.shift[..]);
                integrate::mean_velocity(&b.vel0, &s.vel, shift, dt, &mut b.vel_mean);
                &b.vel_mean
            };
            let rate = &mut b.scratch.rates;
            let (nb, prm) = (&b.nb, &b.prm);
            continuity::continuity(nb, &s.pos, vel, &s.kind, prm, dt, rate, &b.rho0, &mut s.rho)
        })
    }

    /// A stretch `tau` of the EDAC scheme's midpoint step from its start
    /// (stages `predict` and `correct` there).
    fn midpoint(&mut self, tau: f64) {
        let k = integrate::Rates {
            acc: &self.acc,
            background: &self.shift,
            p_rate: &self.p_rate,
        };
        let start = integrate::Start {
            pos: &self.pos0,
            vel: &self.vel0,
            p: &self.p0,
        };
        let s = &mut self.s;
        integrate::midpoint(&s.kind, k, start, tau, &mut s.pos, &mut s.vel, &mut s.p);
    }

    /// One step of the two-step scheme (`docs/physics.md`): the Plan's
    /// stages in its order, the evaluation at `r(t)` (viscosity, body force,
    /// membrane → predictor), then at `r̃` (density, pressure → corrector).
    fn step(&mut self) -> Result<()> {
        let (mut predicted, mut sorting) = (false, false);
        for k in 0..self.plan.stages.len() {
            let stage = self.plan.stages[k];
            self.run_stage(stage, predicted, &mut sorting)?;
            predicted |= stage == Stage::Predict;
        }
        Ok(())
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
        let tau_max = crate::skin::tau_max(steps, sort_every);
        self.spread.reset(self.grid.n[1] as usize, tau_max);
        let out = (0..steps).try_for_each(|_| self.step());
        grid::wrap_all(&self.geo, &mut self.s.pos);
        out
    }
}

/// The per-particle temporaries of the stages that need them (`pressure`,
/// `wall_pressure`, `edac`, `transport`, `continuity`), their memory kept from call to
/// call so that a step allocates nothing; each stage sets what it reads.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Two numbers a particle (`pressure`'s `p/ρ²` and `R`; `wall_pressure`'s `p` and `ρ`).
    pub pairs: Vec<[f64; 2]>,
    /// `V² = (m/ρ)²` a particle ([`volumes_squared`]).
    pub v2: Vec<f64>,
    /// Three sums a particle (`edac`'s `ṗ`, `Σ p_j` and count).
    pub sums: Vec<glam::DVec3>,
    /// One rate a particle (`continuity`'s `dρ/dt`).
    pub rates: Vec<f64>,
}

/// Each particle's `V² = (m/ρ)²` (the transport-velocity and EDAC pair
/// weights `V_i² + V_j²`) into `v2`.
pub fn volumes_squared(v2: &mut Vec<f64>, rho: &[f64], kind: &[u32], prm: &Params) {
    use rayon::prelude::*;
    v2.resize(rho.len(), 0.0);
    v2.par_iter_mut()
        .enumerate()
        .for_each(|(j, v)| *v = (prm.mass_of(kind[j]) / rho[j]).powi(2));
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
    fn plan(&self) -> &Plan {
        &self.plan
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
        let mut out: Vec<(String, f64)> = Stage::ALL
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
