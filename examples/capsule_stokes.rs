//! A shear scene's membrane in creeping flow, without SPH: the same rings,
//! springs (stage `skalak`, eq. 2.4) and bending groups (stage `bending`,
//! §2.5), but the fluid is Stokes flow solved by regularized Stokeslets. It
//! answers what the membrane model itself does in the scene's flow, apart
//! from the particle method: where it treads and where it tumbles (Fig. 4),
//! its shape and its perimeter (Fig. 3).
//!
//! With the same viscosity inside and out (the scenes' ratio 1) the membrane
//! moves with the fluid, whose velocity is the undisturbed shear
//! `k (y - H/2)` plus the Stokeslets of the nodes' forces. Regularized
//! (Cortez, Fauci & Medovikov 2005), a force `F` at the origin moves the
//! fluid at `r` by `[A F + B (F·r) r] / (4πμ)`, with
//! `A = -ln(r² + ε²)/2 + ε²/(r² + ε²)`, `B = 1/(r² + ε²)`, a
//! divergence-free field. `ε` is `reg` times the mean rest segment.
//!
//! In the scene's box (the default) the walls `y = 0, H` are rows of
//! Stokeslets at the membrane's spacing; their forces are solved for at each
//! evaluation so that the cell's disturbance vanishes on them (one matrix,
//! inverted once). Cell and walls repeat with the period `L` along x,
//! `images` periods either side. `--unbounded` drops walls and images.
//! Time stepping is the midpoint rule; the step is the node-scale bending or
//! spring relaxation time times `dt_safety` (halving it must not change the
//! answer).
//!
//! `cargo run --release --example capsule_stokes -- CASE [key=value...]
//! [--unbounded] [--reg 1.0] [--images 4] [--dt-safety 1.0] [--every 0.25]`
//! prints the cell every `every`/k and, at the end, the verdict of the SPH
//! runs' own tracker (`analysis::CellTracker`): motion, the first passage of
//! the axis through -90°, the tumbling period and the half-turn means
//! (docs/cell.md, "The same membrane without SPH" and "What the continuum
//! asks of the membrane").

use rayon::prelude::*;
use rbc_sph::analysis::{cell_shape, ring_polygon, CellTracker};
use rbc_sph::cpu::{bending::bending, skalak::skalak};
use rbc_sph::params::Params;
use rbc_sph::scene::{seed, Flow};
use rbc_sph::state::{dvec2, DVec2};
use rbc_sph::state::{Geometry, Ring};
use rbc_sph::Scene;
use std::f64::consts::PI;

/// The scene, its overrides and the solver's options.
#[derive(clap::Parser)]
struct Opts {
    /// A shear scene file.
    case: std::path::PathBuf,
    /// Scene overrides, `key=value`.
    sets: Vec<String>,
    /// Unbounded shear: no walls, no periodic images.
    #[arg(long)]
    unbounded: bool,
    /// Blob width ε over the mean rest segment.
    #[arg(long, default_value_t = 1.0)]
    reg: f64,
    /// Periodic images each side.
    #[arg(long, default_value_t = 4)]
    images: i32,
    /// Step over the node-scale relaxation time's estimate.
    #[arg(long, default_value_t = 1.0)]
    dt_safety: f64,
    /// Print the cell every this many shear times.
    #[arg(long, default_value_t = 0.25)]
    every: f64,
}

/// The symmetric 2×2 regularized Stokeslet, summed over the x-shifts, as
/// (xx, xy, yy), without the 1/(4πμ).
fn kernel(r: DVec2, eps2: f64, shifts: &[f64]) -> [f64; 3] {
    let mut k = [0.0; 3];
    for s in shifts {
        let (x, y) = (r[0] - s, r[1]);
        let r2 = x * x + y * y + eps2;
        let a = -0.5 * r2.ln() + eps2 / r2;
        k[0] += a + x * x / r2;
        k[1] += x * y / r2;
        k[2] += a + y * y / r2;
    }
    k
}

