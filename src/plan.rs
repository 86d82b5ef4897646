//! The Plan: which stages a scene needs and the time-step limits of exactly
//! the effects that are on ("simulate only the effects a scene calls for").
//! Both backends run the same Plan.

use crate::physics::{self, dt_limit};
use crate::scene::Scene;
use crate::state::{Geometry, Kind, Ring, State};
use serde::Serialize;
use std::fmt;

/// One stage of the step, in the order [`Plan::stages`] lists them. Each has a
/// CPU function of the same name in `cpu/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Cell keys and a stable sort of particles into the uniform grid.
    Sort,
    /// Start/end of each grid cell in the sorted order.
    CellRanges,
    /// Density summation (eq. 2.16).
    Density,
    /// δ-SPH's density, evolved by the continuity equation with a diffusive
    /// term, in place of the summation (not in the paper;
    /// `fluid.scheme = "delta-sph"`): `ρ̃` at `r̃` with `ṽ`, for the pressure.
    Continuity,
    /// Wall ghost velocities extrapolated from the fluid (Adami et al. 2012).
    WallVelocity,
    /// Morris viscous acceleration (eq. 2.15).
    Viscosity,
    /// Body force `g`.
    BodyForce,
    /// Skalak springs between membrane nodes (eq. 2.4).
    Skalak,
    /// Element-bending-group bending (eq. 2.6, §2.5).
    Bending,
    /// Predictor: `ṽ = v + Δt a`, `r̃ = r + Δt ṽ` (§2.4 step 1).
    Predict,
    /// Tait equation of state (eq. 2.9).
    Eos,
    /// EDAC's pressure evolution, in place of the EOS (not in the paper;
    /// `fluid.scheme = "edac"`).
    Edac,
    /// Wall pressure and density extrapolated from the fluid (Adami et al. 2012).
    WallPressure,
    /// The transport velocity's offset from a background pressure (not in
    /// the paper; `fluid.scheme = "transport-velocity"`).
    Transport,
    /// Pressure acceleration (eq. 2.14), with Monaghan's artificial stress
    /// when on; in the transport-velocity scheme Adami et al.'s form.
    Pressure,
    /// Particle shifting down the concentration gradient (not in the paper; `fluid.shifting`).
    Shift,
    /// Corrector `v = ṽ + Δt a^p` (eq. 2.17 with its Δt) and positions (eq. 2.18).
    Correct,
    /// δ-SPH's density at the end of the step, `ρ(t + Δt)`, from `ρ(t)` with
    /// the rate at the corrected positions and each particle's mean velocity
    /// over the step, so that the density follows the positions the step
    /// takes (not in the paper; `fluid.scheme = "delta-sph"`).
    ContinuityStep,
}

impl Stage {
    /// Every stage, in the order of a step (for per-stage tables).
    pub const ALL: [Stage; 18] = [
        Stage::Sort,
        Stage::CellRanges,
        Stage::Density,
        Stage::Continuity,
        Stage::WallVelocity,
        Stage::Viscosity,
        Stage::BodyForce,
        Stage::Skalak,
        Stage::Bending,
        Stage::Predict,
        Stage::Eos,
        Stage::Edac,
        Stage::WallPressure,
        Stage::Transport,
        Stage::Pressure,
        Stage::Shift,
        Stage::Correct,
        Stage::ContinuityStep,
    ];

    /// The stage's name, as in `shaders/` and `cpu/`.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Sort => "sort",
            Stage::CellRanges => "cell_ranges",
            Stage::Density => "density",
            Stage::Continuity => "continuity",
            Stage::WallVelocity => "wall_velocity",
            Stage::Viscosity => "viscosity",
            Stage::BodyForce => "body_force",
            Stage::Skalak => "skalak",
            Stage::Bending => "bending",
            Stage::Predict => "predict",
            Stage::Eos => "eos",
            Stage::Edac => "edac",
            Stage::WallPressure => "wall_pressure",
            Stage::Transport => "transport",
            Stage::Pressure => "pressure",
            Stage::Shift => "shift",
            Stage::Correct => "correct",
            Stage::ContinuityStep => "continuity_step",
        }
    }
}

/// One time-step limit.
#[derive(Debug, Clone, Serialize)]
pub struct Limit {
    /// Which effect.
    pub name: &'static str,
    /// Its value.
    pub dt: f64,
}

