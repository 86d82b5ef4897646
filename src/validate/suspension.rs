//! `validate --group suspension`: the suspension study (channels 2a to 10a
//! wide at H = 0.15, 0.30 and 0.45, to t = 40 a/U) and the margination run, held
//! to the trends measured blood shows. The same trend checks follow the
//! study's table when `rbc-sph sweep` (or `--collect`) writes it.

use super::cells::Ctx;
use super::{Check, Value};
use crate::error::Result;
use crate::run::suspension::SuspensionSummary;

/// The study's widths, in `a`.
pub const WIDTHS: [f64; 5] = [2.0, 4.0, 6.0, 8.0, 10.0];
/// The study's hematocrits, each with its placement: the plain lattice
/// packs to H = 0.37-0.41 at the study's gaps, so 0.45 takes the nested one.
pub const HEMATOCRITS: [(f64, &str); 3] = [(0.15, "lattice"), (0.30, "lattice"), (0.45, "nested")];
/// The runs the study cannot hold, `(width, hematocrit)`: a 2a channel
/// has room for two rows of cells, H = 0.37 on either lattice.
pub const UNPACKABLE: [(f64, f64); 1] = [(2.0, 0.45)];
/// The study's end time, `a/U`.
pub const UNTIL: f64 = 40.0;

/// One run of the study: width, target hematocrit, its figures.
pub type StudyRun<'a> = (f64, f64, &'a SuspensionSummary);

/// Run the study and the margination scene, and check them.
pub(super) fn suspension(ctx: &mut Ctx) -> Result<()> {
    let mut kept = Vec::new();
    let mut secs = 0.0;
    let mut leakage = 0;
    for w in WIDTHS {
        for (h, placement) in HEMATOCRITS {
            if UNPACKABLE.contains(&(w, h)) {
                continue;
            }
            let ov = [
                format!("domain.height={w}"),
                format!("suspension.hematocrit={h}"),
                format!("suspension.placement=\"{placement}\""),
                format!("run.until={UNTIL}"),
            ];
            let ov: Vec<&str> = ov.iter().map(|s| s.as_str()).collect();
            let r = ctx.run("suspension/study", &format!("suspension/w{w}-h{h}"), &ov)?;
            secs += r.secs;
            let m = &r.o.summary.metrics;
            leakage = m
                .cells
                .iter()
                .map(|c| c.max_leakage)
                .fold(leakage, usize::max);
            kept.push((w, h, m.suspension.clone().expect("a suspension scene")));
        }
    }
    let runs: Vec<StudyRun> = kept.iter().map(|(w, h, s)| (*w, *h, s)).collect();
    for mut c in study_checks(&runs) {
        c.seconds = std::mem::take(&mut secs);
        ctx.emit(c);
    }
    ctx.emit(Check::new(
        "leakage",
        "suspension study: leakage (largest seen)",
        leakage.to_string(),
        Value::Num(leakage as f64),
        0.0,
    ));
    let m = ctx.run("suspension/margination", "suspension/margination", &[])?;
    let g =
        m.o.summary
            .metrics
            .suspension
            .as_ref()
            .and_then(|s| s.margination);
    let (measured, value) = g.map_or(("no stiffened cells".into(), Value::Missing), |g| {
        let text = format!(
            "stiff {:.3} → {:.3} ± {:.3} a from the wall, normal {:.3} → {:.3} ± {:.3} a: z = {:.1}",
            g.initial[1],
            g.stiff.mean,
            g.stiff.standard_error,
            g.initial[0],
            g.normal.mean,
            g.normal.standard_error,
            g.z
        );
        (text, Value::Num(g.z))
    });
    ctx.emit(Check::new(
        "suspension.margination",
        "margination, 5 × stiffer cells at H = 0.3 in 6a: moved nearer the walls than the normal ones by (difference / SE)",
        measured,
        value,
        m.secs,
    ));
    Ok(())
}