fn apply(k: [f64; 3], f: DVec2) -> DVec2 {
    dvec2(k[0] * f[0] + k[1] * f[1], k[1] * f[0] + k[2] * f[1])
}

/// Gauss-Jordan inverse with partial pivoting of a dense `n × n` matrix.
fn invert(mut a: Vec<f64>, n: usize) -> Vec<f64> {
    let mut inv = vec![0.0; n * n];
    for i in 0..n {
        inv[i * n + i] = 1.0;
    }
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
            .unwrap();
        for j in 0..n {
            a.swap(c * n + j, p * n + j);
            inv.swap(c * n + j, p * n + j);
        }
        let d = 1.0 / a[c * n + c];
        for j in 0..n {
            a[c * n + j] *= d;
            inv[c * n + j] *= d;
        }
        for i in 0..n {
            if i != c {
                let f = a[i * n + c];
                if f != 0.0 {
                    for j in 0..n {
                        a[i * n + j] -= f * a[c * n + j];
                        inv[i * n + j] -= f * inv[c * n + j];
                    }
                }
            }
        }
    }
    inv
}

/// The flow: shear, the walls' Stokeslets and their response.
struct Stokes {
    k: f64,
    mid: f64,
    over_4pi_mu: f64,
    eps2: f64,
    shifts: Vec<f64>,
    walls: Vec<DVec2>,
    /// Inverse of the walls' self-influence (2M × 2M).
    wall_inv: Vec<f64>,
}

impl Stokes {
    fn new(scene: &Scene, l0: f64, o: &Opts) -> Stokes {
        let Flow::Shear { shear_rate, .. } = scene.file.flow else {
            panic!("capsule_stokes needs a shear scene");
        };
        let (length, height) = (scene.file.domain.length, scene.file.domain.height);
        let eps2 = (o.reg * l0).powi(2);
        let (shifts, walls) = if o.unbounded {
            (vec![0.0], vec![])
        } else {
            let m = (length / l0).round() as usize;
            let ds = length / m as f64;
            let row = |y: f64| (0..m).map(move |i| dvec2((i as f64 + 0.5) * ds, y));
            let shifts = (-o.images..=o.images).map(|p| p as f64 * length).collect();
            (shifts, row(0.0).chain(row(height)).collect::<Vec<_>>())
        };
        let n = 2 * walls.len();
        let mut mat = vec![0.0; n * n];
        for (i, a) in walls.iter().enumerate() {
            for (j, b) in walls.iter().enumerate() {
                let k = kernel(dvec2(a[0] - b[0], a[1] - b[1]), eps2, &shifts);
                mat[2 * i * n + 2 * j] = k[0];
                mat[2 * i * n + 2 * j + 1] = k[1];
                mat[(2 * i + 1) * n + 2 * j] = k[1];
                mat[(2 * i + 1) * n + 2 * j + 1] = k[2];
            }
        }
        Stokes {
            k: shear_rate,
            mid: 0.5 * height,
            over_4pi_mu: 1.0 / (4.0 * PI * scene.mu_plasma),
            eps2,
            shifts,
            wall_inv: if n > 0 { invert(mat, n) } else { vec![] },
            walls,
        }
    }

    /// The walls' Stokeslet forces that cancel, at the walls' points, the
    /// disturbance of node forces `f` (`kw`: each node's kernels to the walls).
    fn wall_forces(&self, kw: &[Vec<[f64; 3]>], f: &[DVec2]) -> Vec<DVec2> {
        let m = self.walls.len();
        let mut on_walls = vec![0.0; 2 * m];
        for (i, row) in kw.iter().enumerate() {
            for (j, k) in row.iter().enumerate() {
                let u = apply(*k, f[i]);
                on_walls[2 * j] += u[0];
                on_walls[2 * j + 1] += u[1];
            }
        }
        (0..m)
            .into_par_iter()
            .map(|j| {
                let row = |r: usize| &self.wall_inv[r * 2 * m..(r + 1) * 2 * m];
                let dot = |r: &[f64]| -> f64 { r.iter().zip(&on_walls).map(|(a, b)| a * b).sum() };
                dvec2(-dot(row(2 * j)), -dot(row(2 * j + 1)))
            })
            .collect()
    }

