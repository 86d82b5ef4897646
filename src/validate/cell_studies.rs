//! The `validate --cells` groups that compare runs: the numerical knobs,
//! the steady (half-turn) figures, the backends against each other, the G
//! sweep and the channel's variants. Each bound is a spec in
//! [`super::SPECS`].

use super::cells::{Ctx, Run, CHANNEL, STEADY_UNTIL, SWEEP_UNTIL};
use super::{pct, Check, Value};
use crate::analysis;
use crate::error::Result;
use crate::run::{self, BackendChoice, Outcome};

/// A shear scene's Re and the override that halves it.
fn halved_re(f: &crate::scene::SceneFile) -> (f64, String) {
    let re = f.fluid.reynolds.unwrap_or(0.5);
    (re, format!("fluid.reynolds={}", re / 2.0))
}

/// The overrides that shrink a scene's dx by about √2: rows rounded so the box
/// stays a whole number of rows, nodes scaled alike so that `l0 ≈ dx`. Returns
/// the rows before and after, the node count and the two `--set`s.
fn finer_by_sqrt2(f: &crate::scene::SceneFile) -> (f64, f64, u32, [String; 2]) {
    let rows = (f.domain.height / f.resolution.dx).round();
    let rows2 = (rows * std::f64::consts::SQRT_2).round();
    let nodes2 = (f64::from(f.cell[0].nodes) * rows2 / rows).round() as u32;
    (
        rows,
        rows2,
        nodes2,
        [
            format!("resolution.dx={}", f.domain.height / rows2),
            format!("cell.0.nodes={nodes2}"),
        ],
    )
}

/// The shear metrics the knobs are read on.
const KNOB_METRICS: [&str; 4] = ["L/B", "θ", "ω/k", "1 + ΔP/P0"];

/// Relative changes between two runs' cell metrics, by name: `L/B`, `θ`,
/// `ω/k`, `1 + ΔP/P0`, `1 + ΔA/A0`, `parachute depth`. Returns the largest and
/// a printable list.
fn metric_changes(a: &run::CellSummary, b: &run::CellSummary, names: &[&str]) -> (f64, String) {
    let value = |c: &run::CellSummary, name: &str| match name {
        "L/B" => c.aspect_ratio,
        "θ" => c.inclination_deg,
        "ω/k" => c.tank_treading_omega_over_k,
        "1 + ΔP/P0" => 1.0 + c.perimeter_change,
        "1 + ΔA/A0" => 1.0 + c.area_change,
        "parachute depth" => c.parachute_depth,
        _ => unreachable!("unknown metric {name}"),
    };
    let pairs: Vec<(&str, f64, f64)> = names
        .iter()
        .map(|&n| (n, value(a, n), value(b, n)))
        .collect();
    relative_changes(&pairs)
}

/// The mean of a metric of cell 0 over the later half of a run's
/// observations (time ≥ half the last row's).
fn later_half(rows: &[run::Row]) -> impl Fn(fn(&analysis::CellShape) -> f64) -> f64 + '_ {
    let end = rows.last().map_or(0.0, |r| r.time);
    let late: Vec<&analysis::CellShape> = rows
        .iter()
        .filter(|r| r.time >= 0.5 * end)
        .filter_map(|r| r.cells.first())
        .collect();
    move |f| late.iter().map(|c| f(c)).sum::<f64>() / late.len().max(1) as f64
}