/// What a scene needs.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// Stages per step, in order (the sort/density pair runs once at `r` and once at `r̃`;
    /// with `sort_every > 1` the sorts run once every `sort_every / 2` steps).
    pub stages: Vec<Stage>,
    /// The limits of the active effects.
    pub limits: Vec<Limit>,
    /// The time step used.
    pub dt: f64,
    /// Which limit set it (or "fixed" when the scene gives `run.dt`).
    pub dt_from: String,
    /// The sound speed `c` of the EOS (the scene's, or the rule's).
    pub sound_speed: f64,
    /// Walls present.
    pub walls: bool,
    /// Monaghan's artificial stress on.
    pub artificial_stress: bool,
    /// Membrane rings present.
    pub membrane: bool,
    /// Bending on.
    pub bending: bool,
    /// Viscosity contrast on (cytoplasm differs from plasma).
    pub viscosity_contrast: bool,
    /// Particle shifting on (`fluid.shifting > 0` in a flow that moves).
    pub shifting: bool,
    /// The transport-velocity scheme (`fluid.scheme`): stage `transport`
    /// moves the fluid off its velocity, and `pressure` takes Adami et al.'s
    /// form without Monaghan's artificial stress.
    pub transport: bool,
    /// EDAC's pressure evolution in place of the EOS (`fluid.scheme = "edac"`).
    pub edac: bool,
    /// δ-SPH's density evolved in place of the summation (`fluid.scheme =
    /// "delta-sph"`, stage `continuity`).
    pub continuity: bool,
    /// Evaluations (two a step) between neighbour-grid sorts
    /// (`resolution.sort_every`, or the CPU path's default; 1: a sort before
    /// each; [`Plan::for_gpu`] gives the GPU path's).
    pub sort_every: u32,
    /// How much wider than `2h` the grid's cells are made so that, between
    /// sorts, every pair within `2h` is still in the 3 × 3 cells round each
    /// particle's cell at its sort (0 when `sort_every` is 1). See [`skin`].
    pub skin: f64,
    /// The speeds the skin allows for: [`speed_bound`] and [`band_speed`]
    /// (taken from the initial state too, so that a resumed run gets the
    /// skin of the run it continues).
    #[serde(skip)]
    pub speeds: [f64; 2],
}

impl Plan {
    /// The Plan of a scene for its current state (Δt uses the current speed and strain).
    pub fn new(scene: &Scene, rings: &[Ring], state: &State, geo: &Geometry) -> Plan {
        let walls = scene.has_walls();
        let g = scene.body_force;
        let body = g[0] != 0.0 || g[1] != 0.0;
        let membrane = !rings.is_empty();
        let bending = rings.iter().any(|r| r.eb > 0.0);
        let scheme = scene.file.fluid.scheme;
        let transport = scheme.transports();
        let edac = scheme == crate::scene::Scheme::Edac;
        let continuity = scheme == crate::scene::Scheme::DeltaSph;
        let tensile_control = scene.file.fluid.tensile_control;
        let artificial_stress =
            (!transport && !tensile_control && scene.file.fluid.artificial_stress > 0.0)
                || scene.epsilon_positive() > 0.0;
        let viscosity_contrast = membrane && scene.mu_cytoplasm != scene.mu_plasma;
        let shifting = scene.file.fluid.shifting > 0.0 && scene.velocity_max > 0.0;
        let on = On {
            walls,
            body,
            membrane,
            bending,
            shifting,
        };
        let stages = if edac {
            midpoint_stages(on)
        } else {
            paper_stages(on, transport, continuity)
        };

        let limits = limits(scene, rings, state, geo);
        let (mut dt, mut dt_from) = limits.iter().map(|l| (l.dt, l.name.to_string())).fold(
            (f64::INFINITY, String::new()),
            |a, b| if b.0 < a.0 { b } else { a },
        );
        dt *= scene.file.run.dt_safety;
        if let Some(fixed) = scene.file.run.dt {
            dt = fixed;
            dt_from = "fixed".into();
        }
        let v_bound = speed_bound(scene, state);
        let v_band = band_speed(scene, rings, state, geo);
        let speeds = [v_bound, v_band];
        let sort_every = scene
            .sort_every_set()
            .unwrap_or_else(|| cpu_sort_every(dt, speeds, scene.h));
        let skin = skin(sort_every, dt, speeds, scene.h);
        Plan {
            stages,
            limits,
            dt,
            dt_from,
            sound_speed: scene.sound_speed,
            walls,
            artificial_stress,
            membrane,
            bending,
            viscosity_contrast,
            shifting,
            transport,
            edac,
            continuity,
            sort_every,
            skin,
            speeds,
        }
    }