    /// Each node's kernels to the walls (used both ways: the kernel is
    /// symmetric).
    fn wall_kernels(&self, pos: &[DVec2]) -> Vec<Vec<[f64; 3]>> {
        pos.par_iter()
            .map(|p| {
                self.walls
                    .iter()
                    .map(|w| kernel(dvec2(p[0] - w[0], p[1] - w[1]), self.eps2, &self.shifts))
                    .collect()
            })
            .collect()
    }

    /// The Stokeslets of forces `f` at points `at`, summed at `x` (without
    /// the 1/(4πμ)).
    fn stokeslets_at(&self, x: DVec2, at: &[DVec2], f: &[DVec2]) -> DVec2 {
        let mut u = dvec2(0.0, 0.0);
        for (q, fq) in at.iter().zip(f) {
            let v = apply(
                kernel(dvec2(x[0] - q[0], x[1] - q[1]), self.eps2, &self.shifts),
                *fq,
            );
            u = dvec2(u[0] + v[0], u[1] + v[1]);
        }
        u
    }

    /// Velocities of the nodes at `pos` under forces `f`.
    fn velocity(&self, pos: &[DVec2], f: &[DVec2]) -> Vec<DVec2> {
        let kw = self.wall_kernels(pos);
        let fw = self.wall_forces(&kw, f);
        pos.par_iter()
            .enumerate()
            .map(|(i, p)| {
                let mut u = self.stokeslets_at(*p, pos, f);
                for (k, fq) in kw[i].iter().zip(&fw) {
                    let v = apply(*k, *fq);
                    u = dvec2(u[0] + v[0], u[1] + v[1]);
                }
                dvec2(
                    self.k * (p[1] - self.mid) + self.over_4pi_mu * u[0],
                    self.over_4pi_mu * u[1],
                )
            })
            .collect()
    }
}

/// The membrane stages on the compact node array (slot = index).
struct Membrane<'a> {
    rings: &'a [Ring],
    prm: &'a Params,
    free: Geometry,
    slots: Vec<u32>,
}

impl Membrane<'_> {
    /// Spring and bending forces at `pos`.
    fn forces(&self, pos: &[DVec2]) -> Vec<DVec2> {
        let (rings, prm, free, slots) = (self.rings, self.prm, &self.free, &self.slots[..]);
        let mut acc = vec![DVec2::ZERO; pos.len()];
        skalak(free, rings, slots, pos, prm, &mut acc);
        bending(free, rings, slots, pos, prm.mass_membrane, &mut acc);
        acc.iter()
            .map(|a| dvec2(a[0] * prm.mass_membrane, a[1] * prm.mass_membrane))
            .collect()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let o = <Opts as clap::Parser>::parse();
    simulate(&o, true).map(|_| ())
}