/// The channel metrics of cell 0 averaged over the later half of a run's
/// observations (time ≥ half the last row's): on a steady cell the particle
/// noise swings the instants by about 1 % (L/B on the channel's coarse twin),
/// so two runs that part by round-off can still be compared on their means.
fn later_half_means(rows: &[run::Row]) -> [(&'static str, f64); 4] {
    let mean = later_half(rows);
    [
        ("L/B", mean(|c| c.aspect_ratio)),
        ("1 + ΔP/P0", mean(|c| 1.0 + c.perimeter_change)),
        ("1 + ΔA/A0", mean(|c| 1.0 + c.area_change)),
        ("parachute depth", mean(|c| c.parachute_depth)),
    ]
}

/// Cell 0's parachute depth, centre thickness and rim curvature averaged
/// over the later half of a run's observations, as [`later_half_means`].
struct HalfShape {
    depth: f64,
    thickness: f64,
    rim: f64,
}

fn later_half_shape(rows: &[run::Row]) -> HalfShape {
    let mean = later_half(rows);
    HalfShape {
        depth: mean(|c| c.parachute_depth),
        thickness: mean(|c| c.axial_thickness),
        rim: mean(|c| c.rim_curvature),
    }
}

/// [`relative_changes`] between two runs' [`later_half_means`].
fn later_half_changes(a: &[run::Row], b: &[run::Row]) -> (f64, String) {
    let (ma, mb) = (later_half_means(a), later_half_means(b));
    let pairs: Vec<(&str, f64, f64)> = ma.iter().zip(&mb).map(|(x, y)| (x.0, x.1, y.1)).collect();
    relative_changes(&pairs)
}

/// `|b/a - 1|` for each named pair `(name, a, b)`: the largest, and a
/// printable list.
fn relative_changes(pairs: &[(&str, f64, f64)]) -> (f64, String) {
    let changes: Vec<(&str, f64)> = pairs
        .iter()
        .map(|&(n, a, b)| (n, (b / a - 1.0).abs()))
        .collect();
    let worst = changes.iter().map(|c| c.1).fold(0.0, f64::max);
    let text: Vec<String> = changes
        .iter()
        .map(|(n, v)| format!("{n} {}", pct(*v)))
        .collect();
    (worst, text.join(", "))
}

/// Three values, the G sweep's low end, middle and high end, printed to
/// `digits` places with `unit` after each, for spec `id` (rising or falling).
fn ordered(
    id: &'static str,
    name: &str,
    v: [f64; 3],
    (digits, unit): (usize, &str),
    seconds: f64,
) -> Check {
    let text = format!(
        "{:.digits$}{unit} → {:.digits$}{unit} → {:.digits$}{unit}",
        v[0], v[1], v[2]
    );
    Check::new(id, name, text, Value::Series(v.to_vec()), seconds)
}

/// Whether each step between neighbours of the G sweep (low end to middle,
/// middle to high end) is larger than how far the half-turn means at its
/// two ends still move together (`drift`: the last half-turn's mean less the
/// one before it; the step must exceed the sum of the two drifts' sizes, so
/// that it has the same sign in the half-turn before too). A step smaller
/// than that is not settled: a longer run could shrink it or turn it round.
fn settled(
    name: &str,
    v: [f64; 3],
    drift: [f64; 3],
    (digits, unit): (usize, &str),
    seconds: f64,
) -> Check {
    let steps = [v[1] - v[0], v[2] - v[1]];
    let ok = (0..2).all(|k| steps[k].abs() > drift[k].abs() + drift[k + 1].abs());
    let text = format!(
        "steps {:+.digits$}{unit}, {:+.digits$}{unit}; drifts {:+.digits$}{unit}, {:+.digits$}{unit}, {:+.digits$}{unit}",
        steps[0], steps[1], drift[0], drift[1], drift[2]
    );
    Check::new("steady.settled", name, text, Value::Holds(ok), seconds)
}

/// Fig. 5 at the shear scene's default resolution and Re: L/B rises and θ
/// falls with G.
pub(super) fn g_sweep(ctx: &mut Ctx) -> Result<()> {
    let mid = ctx.run("shear", "shear", &[])?;
    let lo = ctx.run("shear-g-low", "shear-g-low", &[])?;
    let hi = ctx.run("shear-g-high", "shear-g-high", &[])?;
    let [a, c, b] = [&lo, &mid, &hi].map(|r| r.o.summary.metrics.cells[0].clone());
    let secs = lo.secs + mid.secs + hi.secs;
    ctx.emit(ordered(
        "g_sweep.aspect",
        "G sweep (Fig. 5, ×25): L/B rises with G",
        [a.aspect_ratio, c.aspect_ratio, b.aspect_ratio],
        (3, ""),
        secs,
    ));
    ctx.emit(ordered(
        "g_sweep.inclination",
        "G sweep: θ falls with G",
        [a.inclination_deg, c.inclination_deg, b.inclination_deg],
        (2, "°"),
        0.0,
    ));
    Ok(())
}

/// Re and dx are numerical knobs (docs/physics.md §1): the default shear
/// scene's metrics must hold when Re is halved (≤ 3 %) and when dx shrinks
/// by √2 (≤ 5 %; rows rounded so the box stays a whole number of rows, nodes
/// scaled alike so that l0 ≈ dx). Then how far the seeding alone moves these
/// instants: the cell moved by 1e-7 a changes which lattice points at the
/// seeding's thresholds are kept (docs/accuracy.md, "How far the seeding
/// alone moves the kt = 10 instants"); the instants can show the knobs to
/// their bounds only where this scatter stays below them.
pub(super) fn knobs(ctx: &mut Ctx) -> Result<()> {
    let base = ctx.run("shear", "shear", &[])?;
    let f = base.scene.file.clone();
    let (re, re_set) = halved_re(&f);
    let (rows, rows2, nodes2, [dx_set, nodes_set]) = finer_by_sqrt2(&f);
    let half_re = ctx.run("shear", "shear-re-half", &[&re_set])?;
    let fine = ctx.run("shear", "shear-dx-fine", &[&dx_set, &nodes_set])?;
    let [x, y] = f.cell[0].center;
    let moved = format!("cell.0.center=[{x},{}]", y + 1e-7);
    let seeding = ctx.run("shear", "shear-seeding", &[&moved])?;
    let a = &base.o.summary.metrics.cells[0];
    let dx_label = format!(
        "dx ÷ {:.3} ({rows} → {rows2} rows, {nodes2} nodes)",
        rows2 / rows
    );
    let knobs = [
        (
            "knobs.re",
            format!("shear metrics hold, Re {re} → {}", re / 2.0),
            &half_re,
            base.secs + half_re.secs,
        ),
        (
            "knobs.dx",
            format!("shear metrics hold, {dx_label}"),
            &fine,
            fine.secs,
        ),
        (
            "knobs.seeding",
            "shear metrics, the cell moved 1e-7 a (seeding control)".to_string(),
            &seeding,
            seeding.secs,
        ),
    ];
    for (id, name, r, secs) in knobs {
        let (worst, text) = metric_changes(a, &r.o.summary.metrics.cells[0], &KNOB_METRICS);
        ctx.emit(Check::new(id, name, text, Value::Num(worst), secs));
    }
    Ok(())
}

/// A shear case run to kt = `until` with `extra` overrides, into `out`.
fn run_to(
    ctx: &mut Ctx,
    stem: &str,
    out: &str,
    until: f64,
    extra: &[&str],
) -> Result<std::rc::Rc<Run>> {
    let until = format!("run.until={until}");
    let mut ov = vec![until.as_str()];
    ov.extend_from_slice(extra);
    ctx.run(stem, out, &ov)
}

/// The knobs and the G sweep once more on steady figures: where the
/// membrane treads periodically (θ swings by up to ±5°), a kt = 10 instant
/// is one phase of the swing. Half a membrane revolution takes about 18
/// time units at ω/k ≈ 0.18. The knobs are read at kt = STEADY_UNTIL by the
/// means over the last half-turn (θ, L/B, 1 + ΔP/P0) and the all-node
/// treading rate (a late-half fit); the sweep goes on to kt = SWEEP_UNTIL,
/// so that each G gives two half-turn means and how far they still move.
pub(super) fn steady(ctx: &mut Ctx) -> Result<()> {
    let mid = run_to(ctx, "shear", "steady-shear", SWEEP_UNTIL, &[])?;
    let f = mid.scene.file.clone();
    let (re, re_set) = halved_re(&f);
    let (rows, rows2, _, [dx_set, nodes_set]) = finer_by_sqrt2(&f);
    let half_re = run_to(ctx, "shear", "steady-shear-re", STEADY_UNTIL, &[&re_set])?;
    let fine = run_to(
        ctx,
        "shear",
        "steady-shear-dx",
        STEADY_UNTIL,
        &[&dx_set, &nodes_set],
    )?;
    let lo = run_to(ctx, "shear-g-low", "steady-shear-g-low", SWEEP_UNTIL, &[])?;
    let hi = run_to(ctx, "shear-g-high", "steady-shear-g-high", SWEEP_UNTIL, &[])?;
    // The default cell as it read at kt = STEADY_UNTIL: its observations to
    // then, replayed (the figures of a run that ended there).
    let k = run::shear_rate(&mid.scene);
    let upto = mid
        .o
        .rows
        .iter()
        .take_while(|r| r.time <= STEADY_UNTIL + r.dt)
        .count();
    let geo = crate::scene::seed::geometry(&mid.scene);
    let tr = &run::track_cells(&geo, 1, &mid.o.rows[..upto])[0];
    let at_end = |o: &Outcome| {
        let c = &o.summary.metrics.cells[0];
        (c.half_turn_mean, c.tank_treading_omega_over_k)
    };
    let base = (tr.half_turn_mean(), tr.tank_treading_rate() / k);
    let knobs = [
        (
            "knobs.re",
            format!("Re {re} → {}", re / 2.0),
            at_end(&half_re.o),
            mid.secs + half_re.secs,
        ),
        (
            "knobs.dx",
            format!("dx ÷ {:.3} ({rows} → {rows2} rows)", rows2 / rows),
            at_end(&fine.o),
            fine.secs,
        ),
    ];
    for (id, label, other, secs) in knobs {
        let name = format!("shear metrics hold, {label}, half-turn means at kt = {STEADY_UNTIL}");
        let c = match (base, other) {
            ((Some(a), wa), (Some(b), wb)) => {
                let (worst, text) = relative_changes(&[
                    ("θ", a.inclination_deg, b.inclination_deg),
                    ("L/B", a.aspect_ratio, b.aspect_ratio),
                    ("ω/k", wa, wb),
                    (
                        "1 + ΔP/P0",
                        1.0 + a.perimeter_change,
                        1.0 + b.perimeter_change,
                    ),
                ]);
                Check::new(id, name, text, Value::Num(worst), secs)
            }
            _ => Check::new(
                id,
                name,
                "a membrane has not gone half a turn".into(),
                Value::Missing,
                secs,
            ),
        };
        ctx.emit(c);
    }
    let secs = mid.secs + lo.secs + hi.secs;
    steady_sweep(ctx, [&lo.o, &mid.o, &hi.o], secs);
    Ok(())
}

/// The sweep's ends and its middle, at kt = SWEEP_UNTIL: the orders of the
/// last half-turn means, and whether each step is larger than how far the
/// means at its ends still move together (the sizes of the last half-turn's
/// mean less the one before it, summed).
fn steady_sweep(ctx: &mut Ctx, runs: [&Outcome; 3], secs: f64) {
    let sweep = runs.map(|o| &o.summary.metrics.cells[0]);
    let Some(pairs) = sweep
        .iter()
        .map(|c| Some((c.half_turn_mean?, c.previous_half_turn_mean?)))
        .collect::<Option<Vec<_>>>()
    else {
        let text = "a membrane has not gone a whole turn".to_string();
        ctx.emit(Check::new(
            "steady.half_turns",
            "G sweep: half-turn means",
            text,
            Value::Holds(false),
            secs,
        ));
        return;
    };
    let col = |f: fn(&analysis::HalfTurnMean) -> f64| {
        let v = [0, 1, 2].map(|k| f(&pairs[k].0));
        let d = [0, 1, 2].map(|k| f(&pairs[k].0) - f(&pairs[k].1));
        (v, d)
    };
    let at = format!("half-turn means at kt = {SWEEP_UNTIL}");
    let (v, d) = col(|m| m.aspect_ratio);
    ctx.emit(ordered(
        "g_sweep.aspect",
        &format!("G sweep: L/B rises with G, {at}"),
        v,
        (3, ""),
        secs,
    ));
    ctx.emit(settled("G sweep: L/B steps settled", v, d, (3, ""), 0.0));
    let (v, d) = col(|m| m.inclination_deg);
    ctx.emit(ordered(
        "g_sweep.inclination",
        &format!("G sweep: θ falls with G, {at}"),
        v,
        (2, "°"),
        0.0,
    ));
    ctx.emit(settled("G sweep: θ steps settled", v, d, (2, "°"), 0.0));
}

/// The paper scenes on both backends: each coarse twin to the paper's end
/// time (lavapipe runs these in minutes; the paper resolutions take hours
/// there), compared with the whole-run parity tolerances of
/// tests/gpu_parity.rs.
pub(super) fn backends(ctx: &mut Ctx) -> Result<()> {
    for (stem, until) in [
        ("shear-coarse", "run.until=10"),
        ("channel-coarse", "run.until=9"),
        ("contraction-coarse", "run.until=4"),
    ] {
        let cpu = ctx.run_on(stem, &format!("{stem}-cpu"), &[until], BackendChoice::Cpu)?;
        let gpu = ctx.run_on(stem, &format!("{stem}-gpu"), &[until], BackendChoice::Gpu)?;
        twins(ctx, stem, until, &cpu, &gpu)?;
    }
    Ok(())
}

/// One coarse twin on both backends: the cell metrics at the end, their
/// later-half means, the final positions, and where the metrics part by
/// more than the tolerance, the control.
fn twins(ctx: &mut Ctx, stem: &str, until: &str, c: &Run, g: &Run) -> Result<()> {
    let (a, b) = (&c.o.summary.metrics.cells[0], &g.o.summary.metrics.cells[0]);
    let shear = stem.starts_with("shear");
    let names: &[&str] = if shear {
        &["L/B", "1 + ΔP/P0", "1 + ΔA/A0", "θ", "ω/k"]
    } else {
        &["L/B", "1 + ΔP/P0", "1 + ΔA/A0", "parachute depth"]
    };
    let (gpu_worst, text) = metric_changes(a, b, names);
    let same = a.motion == b.motion && a.max_leakage == b.max_leakage;
    let same_text = if same {
        "same motion and leakage"
    } else {
        "motion or leakage differ"
    };
    ctx.emit(Check::new(
        "backends.instant",
        format!("{stem} ({until}): gpu against cpu, cell metrics"),
        format!(
            "{text}; motion {} / {}, leakage {} / {}",
            a.motion, b.motion, a.max_leakage, b.max_leakage
        ),
        Value::All(vec![Value::Num(gpu_worst), Value::Text(same_text.into())]),
        c.secs + g.secs,
    ));
    // The same on the means over the later half: where the instants part by
    // the particle noise, whether the two cells are the same cell on average
    // (beside the instants, which stay the check asked for). Not for the
    // shear cell: it meets the tolerance at the instant, and it has no
    // parachute depth to average.
    let late_gap = (!shear).then(|| {
        let (worst, text) = later_half_changes(&c.o.rows, &g.o.rows);
        let name = format!("{stem}: gpu against cpu, means over the later half");
        ctx.emit(Check::new(
            "backends.means",
            name,
            text,
            Value::Num(worst),
            0.0,
        ));
        worst
    });
    ctx.emit(final_positions(stem, c, g));
    // Where the backends part by more than the tolerance, the control: the
    // CPU path against itself with the cell moved by 1e-7 a (about the f32
    // rounding of its coordinates). If that parts the metrics by more than
    // the tolerance too, the scene itself amplifies round-off past it, and
    // no f32 backend can meet it.
    if !super::spec_of("backends.means")
        .bound
        .holds(&Value::Num(gpu_worst))
    {
        let [x, y] = c.scene.file.cell[0].center;
        let moved = format!("cell.0.center=[{x},{}]", y + 1e-7);
        let m = ctx.run_on(
            stem,
            &format!("{stem}-cpu-moved"),
            &[until, &moved],
            BackendChoice::Cpu,
        )?;
        let (worst, text) = metric_changes(a, &m.o.summary.metrics.cells[0], names);
        let name = format!("{stem}: cpu against cpu with the cell moved 1e-7 a (control: the scene amplifies round-off past the tolerance)");
        ctx.emit(Check::new(
            "backends.control",
            name,
            text,
            Value::Num(worst),
            m.secs,
        ));
        // The control's means: how far round-off alone parts them. The
        // backends are the same cell if their means part by no more than
        // that (or than the tolerance).
        if let Some(gap) = late_gap {
            let (worst, text) = later_half_changes(&c.o.rows, &m.o.rows);
            let name =
                format!("{stem}: the control's means over the later half against the backends'");
            let text = format!("{text}; the backends' largest {}", pct(gap));
            ctx.emit(Check::new(
                "backends.control_means",
                name,
                text,
                Value::Against(gap, worst),
                0.0,
            ));
        }
    }
    Ok(())
}

/// Final positions by particle id, GPU against CPU (informative over a
/// long run: f32 against f64 drifts apart like any two roundings of a flow).
fn final_positions(stem: &str, c: &Run, g: &Run) -> Check {
    let (pc, pg) = (c.o.state.by_id(), g.o.state.by_id());
    let geo = crate::scene::seed::geometry(&c.scene);
    let mut d: Vec<f64> = (0..pc.len())
        .map(|i| {
            let e = geo.delta(pg.pos[i], pc.pos[i]);
            (e[0] * e[0] + e[1] * e[1]).sqrt() / c.scene.dx()
        })
        .collect();
    d.sort_by(f64::total_cmp);
    let worst = d.last().copied().unwrap_or(0.0);
    Check::new(
        "backends.positions",
        format!("{stem}: gpu against cpu, final positions"),
        format!("largest {worst:.2e} dx, median {:.2e} dx", d[d.len() / 2]),
        Value::Num(worst),
        0.0,
    )
}

/// Fig. 8: the channel with G × 4 (a deeper parachute) and with Ê_B / 4 (a
/// more pointed rim and a thicker centre), each against the default, on the
/// means over the later half (the instants swing with the particle noise; a
/// 1e-7 a start moves the coarse channel's depth mean by 0.075 %, "The GPU
/// against its CPU twin"). The default is the `channel` group's run.
pub(super) fn channel_variants(ctx: &mut Ctx) -> Result<()> {
    let base = ctx.run(CHANNEL_STEM, CHANNEL_STEM, &[])?;
    let g4 = ctx.run("channel-g-high", "channel-g-high", &[])?;
    let eb = ctx.run("channel-bending-low", "channel-bending-low", &[])?;
    let (mb, mg, me) = (
        later_half_shape(&base.o.rows),
        later_half_shape(&g4.o.rows),
        later_half_shape(&eb.o.rows),
    );
    let rise = |a: f64, b: f64| b / a - 1.0;
    let d_g = rise(mb.depth, mg.depth);
    ctx.emit(Check::new(
        "channel_variants.deeper",
        "channel, G × 4 (Fig. 8a): parachute depth, later-half mean, deeper by",
        format!(
            "{:.4} a against {:.4} a ({:+.1} %)",
            mg.depth,
            mb.depth,
            100.0 * d_g
        ),
        Value::Num(d_g),
        base.secs + g4.secs,
    ));
    let (d_k, d_t) = (rise(mb.rim, me.rim), rise(mb.thickness, me.thickness));
    ctx.emit(Check::new(
        "channel_variants.pointed",
        "channel, Ê_B / 4 (Fig. 8b): rim curvature, centre thickness, later-half means, larger by",
        format!(
            "{:.2} /a against {:.2} ({:+.1} %), {:.4} a against {:.4} ({:+.1} %)",
            me.rim,
            mb.rim,
            100.0 * d_k,
            me.thickness,
            mb.thickness,
            100.0 * d_t
        ),
        Value::Num(d_k.min(d_t)),
        eb.secs,
    ));
    let leaks = [&base, &g4, &eb].map(|r| r.o.summary.metrics.cells[0].max_leakage);
    ctx.emit(Check::new(
        "leakage",
        "channel variants: leakage (largest seen: default, G × 4, Ê_B / 4)",
        format!("{}, {}, {}", leaks[0], leaks[1], leaks[2]),
        Value::Num(leaks.iter().copied().max().unwrap_or(0) as f64),
        0.0,
    ));
    Ok(())
}

/// The channel's case and output, shared with the `channel` group's table.
const CHANNEL_STEM: &str = CHANNEL.case;

#[cfg(test)]
mod tests {
    use super::*;

    /// The G sweep's order checks: strict in both directions, printed as the
    /// groups print them.
    #[test]
    fn ordered_check_is_strict_and_prints_each_value() {
        let up = ordered("g_sweep.aspect", "up", [4.62, 5.80, 8.09], (3, ""), 0.0);
        assert!(up.pass);
        assert_eq!(up.measured, "4.620 → 5.800 → 8.090");
        let down = ordered(
            "g_sweep.inclination",
            "down",
            [11.92, 11.63, 11.63],
            (2, "°"),
            0.0,
        );
        assert!(!down.pass, "a tie is not a fall");
        assert_eq!(down.measured, "11.92° → 11.63° → 11.63°");
        assert!(
            !ordered(
                "g_sweep.inclination",
                "x",
                [8.49, 11.03, 8.33],
                (2, "°"),
                0.0
            )
            .pass
        );
    }

    /// Settled steps: each larger than the drifts at its two ends together.
    /// The kt = 40 θ means of the sweep (11.92°, 11.63°, 8.48°) with the low
    /// end's mean still moving 0.51° are not; nor is a step that exceeds
    /// each drift alone but not their sum (the order then reverses in the
    /// half-turn before: 11.76° < 11.96° there for 12.06° > 11.56° here).
    #[test]
    fn settled_steps_need_steps_larger_than_the_drift() {
        let v = [11.92, 11.63, 8.48];
        let unsettled = settled("θ", v, [0.51, 0.25, -0.24], (2, "°"), 0.0);
        assert!(!unsettled.pass, "0.29° step under a 0.51° drift");
        assert_eq!(
            unsettled.measured,
            "steps -0.29°, -3.15°; drifts +0.51°, +0.25°, -0.24°"
        );
        assert!(settled("θ", v, [0.1, -0.1, 0.24], (2, "°"), 0.0).pass);
        assert!(!settled("θ", v, [0.1, 0.1, 3.2], (2, "°"), 0.0).pass);
        let opposed = [12.06, 11.56, 8.0];
        assert!(!settled("θ", opposed, [0.30, -0.40, 0.0], (2, "°"), 0.0).pass);
    }

    /// The later-half means average the rows from half the last time on:
    /// rows at t = 1, 2, 3, 4 with L/B = 9, 9, 1, 3 give (9 + 1 + 3) / 3.
    #[test]
    fn later_half_means_average_the_rows_from_half_the_end() {
        let row = |t: f64, lb: f64| run::Row {
            time: t,
            step: 0,
            dt: 0.0,
            flow: Default::default(),
            cells: vec![analysis::CellShape {
                aspect_ratio: lb,
                ..Default::default()
            }],
            leakage: 0,
            density_regions: None,
            crossing: None,
            suspension: None,
            sections: Vec::new(),
        };
        let rows = [row(1.0, 9.0), row(2.0, 9.0), row(3.0, 1.0), row(4.0, 3.0)];
        let m = later_half_means(&rows);
        assert_eq!(m[0], ("L/B", 13.0 / 3.0), "t = 2, 3, 4 are the later half");
        assert_eq!(m[1], ("1 + ΔP/P0", 1.0));
        let mut other = rows.clone();
        other[3] = row(4.0, 3.13);
        let (worst, _) = later_half_changes(&rows, &other);
        assert!((worst - 0.01).abs() < 1e-12, "{worst}");
    }

    /// Relative changes: `|b/a - 1|` per pair, the largest returned.
    #[test]
    fn relative_changes_reports_the_largest() {
        let (worst, text) = relative_changes(&[("θ", 11.63, 11.54), ("ω/k", 0.1846, 0.1787)]);
        assert!((worst - (1.0 - 0.1787 / 0.1846)).abs() < 1e-12);
        assert!(text.starts_with("θ ") && text.contains(", ω/k "), "{text}");
    }

    /// Every id the studies name is a spec: the ids are the `group.what`
    /// literals of this file (a typo would otherwise panic hours into a run).
    #[test]
    fn study_ids_are_specs() {
        let src = include_str!("cell_studies.rs");
        let mut n = 0;
        for lit in src.split('"').skip(1).step_by(2) {
            let id_like = lit.split('.').count() == 2
                && lit
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c == '_' || c == '.');
            if id_like && !lit.starts_with("cell_studies") {
                assert!(super::super::SPECS.iter().any(|s| s.id == lit), "{lit}");
                n += 1;
            }
        }
        assert!(n >= 12, "{n} ids found");
        for id in super::super::cells::table_ids() {
            assert!(super::super::SPECS.iter().any(|s| s.id == id), "{id}");
        }
    }
}
