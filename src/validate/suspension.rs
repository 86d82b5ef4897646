//! `validate --group suspension`: the suspension study (channels 2a to 10a
//! wide at H = 0.15 and 0.30, to t = 40 a/U) and the margination run, held
//! to the trends measured blood shows. The same trend checks follow the
//! study's table when `rbc-sph sweep` (or `--collect`) writes it.

use super::cells::Ctx;
use super::{Check, Value};
use crate::error::Result;
use crate::run::suspension::SuspensionSummary;

/// The study's widths, in `a`.
pub const WIDTHS: [f64; 5] = [2.0, 4.0, 6.0, 8.0, 10.0];
/// The study's hematocrits.
pub const HEMATOCRITS: [f64; 2] = [0.15, 0.30];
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
        for h in HEMATOCRITS {
            let ov = [
                format!("domain.height={w}"),
                format!("suspension.hematocrit={h}"),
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
    // A figure's values at each width (in hematocrit order), and at each
    // hematocrit (in width order), as the table of the check.
    let by_width = |f: &dyn Fn(&SuspensionSummary) -> f64| -> Vec<Vec<f64>> {
        widths
            .iter()
            .map(|&w| levels.iter().filter_map(|&h| at(w, h).map(f)).collect())
            .collect()
    };
    let by_level = |f: &dyn Fn(&SuspensionSummary) -> f64| -> Vec<Vec<f64>> {
        levels
            .iter()
            .map(|&h| widths.iter().filter_map(|&w| at(w, h).map(f)).collect())
            .collect()
    };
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