/// Move the scene's first cell to its `run.until`, printing (when `print`)
/// the header, the cell every `o.every`/k and the verdicts; returns the
/// tracker and the shear rate.
fn simulate(o: &Opts, print: bool) -> Result<(CellTracker, f64), Box<dyn std::error::Error>> {
    let scene = Scene::load(&o.case, &o.sets)?;
    if (scene.mu_cytoplasm - scene.mu_plasma).abs() > 1e-12 * scene.mu_plasma {
        return Err("Stokeslets alone need the same viscosity inside and out".into());
    }
    let prm = Params::new(&scene);
    let (state, rings) = seed::seed(&scene);
    // The rings' nodes, compact and in ring order, unwrapped.
    let (geo, slots) = (seed::geometry(&scene), state.slots());
    let (mut pos, mut compact) = (Vec::new(), Vec::new());
    for r in &rings {
        let mut c = r.clone();
        c.first_id = pos.len() as u32;
        pos.extend(ring_polygon(&geo, r, &slots, &state));
        compact.push(c);
    }
    let membrane = Membrane {
        rings: &compact,
        prm: &prm,
        free: Geometry::unbounded(),
        slots: (0..pos.len() as u32).collect(),
    };
    let free = &membrane.free;
    let l0 = compact.iter().flat_map(|r| r.l0.iter()).sum::<f64>() / pos.len() as f64;
    let flow = Stokes::new(&scene, l0, o);
    // Node-scale relaxation rates: stiffness per length times the mobility
    // l²/(4πμ) of a mode of wavelength l0.
    let q = 2.0 * PI / l0;
    let eb = compact.iter().map(|r| r.eb).fold(0.0, f64::max);
    let rate = (eb * q.powi(4)).max(2.0 * prm.es * q * q) * l0 * l0 * flow.over_4pi_mu;
    let dt = o.dt_safety * 0.5 / rate;
    let until = scene.file.run.until;
    let steps = (until / dt).round() as u64;
    let every = ((o.every / flow.k / dt).round() as u64).max(1);
    if print {
        println!(
            "# {} | nodes {} | {} | reg {} (eps {:.4} a) | dt {:.3e}, {} steps",
            scene.file.name,
            pos.len(),
            if o.unbounded {
                "unbounded shear".to_string()
            } else {
                format!(
                    "box {} x {}, {} wall Stokeslets, {} images each side",
                    scene.file.domain.length,
                    scene.file.domain.height,
                    flow.walls.len(),
                    o.images
                )
            },
            o.reg,
            flow.eps2.sqrt(),
            dt,
            steps
        );
        println!("# kt, theta deg (unwrapped), L/B, dP/P0 %, dA/A0 %, membrane phase (turns)");
    }
    let mut tracker = CellTracker::default();
    let started = std::time::Instant::now();
    let ring = &compact[0];
    let n = ring.len();
    let observe = |step: u64, pos: &[DVec2], tracker: &mut CellTracker| {
        let t = step as f64 * dt;
        let shape = cell_shape(ring, &pos[..n]);
        tracker.observe(t, &shape, free);
        let last = tracker.history.last().unwrap();
        if !print {
            return;
        }
        println!(
            "{:.2}, {:.2}, {:.3}, {:+.2}, {:+.3}, {:+.3}",
            t * flow.k,
            last.theta.to_degrees(),
            shape.aspect_ratio,
            100.0 * shape.perimeter_change,
            100.0 * shape.area_change,
            last.phase / (2.0 * PI)
        );
    };
    observe(0, &pos, &mut tracker);
    for step in 1..=steps {
        let u1 = flow.velocity(&pos, &membrane.forces(&pos));
        let half: Vec<DVec2> = pos
            .iter()
            .zip(&u1)
            .map(|(p, u)| dvec2(p[0] + 0.5 * dt * u[0], p[1] + 0.5 * dt * u[1]))
            .collect();
        let u2 = flow.velocity(&half, &membrane.forces(&half));
        for (p, u) in pos.iter_mut().zip(&u2) {
            *p = dvec2(p[0] + dt * u[0], p[1] + dt * u[1]);
        }
        if step % every == 0 || step == steps {
            observe(step, &pos, &mut tracker);
        }
    }
    if !print {
        return Ok((tracker, flow.k));
    }
    let h = &tracker.history;
    let flip = h.windows(2).find(|w| w[1].theta <= -0.5 * PI).map(|w| {
        let f = (-0.5 * PI - w[0].theta) / (w[1].theta - w[0].theta);
        (w[0].t + f * (w[1].t - w[0].t)) * flow.k
    });
    println!(
        "# {} steps in {:.0} s | motion {} | axis through -90 deg at kt {} | tumbling period kT {} | treading rate {:.3} k | membrane rotation {:.4} k",
        steps,
        started.elapsed().as_secs_f64(),
        tracker.motion(),
        flip.map_or("none".into(), |t| format!("{t:.2}")),
        tracker
            .tumbling_period()
            .map_or("none".into(), |t| format!("{:.2}", t * flow.k)),
        tracker.tank_treading_rate() / flow.k,
        tracker.rotation_rate() / flow.k
    );
    for (name, m) in [
        ("last half-turn", tracker.half_turn_mean()),
        ("the one before", tracker.previous_half_turn_mean()),
    ] {
        if let Some(m) = m {
            println!("# {name} {}", m.describe());
        }
    }
    Ok((tracker, flow.k))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(case: &str, sets: &[&str], unbounded: bool) -> Opts {
        Opts {
            case: case.into(),
            sets: sets.iter().map(|s| s.to_string()).collect(),
            unbounded,
            reg: 1.0,
            images: 4,
            dt_safety: 1.0,
            every: 0.05,
        }
    }

    /// A circle about its own rest curvature, nearly inextensible, turns
    /// rigidly in unbounded creeping shear at exactly half the shear rate.
    /// The blobs (ε = one segment) smooth the ring's traction over a
    /// segment: 0.4986 k at 63 nodes (docs/cell.md) and 0.4984 k at the
    /// 32 nodes here, so 1 % bounds it with room for nothing else wrong.
    #[test]
    fn unbounded_circle_turns_at_half_the_shear_rate() {
        let o = opts(
            "cases/ring-circle.toml",
            &["cell.0.nodes=32", "run.until=0.5"],
            true,
        );
        let (tracker, k) = simulate(&o, false).unwrap();
        let rate = tracker.rotation_rate() / k;
        assert!(
            (rate + 0.5).abs() < 0.005,
            "membrane rotation {rate} k, not -0.5 k"
        );
    }

    /// The walls' Stokeslets sit at the membrane's spacing, and their forces
    /// cancel the cell's disturbance exactly at those points. Halfway
    /// between them what is left must be small beside the disturbance the
    /// walls cancel, or the box the runs are compared in would leak flow
    /// through its walls: 0.15 % measured on the shear twin's cell, bound
    /// 1 %.
    #[test]
    fn walls_hold_the_disturbance_between_their_points() {
        let o = opts("cases/shear-coarse.toml", &[], false);
        let scene = Scene::load(&o.case, &o.sets).unwrap();
        let prm = Params::new(&scene);
        let (state, rings) = seed::seed(&scene);
        let geo = seed::geometry(&scene);
        let mut ring = rings[0].clone();
        ring.first_id = 0;
        let mut pos = ring_polygon(&geo, &rings[0], &state.slots(), &state);
        // Stretch the cell 10 % along x so that its springs pull.
        let cx = pos.iter().map(|p| p[0]).sum::<f64>() / pos.len() as f64;
        for p in &mut pos {
            p[0] = cx + 1.1 * (p[0] - cx);
        }
        let membrane = Membrane {
            rings: std::slice::from_ref(&ring),
            prm: &prm,
            free: Geometry::unbounded(),
            slots: (0..pos.len() as u32).collect(),
        };
        let f = membrane.forces(&pos);
        let l0 = ring.l0.iter().sum::<f64>() / ring.len() as f64;
        let flow = Stokes::new(&scene, l0, &o);
        let fw = flow.wall_forces(&flow.wall_kernels(&pos), &f);
        let (mut left, mut cancelled) = (0.0f64, 0.0f64);
        for pair in flow.walls.windows(2).filter(|w| w[0][1] == w[1][1]) {
            let x = dvec2(0.5 * (pair[0][0] + pair[1][0]), pair[0][1]);
            let from_cell = flow.stokeslets_at(x, &pos, &f);
            let from_walls = flow.stokeslets_at(x, &flow.walls, &fw);
            let total = [from_cell[0] + from_walls[0], from_cell[1] + from_walls[1]];
            left = left.max(total[0].hypot(total[1]));
            cancelled = cancelled.max(from_cell[0].hypot(from_cell[1]));
        }
        assert!(cancelled > 0.0, "the stretched cell must disturb the walls");
        assert!(
            left < 0.01 * cancelled,
            "between the wall points {left:.3e} is left of a disturbance of {cancelled:.3e}"
        );
    }
}