    /// The Plan for the GPU path: the same, sorting as often as the scene
    /// asks or, where it does not, as [`gpu_sort_every`] chooses.
    pub fn for_gpu(mut self, scene: &Scene) -> Plan {
        let v = self.speeds;
        self.sort_every = scene
            .sort_every_set()
            .unwrap_or_else(|| gpu_sort_every(self.dt, v, scene.h));
        self.skin = skin(self.sort_every, self.dt, v, scene.h);
        self
    }

    /// Limits that a fixed `dt` exceeds, for a warning.
    pub fn violated(&self) -> Vec<&Limit> {
        self.limits
            .iter()
            .filter(|l| self.dt > l.dt * (1.0 + 1e-12))
            .collect()
    }
}

/// The optional effects a step's stages depend on.
#[derive(Clone, Copy)]
struct On {
    walls: bool,
    body: bool,
    membrane: bool,
    bending: bool,
    shifting: bool,
}

/// `s` onto the stages when its effect `c` is on.
fn when(st: &mut Vec<Stage>, c: bool, s: Stage) {
    if c {
        st.push(s)
    }
}

/// The forces evaluated with the velocities: viscosity, then the body force
/// and the membrane's where the scene has them.
fn forces(st: &mut Vec<Stage>, on: On) {
    st.push(Stage::Viscosity);
    when(st, on.body, Stage::BodyForce);
    when(st, on.membrane, Stage::Skalak);
    when(st, on.bending, Stage::Bending);
}

/// The paper's two-step scheme (§2.4): viscosity, body force and membrane at
/// `r(t)` → predictor, then density, EOS and pressure at `r̃` → corrector;
/// with `transport`, the transport velocity's offset before the pressure;
/// with `continuity` (δ-SPH), the density at `r(t)` is the state's, that at
/// `r̃` is evolved from it instead of summed, and the step's own is evolved
/// from it again after the corrector.
fn paper_stages(on: On, transport: bool, continuity: bool) -> Vec<Stage> {
    let mut st = vec![Stage::Sort, Stage::CellRanges];
    when(&mut st, !continuity, Stage::Density);
    when(&mut st, on.walls, Stage::WallVelocity);
    forces(&mut st, on);
    st.extend([Stage::Predict, Stage::Sort, Stage::CellRanges]);
    st.push(if continuity {
        Stage::Continuity
    } else {
        Stage::Density
    });
    st.push(Stage::Eos);
    when(&mut st, on.walls, Stage::WallPressure);
    when(&mut st, transport, Stage::Transport);
    st.push(Stage::Pressure);
    when(&mut st, on.shifting, Stage::Shift);
    st.push(Stage::Correct);
    when(&mut st, continuity, Stage::ContinuityStep);
    st
}

/// The EDAC scheme's midpoint step (Ramachandran & Puri 2019's
/// predictor-corrector): every rate (accelerations, the transport's, `ṗ`)
/// evaluated at `t`, a half step (`predict`), every rate again there, and
/// the whole step from `t` with them (`correct`).
fn midpoint_stages(on: On) -> Vec<Stage> {
    let mut eval = vec![Stage::Sort, Stage::CellRanges, Stage::Density];
    when(&mut eval, on.walls, Stage::WallVelocity);
    when(&mut eval, on.walls, Stage::WallPressure);
    forces(&mut eval, on);
    eval.extend([Stage::Edac, Stage::Transport, Stage::Pressure]);
    let mut st = eval.clone();
    st.push(Stage::Predict);
    st.extend(eval);
    st.push(Stage::Correct);
    st
}

/// The larger of the flow's speed scale and the fastest moving particle.
fn speed_bound(scene: &Scene, state: &State) -> f64 {
    let mut v_max = scene.velocity_max;
    for (v, &k) in state.vel.iter().zip(&state.kind) {
        if Kind::from_u32(k).is_moving() {
            v_max = v_max.max((v[0] * v[0] + v[1] * v[1]).sqrt());
        }
    }
    v_max
}