/// The trend checks of a study's runs (any widths and hematocrits): `η_rel`
/// above 1 and rising with the hematocrit at every width, `H_T/H_D` below
/// 1, the cell-free layer (the mean of the two walls') thicker in wider
/// channels and thinner at the higher hematocrit, and every run steady by
/// its rule.
pub fn study_checks(runs: &[StudyRun]) -> Vec<Check> {
    let mut widths: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let mut levels: Vec<f64> = runs.iter().map(|r| r.1).collect();
    for v in [&mut widths, &mut levels] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    let at = |w: f64, h: f64| runs.iter().find(|r| r.0 == w && r.1 == h).map(|r| r.2);
    let eta = |s: &SuspensionSummary| s.relative_viscosity.map_or(f64::NAN, |m| m.mean);
    let layer =
        |s: &SuspensionSummary| 0.5 * (s.cell_free_layer[0].mean + s.cell_free_layer[1].mean);
    // A figure's values at each width (in hematocrit order), or at each
    // hematocrit (in width order), as the table of the check.
    let table = |f: &dyn Fn(&SuspensionSummary) -> f64, by_width: bool| -> Vec<Vec<f64>> {
        let (outer, inner) = if by_width {
            (&widths, &levels)
        } else {
            (&levels, &widths)
        };
        let pair = |o: f64, i: f64| if by_width { (o, i) } else { (i, o) };
        outer
            .iter()
            .map(|&o| {
                inner
                    .iter()
                    .filter_map(|&i| {
                        let (w, h) = pair(o, i);
                        at(w, h).map(f)
                    })
                    .collect()
            })
            .collect()
    };
    let by_width = |f: &dyn Fn(&SuspensionSummary) -> f64| table(f, true);
    let by_level = |f: &dyn Fn(&SuspensionSummary) -> f64| table(f, false);
    let rising = |v: &[f64]| v.windows(2).all(|p| p[1] > p[0]);
    let falling = |v: &[f64]| v.windows(2).all(|p| p[1] < p[0]);
    let show = |rows: &[Vec<f64>], names: &[f64], unit: &str, d: usize| {
        rows.iter()
            .zip(names)
            .map(|(r, n)| {
                let vals: Vec<String> = r.iter().map(|x| format!("{x:.d$}")).collect();
                format!("{n}{unit}: {}", vals.join(", "))
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let e = by_width(&eta);
    let ratio = |s: &SuspensionSummary| s.tube_over_discharge.mean;
    let r = by_width(&ratio);
    let lw = by_level(&layer);
    let lh = by_width(&layer);
    let steady = runs.iter().filter(|r| r.2.steady.steady).count();
    let worst = runs.iter().map(|r| r.2.steady.z).fold(0.0f64, f64::max);
    let unknown = runs.iter().filter(|r| r.2.steady.z.is_nan()).count();
    let worst = if unknown > 0 {
        format!("{unknown} with too few observations for z")
    } else {
        format!("largest z {worst:.1}")
    };
    vec![
        Check::new(
            "suspension.eta",
            "suspension: η_rel at each width (a), by hematocrit",
            show(&e, &widths, "a", 3),
            Value::Holds(e.iter().all(|v| v.iter().all(|&x| x > 1.0) && rising(v))),
            0.0,
        ),
        Check::new(
            "suspension.fahraeus",
            "suspension: H_T/H_D at each width (a), by hematocrit",
            show(&r, &widths, "a", 3),
            Value::Holds(r.iter().flatten().all(|&x| x < 1.0)),
            0.0,
        ),
        Check::new(
            "suspension.layer_width",
            "suspension: cell-free layer (a) at each hematocrit, by width",
            show(&lw, &levels, "", 3),
            Value::Holds(lw.iter().all(|v| rising(v))),
            0.0,
        ),
        Check::new(
            "suspension.layer_hematocrit",
            "suspension: cell-free layer (a) at each width (a), by hematocrit",
            show(&lh, &widths, "a", 3),
            Value::Holds(lh.iter().all(|v| falling(v))),
            0.0,
        ),
        Check::new(
            "suspension.steady",
            "suspension: runs steady by the rule (later half's halves within 3 SE)",
            format!("{steady} of {} ({worst})", runs.len()),
            Value::Holds(steady == runs.len()),
            0.0,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::suspension::{Mean, Profile, Steady};

    fn m(x: f64) -> Mean {
        Mean {
            mean: x,
            standard_error: 0.01,
        }
    }

    /// A run's summary with the figures the trend checks read.
    fn run(eta: f64, ratio: f64, layer: f64) -> SuspensionSummary {
        SuspensionSummary {
            width: 0.0,
            target_hematocrit: 0.0,
            tube_hematocrit: m(0.3),
            discharge_hematocrit: m(0.3 / ratio),
            tube_over_discharge: m(ratio),
            relative_viscosity: Some(m(eta)),
            cell_velocity_ratio: m(1.0 / ratio),
            cell_free_layer: [m(layer), m(layer)],
            hematocrit_profile: Profile {
                y: vec![],
                mean: vec![],
                standard_error: vec![],
            },
            steady: Steady {
                quantity: "relative_viscosity".into(),
                halves: [m(eta), m(eta)],
                z: 0.0,
                steady: true,
            },
            margination: None,
            observations: 16,
        }
    }

    /// Blood's trends pass; each broken one fails its own check only:
    /// η_rel falling with H at one width, one ratio above 1, a layer
    /// thinner in the wider channel.
    #[test]
    fn the_trend_checks_fail_on_their_own_trend() {
        let good = [
            (2.0, 0.15, run(1.2, 0.8, 0.40)),
            (2.0, 0.30, run(1.4, 0.9, 0.30)),
            (4.0, 0.15, run(1.3, 0.8, 0.50)),
            (4.0, 0.30, run(1.6, 0.9, 0.35)),
        ];
        let verdicts = |runs: &[(f64, f64, SuspensionSummary)]| -> Vec<bool> {
            let r: Vec<StudyRun> = runs.iter().map(|(w, h, s)| (*w, *h, s)).collect();
            study_checks(&r).iter().map(|c| c.pass).collect()
        };
        assert_eq!(verdicts(&good), [true; 5]);
        let mut bad = good.clone();
        bad[3].2 = run(1.25, 1.02, 0.35);
        assert_eq!(verdicts(&bad), [false, false, true, true, true]);
        let mut thin = good.clone();
        thin[2].2 = run(1.3, 0.8, 0.39);
        assert_eq!(verdicts(&thin), [true, true, false, true, true]);
    }
}