/// How fast particles may part within a band of two rows of cells
/// (`crate::skin`): the flow's largest shear rate across the larger of two
/// rows and a cell's extent (half its rest perimeter, its longest chord at
/// most), or the initial state's own spread by bands, whichever is larger.
/// In a straight channel the shear rate is the walls' (`ΔU/W`) plus a body
/// force's at the wall (`|g| W/2ν`); elsewhere `4 U_max/H`, plane
/// Poiseuille's at the wall for the box's height.
fn band_speed(scene: &Scene, rings: &[Ring], state: &State, geo: &Geometry) -> f64 {
    let rate = match scene.gap {
        Some([y0, y1]) => {
            let w = y1 - y0;
            let nu = scene.mu_plasma / scene.file.fluid.density;
            let g = scene.body_force[0].hypot(scene.body_force[1]);
            (scene.wall_velocity[1] - scene.wall_velocity[0]).abs() / w + g * w / (2.0 * nu)
        }
        None => 4.0 * scene.velocity_max / scene.file.domain.height,
    };
    let rows = 4.0 * scene.h * (1.0 + CHEAP_SKIN);
    let cell = rings.iter().map(|r| 0.5 * r.perimeter0).fold(0.0, f64::max);
    let grid = crate::cpu::grid::Grid::new(geo, 0.5 * rows);
    let mut spread = crate::skin::Spread::new(grid.n[1] as usize, 1.0);
    for (p, v) in state.pos.iter().zip(&state.vel) {
        spread.add(grid.coords(*p)[1] as usize, *v, 1.0);
    }
    (rate * rows.max(cell)).max(spread.band_need(grid.periodic[1]))
}

/// The grid's skin for `sort_every = K` evaluations per sort, for the
/// `speeds` [`speed_bound`] and [`band_speed`]. Between two sorts a
/// particle moves at most `⌈K/2⌉` steps' worth (the predictor's evaluation
/// is a whole step ahead of the one before it), and the guard's tests
/// (`crate::skin`) need `2 max |d|` (absolute) or the bands' spread of `d`
/// as room beyond `2h`: the skin allows three times either's growth at
/// these speeds, the smaller of the two; but no thinner than
/// [`CHEAP_SKIN`] of `2h` where the absolute test's is thicker than that
/// (that much room costs little, and it covers more of a seeded start,
/// whose density error pushes neighbours apart several times faster than
/// the flow will), and at least `0.02 h` (scenes at rest). The backends
/// check the real displacements at every evaluation, and a call of
/// `advance` where the room was exceeded is done again sorting before each.
pub fn skin(sort_every: u32, dt: f64, speeds: [f64; 2], h: f64) -> f64 {
    if sort_every <= 1 {
        return 0.0;
    }
    let steps = sort_every.div_ceil(2) as f64;
    let [v_bound, v_band] = speeds;
    let absolute = 3.0 * steps * dt * 2.0 * v_bound;
    let band = 3.0 * steps * dt * v_band;
    absolute.min(band.max(CHEAP_SKIN * 2.0 * h)).max(0.02 * h)
}

/// The skin that widens the cells by little, as a share of their `2h`:
/// on lavapipe the fastest measured K had a skin of 7-14 % of `2h`, and K =
/// 16 was slower than 1 where its skin was 41 % (`docs/performance.md`).
pub const CHEAP_SKIN: f64 = 0.15;

/// `resolution.sort_every` on the GPU path where a scene leaves it unset:
/// the largest of 64, 32, 16, 8, 4 and 2 whose [`skin`] is at most
/// [`CHEAP_SKIN`] of `2h`, else 1. A sort is a chain of dependent
/// dispatches (14 of a shear step's 23 sorting before each evaluation),
/// and the skin widens every pair loop by `(1 + skin/2h)²` in candidates.
pub fn gpu_sort_every(dt: f64, speeds: [f64; 2], h: f64) -> u32 {
    fewest_sorts(&[64, 32, 16, 8, 4, 2], CHEAP_SKIN, dt, speeds, h)
}

/// The first of `ks` (largest first) whose [`skin`] is at most `share` of
/// `2h`, else 1: the rule of [`gpu_sort_every`] and [`cpu_sort_every`].
fn fewest_sorts(ks: &[u32], share: f64, dt: f64, speeds: [f64; 2], h: f64) -> u32 {
    ks.iter()
        .copied()
        .find(|&k| skin(k, dt, speeds, h) <= share * 2.0 * h)
        .unwrap_or(1)
}

/// The widest skin the CPU path takes to sort less often, as a share of
/// `2h`. On the CPU a sort and its candidate lists cost about two pair
/// sweeps, and the skin widens every sweep by `(1 + skin/2h)²` in
/// candidates: on Taylor-Green at 40,000 particles (skin 55 % of `2h` at
/// K = 16, 27 % at 8, 14 % at 4) K = 4 ran 1.2-1.8 times K = 16, while
/// the shear scenes (5-15 % at K = 16) run fastest at 16
/// (`docs/performance.md`).
pub const CPU_CHEAP_SKIN: f64 = 0.2;

/// `resolution.sort_every` on the CPU path where a scene leaves it unset:
/// the largest of 16, 8, 4 and 2 whose [`skin`] is at most
/// [`CPU_CHEAP_SKIN`] of `2h`, else 1 (the GPU's rule, [`gpu_sort_every`],
/// with the CPU's costs: sorting less often than 16 measured no faster
/// there).
pub fn cpu_sort_every(dt: f64, speeds: [f64; 2], h: f64) -> u32 {
    fewest_sorts(&[16, 8, 4, 2], CPU_CHEAP_SKIN, dt, speeds, h)
}

/// Steps one sort of the grid serves at `sort_every` evaluations per sort
/// (1 when sorting before every evaluation).
pub fn steps_per_sort(sort_every: u32) -> u32 {
    (sort_every / 2).max(1)
}

/// The time-step limits of the active effects (docs/physics.md §3).
pub fn limits(scene: &Scene, rings: &[Ring], state: &State, geo: &Geometry) -> Vec<Limit> {
    let rho0 = scene.file.fluid.density;
    let h = scene.h;
    let v_max = speed_bound(scene, state);
    let mu_max = if rings.is_empty() {
        scene.mu_plasma
    } else {
        scene.mu_plasma.max(scene.mu_cytoplasm)
    };
    let mut out = vec![
        Limit {
            name: "viscous",
            dt: dt_limit::viscous(rho0, h, mu_max),
        },
        Limit {
            name: "acoustic",
            dt: dt_limit::acoustic(h, scene.sound_speed, v_max),
        },
    ];
    let prm = crate::params::Params::new(scene);
    let nu_p = prm.pressure_diffusion;
    if nu_p > 0.0 {
        out.push(Limit {
            name: "pressure_diffusion",
            dt: dt_limit::pressure_diffusion(h, nu_p),
        });
    }
    let delta = prm.density_diffusion;
    if delta > 0.0 {
        // δ-SPH's diffusion, a Laplacian of ρ with diffusivity δ h c.
        out.push(Limit {
            name: "density_diffusion",
            dt: dt_limit::pressure_diffusion(h, delta * h * scene.sound_speed),
        });
    }
    if let (Some(tau), false) = (scene.file.fluid.edac_relaxation, rings.is_empty()) {
        out.push(Limit {
            name: "edac_relaxation",
            dt: dt_limit::edac_relaxation(tau),
        });
    }
    let g = (scene.body_force[0].powi(2) + scene.body_force[1].powi(2)).sqrt();
    if g > 0.0 {
        out.push(Limit {
            name: "body_force",
            dt: dt_limit::body_force(h, g),
        });
    }
    if let (Some(m), false) = (scene.moduli, rings.is_empty()) {
        let slots = state.slots();
        let mut spring = f64::INFINITY;
        let mut bend = f64::INFINITY;
        for ring in rings {
            let n = ring.len();
            for k in 0..n {
                let a = state.pos[slots[ring.first_id as usize + k] as usize];
                let b = state.pos[slots[ring.first_id as usize + (k + 1) % n] as usize];
                let d = geo.delta(b, a);
                let lam = (d[0] * d[0] + d[1] * d[1]).sqrt() / ring.l0[k];
                let stiff =
                    physics::skalak_stiffness(lam, m.es * ring.shear_scale, m.c).max(1e-300);
                spring = spring.min(dt_limit::springs(scene.membrane_mass, ring.l0[k], stiff));
                if ring.eb > 0.0 {
                    bend = bend.min(dt_limit::bending(scene.membrane_mass, ring.l0[k], ring.eb));
                }
            }
        }
        out.push(Limit {
            name: "springs",
            dt: spring,
        });
        if bend.is_finite() {
            out.push(Limit {
                name: "bending",
                dt: bend,
            });
        }
    }
    out
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.stages.iter().map(|s| s.name()).collect();
        writeln!(f, "plan: {}", names.join(" → "))?;
        writeln!(f, "  sound speed c = {:.4}", self.sound_speed)?;
        for l in &self.limits {
            let mark = if l.name == self.dt_from {
                "  ← smallest"
            } else {
                ""
            };
            writeln!(f, "  Δt limit {:<11} {:.4e}{mark}", l.name, l.dt)?;
        }
        if self.sort_every > 1 {
            writeln!(
                f,
                "  neighbour grid sorted every {} evaluations, skin {:.4e}",
                self.sort_every, self.skin
            )?;
        }
        write!(f, "  Δt = {:.4e} ({})", self.dt, self.dt_from)
    }
}
